#pragma once
// The plan: a spec's value as a backward-ordered chain (DAG) of GRA stages.
//
// Invariants (established by plan(), checked by verify(), relied on by
// lower() and the solve driver):
//  - stages are in solve order: every stage reads only stages with a smaller
//    index (the stages it depends on are solved first);
//  - a stage is one GRA instance (r, q, l; t1) on the slice [t0, t1], t0 < t1:
//    r = target, q = constraint: expressions of (x, t); l = terminal: an
//    expression of x, evaluated at t = t1 (it may mention t: that means t1);
//  - a reference V_k(x, s) at a fixed time s (Expr::stage_value(k, s)) reads
//    stage k's value at its t0 (s == stages[k].t0): the terminal port of
//    Theorem 1 / Corollary 1, or a nested target solved once;
//  - a reference V_k(x, t) at the current time (lockstep) appears only in
//    targets, between stages of the same lockstep group (same slice, k earlier
//    in the group): the runtime integrates the group on one time grid;
//  - stage times are absolute (spec evaluated at t = 0), except stages with
//    `solve_once` (nested targets of a time-invariant problem), whose slice is
//    relative to their own start; they are read only at their t0;
//  - `answer` is an expression of x over stage values at fixed times (and the
//    state formulas fixed at t = 0): V_spec(x, 0).
// Printers: to_text (what `hjc plan` shows), to_dot, to_json (stable, see
// docs/plan-json.md).

#include "compiler/model/model.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hjc {

/// One GRA stage of a plan (the compiler's; rt::Stage is the runtime problem it is lowered to).
struct PlanStage {
  std::size_t id = 0;      // index in Plan::stages (printed 1-based: "stage 1")
  double t0 = 0, t1 = 0;   // the slice
  Expr target = Expr::neg_inf();    // r(x, t)
  Expr constraint = Expr::inf();    // q(x, t)
  Expr terminal = Expr::neg_inf();  // l(x) (at t = t1)
  std::optional<std::size_t> downstream;  // the stage whose V(., t1) enters l (Theorem 1 / Corollary 1)
  std::vector<std::size_t> reads;         // every stage this one reads (sorted)
  std::optional<std::size_t> group;       // lockstep group (index in Plan::groups)
  std::string rule;     // the decomposition rule (planner.hpp's table)
  std::string result;   // the paper result it rests on
  /// Why the stage's value is exact ("exact: ..."), or in what sense it bounds
  /// ("sound under-approximation: ..."): what its tubes combine and why that
  /// combination is the value of the rest of the task (docs/exactness.md).
  std::string exactness;
  std::string formula;  // the subformula this stage computes (part of)
  SourceSpan span;      // of that subformula
  /// What reaching the target means for the controller: success (empty), or
  /// hand over to these stages (nested targets / reach-always-avoid).
  std::vector<std::size_t> handover;
  bool bound = false;       // part of a sound under-approximation (`--bound under`)
  bool solve_once = false;  // nested target of a time-invariant problem (relative times)
  /// Part of an unbounded window [a, inf) (unbounded.hpp): t1 stands for
  /// inf, and the stage is solved backward until V converges; its value at
  /// t0 is that limit.
  bool converge = false;
  /// Recurrence through a clock (docs/recurrence.md): `G[0,inf) F[0,T] p`.
  /// The state is extended by the clock c in [0, T], the time since p last
  /// held; the stage's times are c (its slice [0, T]). Its target
  /// min(p, V_self(x, 0)) is the reset (a visit, the clock back at 0), the
  /// only place a stage reads itself; V(x, c) is solved backward in time
  /// on the clock's nodes until V(x, 0) converges
  /// (compiler/lower/recurrence_clock.hpp). Reaching the target hands over
  /// to itself with the clock reset.
  bool recur = false;
  /// A recurrence's clock steps per period (PlanOptions::clock_samples):
  /// V is solved on the clock nodes j T / clock_steps, j = 0..clock_steps.
  std::size_t clock_steps = 0;
  /// A finite recurrence `G[0,H] F[0,T] p`: H. Its solve runs exactly H + T
  /// of solve time from the far end, where nothing is owed (none: to
  /// convergence, `G[0,inf)`).
  std::optional<double> recur_horizon;
  /// Memory construction (docs/memory.md): the stage is V_m of Plan::memories[*memory_of],
  /// m = `memory` (bit i: task i achieved); the G parts' W is V_m of a finished m.
  std::optional<std::size_t> memory_of;
  std::uint32_t memory = 0;
};

/// A conjunction (or a disjunction of conjunctions) of reach tasks planned
/// through a discrete memory of the tasks achieved (docs/memory.md).
struct MemoryInfo {
  std::vector<std::string> tasks;     // labels (`hjc eval --memory a,b`), bit i = task i
  std::vector<std::string> formulas;  // each task's formula
  std::vector<std::uint32_t> clauses; // the spec holds once the achieved set contains one of these
  std::string formula;                // the whole formula
};

struct LockstepGroup {
  std::vector<std::size_t> stages;  // in solve order; all on [t0, t1]
  double t0 = 0, t1 = 0;
};

struct Plan {
  std::string spec;     // the spec's name
  std::string formula;  // NNF, after simplification
  SourceSpan span;
  std::vector<PlanStage> stages;  // solve order
  std::vector<LockstepGroup> groups;
  Expr answer;                            // V_spec(x, 0)
  std::optional<std::size_t> answer_stage;  // the stage whose V(., 0) answers (none: a state formula)
  std::vector<double> jump_times;         // where stages were split (Algorithm 1)
  /// The far end that stands for inf in the stages marked `converge` (a
  /// formula with an unbounded window); every other stage ends before it.
  std::optional<double> unbounded_end;
  bool bound = false;                     // the answer is an under-approximation
  /// Hand-over times sampled per window of a nested target beside a running
  /// G (PlanOptions::clock_samples); 0: the plan has no hand-over clock.
  std::size_t clock_samples = 0;
  std::vector<std::string> notes;         // e.g. which disjunctions were bounded
  std::vector<Diagnostic> warnings;       // about the request (not printed by to_text / to_json)
  std::vector<std::pair<std::string, std::string>> predicates;  // name -> definition text
  std::vector<MemoryInfo> memories;       // memory constructions (stages name theirs by memory_of)
};

/// "{a, b}" ("{}" for none): the achieved set `m` of memory `info`.
std::string memory_label(const MemoryInfo& info, std::uint32_t m);

/// Human-readable plan (stages in solve order = backward in time).
std::string to_text(const Plan& p);
/// Graphviz DOT of the stage DAG.
std::string to_dot(const Plan& p);
/// The stable JSON form (docs/plan-json.md).
nlohmann::json to_json(const Plan& p);
/// Checks the invariants above; returns what is violated (empty: fine).
std::vector<std::string> verify(const Plan& p);

}  // namespace hjc
