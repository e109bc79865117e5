#pragma once
// The plan under construction, shared by the planner's rules (planner.cpp)
// and the slicing engine they use (slices.cpp). Internal to the planner.
//
// Invariant: `cites` has one entry per stage of `plan`; a stage's `result`
// text is composed from its citation only by cite_all(), once the stages
// have their final numbers (after drop_unread_stages), so no text is ever
// patched after renumbering.

#include "compiler/plan/plan.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace hjc::planning {

/// absolute: the formula starts at t = 0 of the spec (stage times absolute,
/// split at jump times); nested: a target formula of a time-invariant
/// problem, solved once in its own time (read at its start).
enum class Frame { absolute, nested };

/// A compiled formula: its value at the start time as an expression over
/// states, t (meaning the start time) and stage values.
struct Value {
  Expr expr;
  bool bound = false;
};

/// The paper result a stage rests on, before its number is final.
struct Citation {
  std::string base;   // the rule's own result ("": none), e.g. "Lemma 2 (...)"
  bool jump = false;  // the slice ends at a jump time (Algorithm 1), not at a window end
  std::string exact_because;  // why the stage is exact (reasons.hpp's exact_because; PlanStage::exactness)
};

/// The `result` text of stage `s` cited by `c`: base, then Theorem 1 /
/// Corollary 1 with the downstream stage, or Theorem 2 on the last slice.
std::string result_text(const Citation& c, const PlanStage& s);

/// The `exactness` text of stage `s` cited by `c`: "exact: " and why, or
/// the bound it is part of.
std::string exactness_text(const Citation& c, const PlanStage& s);

/// Window ends and jump times closer than this (relative) are one time:
/// 0.1 + 0.2 and 0.3 must not make a slice of 5e-17.
bool same_time(double a, double b);

/// `x` replaced by the breakpoint it is the same time as (if any).
double snap(double x, const std::vector<double>& bps);

struct Builder {
  Plan plan;
  std::vector<Citation> cites;   // one per stage (see the invariant above)
  std::vector<double> jumps;     // of the dynamics and the spec's predicates, sorted
  std::set<double> used_jumps;   // jump times some stage was split at

  /// Appends `s` (its id, reads, solve_once and bound filled in); returns its id.
  std::size_t add_stage(PlanStage s, Citation c, Frame fr);
  /// The slice ends of a formula with window ends `ends` over [0, end]:
  /// 0, the window ends, and (absolute frame) the jump times inside.
  std::vector<double> breakpoints(std::vector<double> ends, double end, Frame fr);
  /// Whether slice end `t` is a jump time rather than a window end.
  bool is_jump(double t, const std::vector<double>& ends) const;

  struct Mark {
    std::size_t stages = 0, groups = 0, memories = 0, notes = 0;
    std::size_t clock_samples = 0;
  };
  Mark mark() const {
    return {plan.stages.size(), plan.groups.size(), plan.memories.size(), plan.notes.size(), plan.clock_samples};
  }
  /// Undoes everything added after `m`.
  void rollback(Mark m);
  /// Writes every stage's `result` from its citation (numbers final).
  void cite_all();
};

/// One window of a reach group: `target` must hold at some time in [a, b].
struct Branch {
  double a = 0, b = 0;
  Formula target;
};

/// A disjunction of untils that share the constraint q (F: q = true,
/// G[0,b] q: the point window [b, b] with target q).
struct ReachGroup {
  Expr q = Expr::inf();
  std::string key;  // structural key of q: groups merge when their keys agree
  std::vector<Branch> branches;
  std::vector<Formula> members;
};

/// A branch's target as the slices read it: a state expression, or the value
/// of a nested formula solved once with the stages it hands over to.
struct Target {
  Expr value;
  std::vector<std::size_t> handover;
  /// The nested formula (null: a state target). Beside G conjuncts that
  /// still run at the hand-over, the slices plan it again with what remains
  /// of them carried in (Chain::plan_nested).
  Formula nested;
};

/// G[a,b] s, a conjunct.
struct GTerm {
  double a = 0, b = 0;
  Expr s;
  /// b is the planner's far end standing for inf (G[a, inf) s): what
  /// remains of it at a hand-over is unbounded too (Slicer::target_for).
  bool open = false;
};

/// Whether the window [a, b] (a < b) covers the slice [t0, t1].
bool covers(double a, double b, double t0, double t1);
/// min of the G conjuncts whose window covers [t0, t1] (+inf: none).
Expr avoid_active(const std::vector<GTerm>& gs, double t0, double t1);
/// A slice of W, the avoid value of the G conjuncts `gs`: their constraint
/// on [t0, t1], the next W slice (if any) through the terminal, +inf after
/// the last (the constraint at its end is applied by the projection). The
/// caller names the rule's tail and adds the stage.
PlanStage avoid_stage(const std::vector<GTerm>& gs, double t0, double t1, std::optional<std::size_t> w_next);

/// The slice ends of a chain: `ends` (0 and every window end, and what the
/// rule adds) as breakpoints over [0, max(B, E)], every window end of
/// `branches` and `gs` snapped to them; B (the reach horizon) and E (the
/// avoid horizon) snapped too.
std::vector<double> chain_breakpoints(Builder& b, const std::vector<double>& ends, std::vector<Branch*> branches,
                                      std::vector<GTerm>& gs, double& B, double& E, Frame fr);

/// What a rule asks the slicing engine for.
struct Chain {
  const char* rule = nullptr;        // the rule of the reach slices (planner.hpp's table)
  const char* base = nullptr;        // that rule's own result, if any
  std::optional<ReachGroup> reach;   // the reach part (none: avoid only)
  std::vector<Target> targets;       // one per branch of `reach`
  std::vector<GTerm> avoid;          // the G conjuncts (W of reach-always-avoid)
  Formula src;                       // the formula the stages compute
  bool bound = false;                // a target is a bound
  /// Plans a formula in the nested frame (the planner's own rules); set when
  /// a target is nested. The slices call it for a nested target together
  /// with the remaining windows of the G conjuncts at its hand-over.
  std::function<Target(const Formula&)> plan_nested;
  /// Hand-over times sampled per nested window where a G conjunct still runs
  /// at the hand-over (PlanOptions::clock_samples); 0: carry nothing (the
  /// unsound min of separately solved values, the checker's negative control).
  std::size_t clock_samples = 0;
};

/// Theorem 1 backward over the slices of `c`'s windows (split at jumps,
/// Algorithm 1): the avoid chain W and the reach chain, a W slice right
/// before the reach slice that reads it in lockstep (one group).
Value slice_chain(Builder& b, Chain c, Frame fr);

/// One reach task of a memory construction: its windows and constraint
/// (a reach group), the state target of each branch, its label.
struct MemoryTask {
  ReachGroup reach;
  std::vector<Expr> targets;  // one per branch of `reach`
  std::string label;
  Formula member;
};

/// A conjunction of reach tasks (clauses = {all}), or a disjunction of such
/// conjunctions (one clause per disjunct), with the G conjuncts of a
/// conjunction: planned through a discrete memory (memory_chain.cpp).
struct MemoryChain {
  std::vector<MemoryTask> tasks;
  std::vector<std::uint32_t> clauses;  // done once the achieved set contains one
  std::vector<GTerm> avoid;            // conjunction only: W = V of a finished memory state
  Formula src;
};

/// The memory construction (docs/memory.md): for every achieved set m, V_m
/// on every slice, its target at t the max over the tasks i not in m whose
/// window holds t of min(p_i, V_{m+i}(x, t)) read in lockstep, its
/// constraint the pending tasks' untils and the G parts; all the memory
/// states of a slice (and W) in one lockstep group. Returns V_{} at 0.
Value memory_chain(Builder& b, MemoryChain c, Frame fr);

/// Removes the stages nothing reads (e.g. the W slices before a reach
/// window, whose value no target needs) and renumbers the rest; returns the
/// answer with its references renumbered.
Expr drop_unread_stages(Builder& b, const Expr& answer);

}  // namespace hjc::planning
