#pragma once
// Closed-loop simulation of a compiled spec: x' = f(x, u*, d, t) from t = 0
// to the spec's horizon under the plan-following controller
// (controller.hpp), with a disturbance that is the worst case, zero, drawn
// at random, or read from a file.
//
// Integration: the control and the disturbance are chosen at each sample
// time and held over the step (a sampled-data loop, as a digital controller
// runs); the state is integrated over the step with classical RK4 (the
// coefficients of the dynamics may depend on x and t). The steps are uniform
// between the plan's breakpoints (every stage's t0 and t1), no longer than
// the grid's CFL step cfl / sum_i(alpha_i / h_i), with alpha_i the largest
// |x_i'| the dynamics allow over the grid.

#include "behaviour/controller.hpp"
#include "behaviour/trace.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hjc {

/// How the disturbance acts.
struct DisturbancePolicy {
  enum class Kind { worst, zero, random, file };
  Kind kind = Kind::worst;
  std::uint64_t seed = 1;  ///< random: the seed (the draws are a function of it only)
  Trace file;              ///< file: columns t, d[0], ..., held from each sample to the next

  /// "worst" | "zero" | "random[:SEED]" | a path to a CSV (read here);
  /// throws std::invalid_argument / TraceError naming the argument.
  static DisturbancePolicy parse(const std::string& text);
  std::string describe() const;
};

struct SimulationOptions {
  DisturbancePolicy disturbance;
  double dt = 0.0;  ///< the step; 0: the grid's CFL step (cfl_step()); a longer one is cut to it
};

/// The most samples a simulated trace holds (a --dt that asks for more is refused).
inline constexpr double kMaxTraceSamples = 1e7;

struct Simulation {
  Trace trace;                        ///< t, the states, u[i], d[k], V, stage (1-based; 0: none)
  std::vector<ControlEvent> events;   ///< hand-overs, in time order
  std::string choice;                 ///< the branch committed to at the start (empty: none to choose)
  double value_at_start = 0.0;        ///< the answer V(x0, 0)
  double dt = 0.0;                    ///< the step used
  std::vector<std::string> warnings;  ///< e.g. a --dt longer than the CFL step, cut to it
  bool left_grid = false;             ///< the state left the grid's box (see PlanController::task_value)
};

/// The default step: cfl / sum_i(alpha_i / h_i), alpha_i the largest |x_i'|
/// over the grid (f0, G and D bounded node by node; time-varying
/// coefficients at every breakpoint and midpoint); cfl from the file's
/// settings (0.75 when absent).
double cfl_step(const PlanController& controller);

/// Simulates from x0 (one coordinate per axis, in the grid's box). Throws
/// std::invalid_argument for a bad start, a disturbance file that does not
/// cover the horizon or leaves the disturbance set, and for a file that
/// lacks the time history the controller needs (Solution says how to fix it).
Simulation simulate(const PlanController& controller, const std::vector<double>& x0,
                    const SimulationOptions& options = {});

/// The trace's column names for a solution: t, states, u[i], d[k], V, stage.
std::vector<std::string> trace_columns(const Solution& solution);

}  // namespace hjc
