#pragma once
// recurrence_clock: the driver of a recurrence stage (PlanStage::recur,
// docs/recurrence.md), `G[0,inf) F[0,T] p` with the constraint q of every
// period (or the finite `G[0,H] F[0,T] p`), solved on the state extended by
// a clock c in [0, T], the time since p last held.
//
// V(x, c) is kept on the clock's nodes c_j = j dc, dc = T / K (K clock
// steps, PlanStage::clock_steps): K + 1 rows of the grid. One backward
// block of solve time dc moves every row one clock node down (c' = 1) while
// x follows the game:
//   row_j(t - dc) = min(q, max(E(row_{j+1}(t)), min(p, row_0(t - dc))))  j = 1..K-1
//   row_K(t - dc) = min(q, min(p, row_0(t - dc)))   (c beyond T: -inf; only a visit now)
//   row_0(t - dc) = E(row_1(t))                     (a visit at c = 0 restarts the same clock)
// E is the GRA solve of one block (constraint q, no target: runtime's
// solve_group, all rows in one group on one time grid); min(p, row_0) is
// the reset: a visit (p) with the clock back at 0. The reset is sampled at
// the block ends, so a visit counts at the clock's nodes: V is from below
// by what the controller can gain between two of them, and converges as dc
// shrinks (more clock steps). The rows start at min(q, max p) (above the
// value, below "no obligation"), so V decreases to the limit of
// G[0,H] F[0,T] p as H grows; the solve stops once row_0 changed by at most
// the tolerance (where |V| <= band) over one window of solve time (whole
// blocks), or fails after max_time. Distributed: the figures are reduced
// over the ranks; each rank's rows cover its part, halos included.

#include "compiler/lower/lower.hpp"
#include "runtime/problem.hpp"
#include "runtime/stage_solver.hpp"

#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

namespace hjc {

/// Solves the recurrence whose runtime stage `make` materializes from the
/// current `own` (row_0, which its target min(p, row_0) reads; `make` is
/// called once, with own = +inf, for p), and `target` its target alone
/// (per block, for the reset: the stage's other sources are not read there).
/// `settings`' snapshot sink gets rows K..1 at clock times c_j at the end
/// (stage index 0), and its progress the solve time passed. Returns the
/// stage's result: value_t0 = row_0, outputs = rows K..1 (without a sink),
/// its convergence filled in. Throws rt::SolveError (stage 0) when row_0
/// has not converged within `converge.max_time`. With a `horizon` H (the
/// finite G[0,H] F[0,T] p): exactly H + T of solve time, no convergence
/// (none reported); at the far end every clock has been reset past H, so
/// nothing is owed: the rows' start min(q, max p) is that value.
rt::GroupResult solve_recurrence(const rt::Grid& grid, const std::function<rt::Stage()>& make,
                                 const std::function<rt::Source()>& target,
                                 std::vector<double>& own, std::size_t clock_steps,
                                 std::optional<double> horizon, const ConvergeSettings& converge,
                                 const rt::SolverSettings& settings);

}  // namespace hjc
