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
#include "runtime/memory.hpp"
#include "runtime/pointwise.hpp"
#include "runtime/problem.hpp"
#include "runtime/solve_error.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <memory>
#include <vector>

namespace hjc::rt {


/// V(., t) at one time.
struct Snapshot {
  double t = 0.0;
  std::vector<double> values;  ///< Grid::size() values, flat layout
};

struct StageResult {
  std::vector<double> value_t0;    ///< V(., t0)
  std::vector<Snapshot> outputs;   ///< one per distinct output time, decreasing t
  std::size_t steps = 0;           ///< time steps taken (the group's)
  std::shared_ptr<const EdgeGhosts> edge_ghosts;  ///< value_t0's ghosts beyond the edges (for a stage that reads it as l)
  StepBounds step_bounds;          ///< the step bounds at t0 (likewise)
  /// A stage solved to convergence (Stage::converge): how it went.
  struct Convergence {
    double time = 0.0;       ///< solve time (t1 - t) at which it converged
    double residual = 0.0;   ///< the largest change of V over the last window (where the criterion looks)
    double largest_change = 0.0;  ///< ... at every node (the same without a band)
    double zero_set_time = 0.0;  ///< solve time after which no node's sign of V changed (0: none did)
    std::vector<double> residual_field;  ///< |V(t) - V(t + window)| per node at the end
  };
  std::optional<Convergence> convergence;
};

struct GroupResult {
  std::vector<StageResult> stages;  ///< in group order
  std::size_t steps = 0;            ///< time steps of the common time grid
  std::size_t rk_stages = 0;        ///< Runge-Kutta stages per step (settings.rk_order)
  double wall_seconds = 0.0;        ///< the whole solve, setup included
  std::uint64_t memory_bytes = 0;   ///< estimate_memory_bytes() of this solve
  MemoryBreakdown memory;           ///< ... and where those bytes go (this rank's)
};


/// Solves a lockstep group: all stages share [t0, t1] (throws SolveError
/// otherwise) and one time grid. Checks the memory estimate first and refuses
/// (SolveError with the figure and the limit) when it exceeds
/// settings.max_memory_bytes (or physical memory when that is 0).
GroupResult solve_group(const Grid& grid, std::span<const Stage> group,
                        const SolverSettings& settings = {});

/// The same for stages it may consume: once V(., t1) is made from a stage's
/// terminal l, that source and its terminal_ghosts are released (the last
/// reference to a field frees it) before the Runge-Kutta buffers are
/// allocated, so that l never adds to the solve's peak memory.
GroupResult solve_group(const Grid& grid, std::vector<Stage>&& group, const SolverSettings& settings = {});

/// One stage: solve_group of a group of one.
GroupResult solve_stage(const Grid& grid, const Stage& stage, const SolverSettings& settings = {});


}  // namespace hjc::rt
