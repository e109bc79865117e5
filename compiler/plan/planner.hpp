#pragma once
// plan: Model -> Plan. Rewrites a spec's formula (NNF) into a backward-ordered
// chain of GRA stages by these decomposition rules (compiler/README.md lists
// the exactly decomposable fragment):
//   S                                    no stage: V = S(x, 0)
//   S1 U[a,b] S2, F[a,b] S               slice [a,b] reach-avoid, slice [0,a] constrained terminal (Theorem 1)
//   G[a,b] S (and conjunctions of G)     avoid on [a,b], terminal-only on [0,a] (Theorem 1)
//   S1 R[a,b] S2                         the dual until, each slice negated by Lemma 2
//   (S1 U[0,b] S2) | G[0,b] S1           one GRA with l = S1 (paper Example 1)
//   (Sq U[a1,b1] R1) | (Sq U[a2,b2] R2)  slices at every window end, r = max of the open windows (Example 2)
//   S1 U[a,b] Phi                        nested target: Phi's chain solved once (time-invariant problems only)
//   G[..] S & (S1 U[..] S2)              reach-always-avoid: r = min(S2, W), W = avoid value in lockstep
//   G[..] S & (S1 U[..] Phi)             Phi planned with what remains of the G at the hand-over carried in
//                                        (a hand-over clock where that depends on the hand-over time)
//   G[..] S & (R1) & ... & (Rk)          memory: V_m per set m of achieved reach tasks, r_m = max min(p_i, V_{m+i})
//   (R1 & R2) | (R3 & R4)                 the same memory, done once a disjunct's tasks are all achieved
//   S & Phi, S | Phi                     min / max with S(x, 0)
//   jumps in t                           every stage split there (Algorithm 1, Corollary 1)
//   Phi whose negation is a chain        the chain of !Phi, each stage negated (Lemma 2)
// Invariant established: the returned Plan satisfies verify(plan) (plan.hpp)
// and its answer equals V_spec(x, 0) exactly (up to the grid solver), except
// where `--bound under` planned a disjunction as max(V1, V2): those stages
// and the plan are marked `bound`.
//
// Formulas outside the rules throw DiagnosticError with one diagnostic that
// points at the subformula, names the rule that does not apply and why, and
// suggests a rewrite where one exists (see reasons.hpp).

#include "compiler/model/model.hpp"
#include "compiler/plan/plan.hpp"

#include <string>
#include <vector>

namespace hjc {

struct PlanOptions {
  /// Plan disjunctions that are not exactly decomposable as the sound
  /// under-approximation max(V1, V2) (marked as a bound) instead of failing.
  bool bound_under = false;
  /// Run simplify() on the formula first (see simplify.hpp).
  bool simplify = true;
  /// The most reach tasks a conjunction may have (the memory construction
  /// solves 2^k value functions); `--max-memory-tasks`.
  std::size_t max_memory_tasks = 4;
  /// Hand-over times sampled per nested-target window while an outer G is
  /// still running at the hand-over (the hand-over clock, docs/exactness.md);
  /// `--clock-samples`.
  std::size_t clock_samples = 16;
  /// Negative control of the exactness checker only: plans a nested target
  /// beside an outer G the old, unsound way (min of the separately solved
  /// values). Never set outside tests.
  bool negative_control_nested_min = false;
};

/// Plans spec `spec_name` of `model` (throws DiagnosticError when the spec does
/// not exist or is not exactly decomposable).
Plan plan(const Model& model, const std::string& spec_name, const PlanOptions& options = {});
/// Spec `spec_name` of `model`; throws std::invalid_argument "no spec named
/// 'x' (the file has: a, b)" when the file has none of that name (the wording
/// of plan() and classify(), for tools that need a spec but not a plan).
const SpecIR& spec_named(const Model& model, const std::string& spec_name);
/// Whether spec `spec_name` compiles exactly (and by which rule), or why not,
/// without throwing for a formula outside the fragment (reasons.hpp).
struct Classification;
Classification classify(const Model& model, const std::string& spec_name, const PlanOptions& options = {});

/// Plans an NNF formula against `model`'s system (for tests and tools).
Plan plan_formula(const Model& model, const Formula& formula, const std::string& name,
                  const PlanOptions& options = {});

}  // namespace hjc
