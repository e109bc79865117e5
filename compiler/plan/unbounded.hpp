#pragma once
// unbounded: windows [a, inf) (G, F, U, R), planned by truncation and solved
// to convergence.
//
// For a time-invariant problem (dynamics, predicates and their sets free of
// t) the value of a window [a, b] depends on the time left, and as b grows
// it converges to the value of [a, inf) wherever that exists. The planner
// therefore plans the formula with every `inf` replaced by a far end E past
// every finite breakpoint, and marks the stages that end at E `converge`:
// the solver integrates them backward until V stops changing (the
// criterion, runtime/convergence.hpp) and takes that V as the stage's value
// at t0, whatever E was. Only the stages that end at E may reach past the
// finite breakpoints; a plan that would cut the unbounded part of a window
// anywhere else (a truncation, not the limit) is refused.
#include "compiler/model/model.hpp"
#include "compiler/plan/plan.hpp"
#include "compiler/plan/reasons.hpp"

#include <optional>

namespace hjc::planning {

/// Whether some window of `f` is [a, inf).
bool has_unbounded(const Formula& f);

/// The first [a, inf) subformula of `f` (pre-order), or null.
Formula first_unbounded(const Formula& f);

/// The latest time the finite windows of `f` reach (offsets of enclosing
/// operators added), an unbounded window [a, inf) counted as a.
double finite_horizon(const Formula& f);

/// `f` with every window [a, inf) replaced by [a, end].
Formula truncate_unbounded(const Formula& f, double end);

/// Throws DiagnosticError when the problem of `f` depends on t: an
/// unbounded window needs a time-invariant problem. The error stands at the
/// first `t` that breaks it (in the dynamics or a predicate), with a note
/// at the window.
void require_time_invariant(const Model& m, const Formula& f);

/// Marks the stages of `p` that end at `end` (the far end standing for inf)
/// `converge`; the reason when some stage ends past `finite` but before
/// `end`, or a marked stage's tubes depend on t ("where": the unbounded
/// subformula the reason stands at).
std::optional<NotExact> mark_converging(Plan& p, double finite, double end, const Formula& where);

}  // namespace hjc::planning
