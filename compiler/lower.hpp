#pragma once
// lower: Plan stages -> the runtime's stage problems (runtime/problem.hpp),
// and solve_plan(), the driver that solves a whole plan in order.
//
// Expressions are evaluated over the whole grid, never per node inside the
// stencil: constants are folded into Source::constant, expressions free of t
// become one Source::field per stage, expressions of t a Source::time_field
// callback (evaluated by the runtime once per time it needs), a bare lockstep
// reference V_k(x, t) a Source::stage_value of the group.
//
// Stage ordering and how results feed forward (what solve_plan does; a driver
// that solves stage by stage itself must do the same):
//  - units are solved in plan order: a unit is one stage, or one lockstep
//    group (its stages are consecutive in the plan, see verify());
//  - a stage's terminal l (and any fixed-time reference V_k(x, s), s = t0 of
//    stage k: the Theorem 1 port, or a nested target solved once) reads
//    results[k].value_t0, so every unit needs the results of the units
//    before it;
//  - a lockstep group is integrated by the runtime as one group on one time
//    grid: a tube that is a bare V_k(x, t) becomes Source::stage_value, a
//    composite one (reach-always-avoid: min(S2, V_W(x, t))) a
//    Source::stage_field evaluated at every step from the group's values at
//    that same t (no snapshots, no interpolation in t);
//  - the spec's value V(., 0) is plan.answer evaluated over the grid at t = 0
//    from the stage results (answer_field()).

#include "compiler/model.hpp"
#include "compiler/plan.hpp"
#include "runtime/grid.hpp"
#include "runtime/problem.hpp"
#include "runtime/stage_solver.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace hjc {

/// The model's grid axes (as declared).
std::vector<rt::Axis> grid_axes(const System& system);

/// What a stage reads: results of earlier stages (index = Stage::id; empty
/// value_t0 = not solved yet).
struct StageValues {
  std::vector<rt::StageResult> results;
};

/// Evaluates `e` over every node of `grid` at time t into `out` (grid.size()
/// values). Fixed-time stage references read `values`; a lockstep reference
/// V_k(x, t) reads `lockstep(k, t)` (may be null: then it is an error).
void evaluate_field(const Expr& e, const rt::Grid& grid, double t, const StageValues& values, std::span<double> out,
                    const std::function<std::span<const double>(std::size_t, double)>* lockstep = nullptr);

/// The dynamics f0 + G u + D d as runtime sources over `grid`; with a time
/// slice, each coefficient restricted to it first (restrict_to_slice), so a
/// piecewise-constant-in-t coefficient becomes a constant or a field there.
std::shared_ptr<const rt::Dynamics> lower_dynamics(const System& system, const rt::Grid& grid,
                                                   std::optional<std::pair<double, double>> slice = std::nullopt);

/// The units of a plan in solve order: each a list of stage ids (one stage or
/// one lockstep group).
std::vector<std::vector<std::size_t>> solve_units(const Plan& plan);

struct SolvePlanOptions {
  rt::SolverSettings solver;
  /// Absolute times at which every stage whose slice contains them keeps a
  /// snapshot (StageResult::outputs); t0 of each stage is always kept.
  std::vector<double> output_times;
  /// After every time step: (plan stage id, t, steps of its unit so far).
  std::function<void(std::size_t stage, double t, std::size_t steps)> progress;
  /// After each unit: its stage ids and the runtime's result.
  std::function<void(const std::vector<std::size_t>& stages, const rt::GroupResult&)> unit_done;
};

struct PlanSolution {
  rt::Grid grid;
  std::vector<rt::StageResult> stages;  // index = Stage::id
  std::vector<double> answer;           // V_spec(., 0) over the grid
  std::size_t steps = 0;                // time steps of all units
  double wall_seconds = 0;
};

/// Lowers and solves every unit of `plan` in order on the grid of `axes`
/// (default: the model's), then evaluates the answer. Throws rt::SolveError
/// (stage index = the plan's stage id) for numerical / resource failures.
PlanSolution solve_plan(const Model& model, const Plan& plan, const SolvePlanOptions& options = {},
                        std::optional<std::vector<rt::Axis>> axes = std::nullopt);

/// plan.answer over the grid at t = 0 from solved stages.
std::vector<double> answer_field(const Plan& plan, const rt::Grid& grid, const StageValues& values);

}  // namespace hjc
