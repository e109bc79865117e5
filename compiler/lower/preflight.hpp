#pragma once
// preflight: what a solve of a plan is told before it starts, besides its
// memory (memory_budget.hpp): how many time steps it takes at least, and the
// one refusal of one that takes more than a solve may; predicates that are
// not finite on the grid (refused: a value function of them has no meaning);
// axes with fewer nodes than the scheme's stencil reads (a warning).
// `hjc check` and `hjc plan` say the step count and the warnings with the
// spec's own settings, compile() refuses with the settings it solves with.
//
// The step count is a lower bound: the runtime's CFL step is
//   dt = cfl / rate,  rate = max over nodes of sum_i alpha_i(x) / dx_i
// (global Lax-Friedrichs: sum_i max_x alpha_i / dx_i), where alpha_i bounds
// |f_i(x, t, u, d)| over the input sets from above. Here alpha_i is the exact
// maximum of |f_i| over the sets (no larger than any such bound), at a
// sample of the grid's nodes (no larger than the maximum over all of them),
// so the rate here is at most the runtime's and a slice takes at least
// ceil(length * rate / cfl) steps between two of its snapshot times (the
// solver lands on each). Dynamics that vary in t are sampled at several times of
// each slice, the smallest rate kept (an estimate then, not a bound).

#include "compiler/model/model.hpp"
#include "compiler/plan/plan.hpp"
#include "grammar/source.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace hjc {

struct ResolvedSettings;

/// The most time steps one solve may take (all its slices together): beyond
/// it the solve is refused at the interval that makes it so long.
inline constexpr double kMaxSolveSteps = 1e7;

/// Node updates per second and thread the time estimate assumes (WENO5,
/// RK3, double: the examples measure 40M to 110M per thread).
inline constexpr double kNodeUpdatesPerThreadSecond = 5e7;

struct StepEstimate {
  double steps = 0;          ///< time steps of the whole solve, at least
  double max_dt = 0;         ///< the largest CFL step on this grid (+inf: the dynamics do not move V)
  double node_updates = 0;   ///< grid nodes x steps x RK stages x stages in lockstep, over the units
  double seconds = 0;        ///< node_updates at kNodeUpdatesPerThreadSecond per thread
  int threads = 1;
  std::string grid;          ///< "81 x 81"
};

/// The time steps a solve of `plan` with `settings` takes at least (see above).
StepEstimate estimate_steps(const Model& model, const Plan& plan, const ResolvedSettings& settings);

/// "at least 1200 time steps on the 81 x 81 grid (a CFL step of at most
/// 0.0025 s), about 2 s of solving on 2 threads"
std::string describe(const StepEstimate& e);

/// An error at the interval of the spec that reaches furthest in time when
/// the solve takes more than kMaxSolveSteps steps; nullopt when it does not.
std::optional<Diagnostic> step_refusal(const Model& model, const Plan& plan, const ResolvedSettings& settings);

/// An error at the first predicate of the plan's spec that is not a finite
/// number (NaN, +-inf) at some node of the grid, at the start and end of
/// every stage (once when it does not depend on t); nullopt when all are
/// finite. Evaluated a block of nodes at a time: no array of the grid's size.
std::optional<Diagnostic> predicate_refusal(const Model& model, const Plan& plan, const ResolvedSettings& settings);

/// A warning at every state axis with fewer nodes than the derivative of
/// the settings' scheme reads around a node (2 x its ghost width + 1); with
/// the error estimate, also at every axis whose coarser grid has fewer
/// (the grid itself having enough): e is computed from that grid's V.
std::vector<Diagnostic> stencil_warnings(const Model& model, const ResolvedSettings& settings);

}  // namespace hjc
