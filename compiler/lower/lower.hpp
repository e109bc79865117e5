#pragma once
// lower: (Model, Plan, settings) -> LoweredPlan, the runtime's view of a plan
// before any value is computed: which kind of rt::Source every tube, terminal
// and dynamics coefficient becomes, the units of solve order, and what each
// stage carries over from the one whose value is its terminal. Printed by
// `hjc plan --emit lowered` (to_text); materialized and solved unit by unit by
// solve_plan() (solve_plan.hpp).
//
// Invariants established (relied on by solve_plan):
//  - units are in plan order: a unit is one stage, or one lockstep group (its
//    stages consecutive in the plan, see verify()); every fixed-time
//    reference V_k(x, s) (the Theorem 1 port, or a nested target solved once)
//    in a unit reads a stage of an earlier unit;
//  - expressions are evaluated over the whole grid: constants become
//    `constant`, expressions free of t a `field` (evaluated once, at the
//    stage's t1), expressions of t a `time_field` (evaluated by the runtime
//    at each time it needs), a bare lockstep reference V_k(x, t) a
//    `stage_value` of the unit, a composite one (reach-always-avoid:
//    min(S2, V_W(x, t))) a `stage_field` evaluated at every step from the
//    unit's values at that same t (no snapshots, no interpolation in t);
//  - a terminal is a constant or a field at t1; when it is a bare V_k(x, t1),
//    `terminal_from` = k: the stage then carries stage k's edge ghosts and
//    step bounds (rt::Stage::terminal_ghosts / terminal_bounds), so a stage
//    split in time solves as the whole did;
//  - the dynamics f0 + G u + D d of a stage are restricted to its slice
//    (restrict_to_slice), so a piecewise-constant-in-t coefficient is a
//    constant or a field there.

#include "compiler/model/model.hpp"
#include "compiler/plan/plan.hpp"
#include "runtime/grid.hpp"

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hjc {

/// How an expression reaches the runtime (the kinds of rt::Source).
struct LoweredSource {
  enum class Kind { constant, field, time_field, stage_value, stage_field };
  Kind kind = Kind::constant;
  Expr expr = Expr::neg_inf();     // what is evaluated (constant: its value)
  double at = 0;                   // field: the time it is evaluated at
  std::size_t slot = 0;            // stage_value: the stage's position in its unit
  std::vector<std::size_t> slots;  // stage_field: positions in the unit it reads at the current t
  std::vector<std::size_t> ids;    // stage_field: their plan stage ids (same order)
};

/// A dynamics coefficient that is a field of one state axis only (no t, no
/// stage value) on a grid of more than one axis: that axis. It reaches the
/// runtime as rt::Source::axis_field, that axis's values alone.
std::optional<std::size_t> coefficient_axis(const LoweredSource& s, std::size_t dims);

/// A target or constraint that is a field of fewer than all `dims` state
/// axes (no t, no stage value): those axes (sorted; none for a field of no
/// state). It reaches the runtime as rt::Source::sub_field, its values on
/// the grid those axes span.
std::optional<std::vector<std::size_t>> tube_axes(const LoweredSource& s, std::size_t dims);

/// A target or constraint that reads every axis but is a min or max of
/// operands that each read some and fewer than all of them (no t, no stage
/// value), at most rt::SubField::kMaxParts: the warehouse's max(rA, rB),
/// rA of A's position and rB of B's. It reaches the runtime as
/// rt::Source::min_of / max_of of sub fields, one per operand in order (the
/// fold the field evaluator makes, so the same doubles).
struct TubeFold {
  bool is_min = true;
  std::vector<Expr> operands;
  std::vector<std::vector<std::size_t>> axes;  // per operand, as tube_axes gives them
};
std::optional<TubeFold> tube_fold(const LoweredSource& s, std::size_t dims);

/// The dynamics on one slice (the whole horizon when `slice` is empty).
struct LoweredDynamics {
  std::optional<std::pair<double, double>> slice;
  std::vector<LoweredSource> f0;  // per state
  std::vector<LoweredSource> G;   // state-major: G[i * nu + j]
  std::vector<LoweredSource> D;   // state-major: D[i * nd + k]
};

/// How the stages of unbounded windows (PlanStage::converge) are solved:
/// backward until V changes by at most `tolerance` at every node over one
/// `window` of solve time (runtime/convergence.hpp), for at most `max_time`
/// (then the solve stops with the time and the residual). docs/convergence.md.
struct ConvergeSettings {
  double tolerance = 1e-4;
  double window = 1.0;
  double max_time = 100.0;
  /// The tolerance holds where |V| <= band, the zero set's neighbourhood
  /// (inf: at every node, the default).
  double band = std::numeric_limits<double>::infinity();
};

struct LoweredStage {
  std::size_t id = 0;  // the plan's stage
  double t0 = 0, t1 = 0;
  std::size_t dynamics = 0;  // index in LoweredUnit::dynamics
  LoweredSource target, constraint, terminal;
  std::optional<std::size_t> terminal_from;  // see the invariants above
  std::vector<double> output_times;          // snapshot_times() of the stage (none but t0 for a converge stage)
  std::optional<ConvergeSettings> converge;  // solved to convergence (PlanStage::converge)
  /// A recurrence (PlanStage::recur): the driver solves it pass after pass,
  /// its target reading its own previous V(., t0), until that converges
  /// (these settings; the window is one period t1 - t0).
  std::optional<ConvergeSettings> recur;
  std::optional<double> recur_horizon;  // a finite recurrence's H (PlanStage::recur_horizon)
  std::size_t clock_steps = 0;  // ... on the clock nodes j (t1 - t0) / clock_steps (output_times: j >= 1)
};

struct LoweredUnit {
  std::vector<LoweredStage> stages;      // one, or a lockstep group
  std::vector<LoweredDynamics> dynamics;  // one per distinct slice of its stages
};

struct LoweredPlan {
  std::string spec;
  std::vector<rt::Axis> axes;  // the grid
  std::vector<LoweredUnit> units;
  LoweredSource answer;        // V_spec(., 0): a field at t = 0 (or a constant)
  std::size_t stages = 0;      // of the plan
};

/// What lowering needs besides the plan.
struct LowerSettings {
  std::optional<std::vector<rt::Axis>> axes;  // the grid (default: the model's)
  std::vector<double> output_times;           // absolute; every stage whose slice holds one keeps a snapshot
  std::optional<double> output_every;         // every stage keeps the multiples of it in its slice, t0 and t1
  ConvergeSettings converge{};                // a converge stage is lowered to [t0, t0 + max_time]
};

/// The snapshot times of a stage on [t0, t1] (ascending, no duplicates):
/// the listed `times` inside the slice (absolute times: none for a stage
/// solved once, whose slice is relative to its own start), and with `every`
/// the multiples of it inside the slice plus t0 and t1 (in the slice's own
/// times, relative ones included). A multiple within 1e-9 of t0 or t1 is
/// that end. Throws std::invalid_argument for a step that is not > 0 or
/// that would give a stage more than a million snapshots.
std::vector<double> snapshot_times(double t0, double t1, bool solve_once, const std::vector<double>& times,
                                   std::optional<double> every);
/// A recurrence's snapshot times: its clock nodes j (t1 - t0) / steps, j = 1..steps.
std::vector<double> clock_times(double t0, double t1, std::size_t steps);

/// Lowers `plan` (see the invariants above). Throws std::logic_error for a
/// plan that breaks verify()'s invariants (a lockstep reference outside its
/// group).
LoweredPlan lower(const Model& model, const Plan& plan, const LowerSettings& settings = {});

/// The dynamics of `system` as sources, restricted to `slice` when given.
LoweredDynamics lower_dynamics(const System& system, std::optional<std::pair<double, double>> slice = std::nullopt);

/// Human-readable lowered plan (what `hjc plan --emit lowered` prints).
std::string to_text(const LoweredPlan& lowered);

}  // namespace hjc
