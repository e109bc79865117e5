#pragma once
// solve_plan: the driver that solves a lowered plan (lower.hpp) unit by unit
// in order: each unit's sources are materialized over the grid from the
// results of the units before it (materialize), the unit is handed to
// rt::solve_group, and its results feed the next. A driver that solves
// stage by stage itself must do the same:
//  - a stage's terminal and any fixed-time reference V_k(x, s) read
//    results[k].value_t0 (so every unit needs the results before it);
//  - a terminal that is stage k's value carries stage k's edge_ghosts and
//    step_bounds (terminal_ghosts / terminal_bounds);
//  - the spec's value V(., 0) is plan.answer over the grid at t = 0 from the
//    stage results (answer_field()).

#include "compiler/lower/field.hpp"
#include "compiler/lower/lower.hpp"
#include "compiler/model/model.hpp"
#include "compiler/plan/plan.hpp"
#include "runtime/grid.hpp"
#include "runtime/problem.hpp"
#include "runtime/stage_solver.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace hjc {

/// The runtime dynamics of `lowered` over `grid` (inputs from `system`).
std::shared_ptr<const rt::Dynamics> materialize(const LoweredDynamics& lowered, const System& system,
                                                const rt::Grid& grid);
/// The same for the whole horizon: lower_dynamics(system) materialized.
std::shared_ptr<const rt::Dynamics> runtime_dynamics(const System& system, const rt::Grid& grid);

/// The runtime stage of `s` with dynamics `dynamics`, its fields evaluated
/// over `grid` from `values` (the results of the units before it).
rt::Stage materialize(const LoweredStage& s, std::shared_ptr<const rt::Dynamics> dynamics,
                      const std::shared_ptr<const rt::Grid>& grid, const StageValues& values);

/// How the solve_plan driver runs: the runtime's numerical settings, output times and callbacks.
struct DriverOptions {
  rt::SolverSettings solver;
  /// Absolute times at which every stage whose slice contains them keeps a
  /// snapshot (StageResult::outputs); t0 of each stage is always kept.
  std::vector<double> output_times;
  /// ... and with a step, the multiples of it in each stage's slice and its t0 and t1 (lower.hpp: snapshot_times).
  std::optional<double> output_every;
  /// How the stages of unbounded windows converge.
  ConvergeSettings converge{};
  /// After every time step: (plan stage id, t, steps of its unit so far).
  std::function<void(std::size_t stage, double t, std::size_t steps)> progress;
  /// After each unit: its stage ids and the runtime's result.
  std::function<void(const std::vector<std::size_t>& stages, const rt::GroupResult&)> unit_done;
  /// Set: every snapshot at an output time goes here when it is computed
  /// (plan stage id, t, V over the grid) instead of into
  /// StageResult::outputs (rt::SolverSettings::snapshot_sink).
  std::function<void(std::size_t stage, double t, std::span<const double> values)> snapshot;
  /// After each unit, for each of its stages: V(., t0) (StageResult::value_t0).
  std::function<void(std::size_t stage, std::span<const double> value_t0)> stage_value;
  /// false: a stage's V(., t0) and ghosts are freed once the units that read
  /// them are materialized (PlanSolution::stages then has them only for the
  /// stages the answer reads); for a caller that took them in stage_value.
  bool keep_stage_values = true;
};

struct PlanSolution {
  rt::Grid grid;  // a distributed solve: this rank's part (options.solver.domain->part)
  std::vector<rt::StageResult> stages;  // index = plan stage id
  std::vector<double> answer;           // V_spec(., 0) over the grid
  std::size_t steps = 0;                // time steps of all units
  double wall_seconds = 0;
};

/// Lowers `plan` on the grid of `axes` (default: the model's) and solves
/// every unit in order, then evaluates the answer. Throws rt::SolveError
/// (stage index = the plan's stage id) for numerical / resource failures.
PlanSolution solve_plan(const Model& model, const Plan& plan, const DriverOptions& options = {},
                        std::optional<std::vector<rt::Axis>> axes = std::nullopt);

/// plan.answer over the grid at t = 0 from solved stages.
std::vector<double> answer_field(const Plan& plan, const rt::Grid& grid, const StageValues& values);

}  // namespace hjc
