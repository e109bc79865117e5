#pragma once
// reasons: why a formula is outside the exactly decomposable fragment (NotExact),
// the rule names of planner.hpp's table, and where a spec stands (Classification).
//
// The planner asks these questions at every node; when the answer is "no
// rule", the NotExact value becomes the one diagnostic of `hjc plan`: it
// points at the subformula, names the rule that was tried, says why it does
// not apply, and suggests a rewrite (or `--bound under`) where one exists.

#include "compiler/model/model.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hjc {

/// A formula outside the exactly-decomposable fragment.
struct NotExact {
  Formula where;                         // the subformula (its span is reported)
  std::string rule;                      // the rule that was tried, e.g. "always: G[a,b] S"
  std::string why;                       // why it does not apply
  std::vector<std::string> suggestions;  // rewrites / options, each one line
  bool boundable = false;                // `--bound under` would plan it as max(V1, V2)
};

/// Where a formula stands: exactly decomposable (the rule at its top and
/// the number of stages its plan has), or not (why).
struct Classification {
  bool exact = false;
  std::string rule;                // exact: the rule at the top of the formula
  std::size_t stages = 0;          // exact: stages of the plan
  std::optional<NotExact> reason;  // !exact
};

/// Thrown inside the planner; plan() turns it into a DiagnosticError.
struct NotExactError {
  NotExact reason;
};

/// The diagnostic `hjc plan` reports for `n` (source text of the subformula
/// quoted from `source` when available); `bound_under_asked`: the caller
/// passed `--bound under`, and a note says why it does not apply.
Diagnostic to_diagnostic(const NotExact& n, const SourceFile* source, bool bound_under_asked = false);

/// `span` widened to balanced parentheses (parsers drop the outer ones of operands).
SourceSpan balanced_span(const SourceSpan& span, const SourceFile* source);

/// The subformula as the user wrote it (source text), or as printed.
std::string quote(const Formula& f, const SourceFile* source);

/// Rule names and the paper results they rest on (for plan printers).
namespace rules {
inline constexpr const char* state = "state formula: V = S(x, t), no stage";
inline constexpr const char* until = "until: S1 U[a,b] S2";
inline constexpr const char* eventually = "eventually: F[a,b] S = true U[a,b] S";
inline constexpr const char* always = "always: G[a,b] S";
inline constexpr const char* release = "release: S1 R[a,b] S2 = !(!S1 U[a,b] !S2)";
inline constexpr const char* gra = "GRA form: (S1 U[0,b] S2) | G[0,b] S1";
inline constexpr const char* disjunction = "disjunction of untils sharing their constraint";
inline constexpr const char* nested = "nested target: S1 U[a,b] Phi, Phi temporal";
inline constexpr const char* reach_always_avoid = "reach-always-avoid: G S & (S1 U S2)";
inline constexpr const char* memory =
    "memory: conjunction of reach tasks, one GRA value V_m per set m of achieved tasks";
inline constexpr const char* bound = "under-approximation: max(V1, V2) <= V[J1 | J2] (--bound under)";
inline constexpr const char* recurrence =
    "recurrence: G[0,H] F[0,T] S (H finite or inf) through a clock c, the time since the last visit";
}  // namespace rules

/// Why a stage is exact: what its tubes combine and why that combination is
/// the value of the rest of the task (PlanStage::exactness; the audit table
/// of docs/exactness.md has one row per entry).
namespace exact_because {
inline constexpr const char* gra = "the GRA value of its tubes, all state functions (Theorem 2)";
inline constexpr const char* avoid =
    "the avoid value of the G conjuncts whose window covers the slice, the later slices through the terminal "
    "(Theorem 1)";
inline constexpr const char* reach = "target and constraint are state functions at the reach time (Theorem 2)";
inline constexpr const char* reach_always_avoid =
    "the target min(r, W(x, t)) pairs r, a state function at the reach time, with W, the value of the G conjuncts "
    "from there, in lockstep (dynamic programming at the reach time)";
inline constexpr const char* nested =
    "the nested target's value at the hand-over is the value of all that remains: no G conjunct runs past the "
    "hand-over (dynamic programming at the reach time)";
inline constexpr const char* nested_carried =
    "the nested target is planned with what remains of the G conjuncts at the hand-over carried in: the value of "
    "all that remains (dynamic programming at the reach time)";
inline constexpr const char* nested_clock =
    "up to the hand-over clock: the nested target is planned with the G conjuncts' remaining windows for any "
    "hand-over in [{}, {}] carried in, a stronger task, so V is from below and converges as the clock step shrinks "
    "(--clock-samples)";
inline constexpr const char* release =
    "the negation of the dual until's GRA, trajectory by trajectory (Lemma 2), its tubes state functions";
inline constexpr const char* negated_chain =
    "the negation, trajectory by trajectory (Lemma 2), of an exact chain with state tubes";
inline constexpr const char* memory =
    "the target max_i min(p_i, V_{m+i}(x, t)) pairs each claimed task's target p_i, a state function at the claim, "
    "with the value of the tasks still to do from there; the achieved sets worth keeping form a chain "
    "(docs/memory.md)";
inline constexpr const char* recurrence =
    "the target min(p, V(x, 0)) pairs a visit's p with V at clock 0, the value of every window still to come "
    "from the visit (dynamic programming at each visit, the clock c' = 1 reset to 0 there); V(x, c) of "
    "G[0,H] F[0,T] p decreases to its limit as H grows, which the solve follows to convergence (docs/recurrence.md)";
inline constexpr const char* recurrence_finite =
    "the target min(p, V(x, 0)) pairs a visit's p with V at clock 0, the value of every window still to come "
    "from the visit (dynamic programming at each visit, the clock c' = 1 reset to 0 there); solved backward from "
    "t = H + T, where every window has closed and nothing is owed (docs/recurrence.md)";
inline constexpr const char* bound =
    "sound under-approximation: part of max(V1, V2) <= V[J1 | J2] (--bound under), or it reads such a part";
}  // namespace exact_because

/// Reasons, one per pattern (used by the planner; tests match their text).
namespace reasons {
NotExact always_of_temporal(const Formula& g);
NotExact until_constraint_temporal(const Formula& u);
NotExact release_temporal(const Formula& r);
NotExact disjunction_different_constraints(const Formula& disj, const Formula& a, const Formula& b);
NotExact disjunction_not_reach(const Formula& disj, const Formula& member);
NotExact conjunction_of_reaches(const Formula& conj, const std::vector<Formula>& tasks, std::size_t limit);
NotExact memory_temporal_target(const Formula& conj, const Formula& task, const Formula& target);
NotExact memory_dnf_shared(const Formula& disj, const Formula& member);
NotExact conjunction_member(const Formula& conj, const Formula& member);
NotExact nested_time_varying(const Formula& outer, const Formula& inner, const std::string& cause);
/// A recurrence G[a,inf) Phi outside what the clock rule solves: `why`
/// from grammar/messages.hpp's recurrence_* messages.
NotExact recurrence(const Formula& where, std::string why);
}  // namespace reasons

}  // namespace hjc
