#pragma once
// The GRA stage solver: one stage, or a lockstep group of stages on one time
// grid, solved backward in time (see problem.hpp for the sign conventions).
//
// Per time step (from t to t - dt, dt from the CFL condition over every stage
// of the group, shortened so that steps land exactly on t0 and on every
// output time of any stage of the group):
//   for each stage k in group order:
//     TVD-RK (order settings.rk_order) of  v_s = Hhat(v)  in s = t1 - t,
//       Hhat = H(x, t, (p- + p+)/2) + sum_i alpha_i (p+_i - p-_i) / 2
//       (Lax-Friedrichs; p-/p+ the left/right derivatives of the scheme);
//     v <- min(q(., t - dt), max(r(., t - dt), v))
//       (a stage_value tube reads stage j < k of the group at t - dt).
// Work is split into slabs along axis 0 (parallel.hpp); the result does not
// depend on the thread count, bit for bit.

#include "runtime/edge_bounds.hpp"
#include "runtime/grid.hpp"
#include "runtime/input_set.hpp"
#include "runtime/problem.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace hjc::rt {

/// A numerical or resource failure of a solve: NaN in a coefficient, tube or
/// value, a non-finite terminal value, memory over the limit, malformed input.
/// `stage()` is the stage's index in the group passed to solve_group.
class SolveError : public std::runtime_error {
 public:
  SolveError(std::size_t stage, const std::string& message)
      : std::runtime_error(message), stage_(stage) {}
  std::size_t stage() const { return stage_; }

 private:
  std::size_t stage_;
};

/// V(., t) at one time.
struct Snapshot {
  double t = 0.0;
  std::vector<double> values;  ///< Grid::size() values, flat layout
};

struct StageResult {
  std::vector<double> value_t0;    ///< V(., t0)
  std::vector<Snapshot> outputs;   ///< one per distinct output time, decreasing t
  std::size_t steps = 0;           ///< time steps taken (the group's)
  EdgeGhosts edge_ghosts;          ///< value_t0's ghosts beyond the edges (for a stage that reads it as l)
  StepBounds step_bounds;          ///< the step bounds at t0 (likewise)
};

struct GroupResult {
  std::vector<StageResult> stages;  ///< in group order
  std::size_t steps = 0;            ///< time steps of the common time grid
  std::size_t rk_stages = 0;        ///< Runge-Kutta stages per step (settings.rk_order)
  double wall_seconds = 0.0;        ///< the whole solve, setup included
  std::uint64_t memory_bytes = 0;   ///< estimate_memory_bytes() of this solve
};

/// Bytes the solver will hold for this group: value arrays and Runge-Kutta
/// buffers, fields it is given and buffers for time-dependent sources,
/// snapshots, per-thread scratch.
std::uint64_t estimate_memory_bytes(const Grid& grid, std::span<const Stage> group,
                                    const SolverSettings& settings);

/// The same from counts alone, before any field is built (the compiler can
/// refuse a plan before evaluating expressions over a huge grid).
struct MemoryCounts {
  std::size_t stages = 1;       ///< stages solved together (a lockstep group)
  std::size_t fields = 0;       ///< field and time_field sources (coefficients, tubes, terminal), all stages
  std::size_t snapshots = 0;    ///< distinct output times, summed over the stages
};
std::uint64_t estimate_memory_bytes(const Grid& grid, const MemoryCounts& counts, const SolverSettings& settings);

/// Solves a lockstep group: all stages share [t0, t1] (throws SolveError
/// otherwise) and one time grid. Checks the memory estimate first and refuses
/// (SolveError with the figure and the limit) when it exceeds
/// settings.max_memory_bytes (or physical memory when that is 0).
GroupResult solve_group(const Grid& grid, std::span<const Stage> group,
                        const SolverSettings& settings = {});

/// One stage: solve_group of a group of one.
GroupResult solve_stage(const Grid& grid, const Stage& stage, const SolverSettings& settings = {});

/// f0, G, D of the dynamics at one grid node and time (sources evaluated there;
/// time fields are evaluated over the whole grid, so this is for controllers
/// and tests, not inner loops). G row-major n x nu, D row-major n x nd.
struct AffineCoefficients {
  std::vector<double> f0, G, D;
};
AffineCoefficients coefficients_at(const Dynamics& dyn, const Grid& grid, std::size_t node, double t);

/// The same at any point x of the grid's box: field sources interpolated
/// multilinearly between the nodes (interpolate.hpp), time fields evaluated at
/// t over the grid and then interpolated. Throws OutsideGrid.
AffineCoefficients coefficients_at_point(const Dynamics& dyn, const Grid& grid, std::span<const double> x, double t);

/// H(x, t, p) = p . f0 + sigma_U(G^T p) - sigma_D(-D^T p) at one point.
double hamiltonian(const Dynamics& dyn, const AffineCoefficients& c, std::span<const double> p);

/// The control that maximizes p . G u over U (p = grad V at the point).
std::vector<double> optimal_control(const Dynamics& dyn, const AffineCoefficients& c,
                                    std::span<const double> grad);
/// The disturbance that minimizes p . D d over the disturbance set.
std::vector<double> worst_disturbance(const Dynamics& dyn, const AffineCoefficients& c,
                                      std::span<const double> grad);

/// optimal_control / worst_disturbance at a point x and time t, with the
/// coefficients of coefficients_at_point (grad = grad V(x, t), e.g. from
/// interpolate_gradient).
std::vector<double> optimal_control(const Dynamics& dyn, const Grid& grid, std::span<const double> grad,
                                    std::span<const double> x, double t);
std::vector<double> worst_disturbance(const Dynamics& dyn, const Grid& grid, std::span<const double> grad,
                                      std::span<const double> x, double t);

}  // namespace hjc::rt
