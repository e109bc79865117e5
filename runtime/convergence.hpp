#pragma once
// Convergence of a stage solved over an unbounded window (Stage::converge).
//
// For a time-invariant problem V(x, t) depends on t1 - t alone, and an
// unbounded window's value is its limit as t1 - t grows. The solver keeps
// V at checkpoints one `window` of solve time apart (t1 - k window; the
// time steps land on them exactly, so the criterion depends neither on
// the step size nor on the output spacing) and compares: the stage has
// converged once the change over the last window is at most the tolerance
// at every node. The zero set {V >= 0} is followed apart: the last window
// in which some node's sign changed says when it settled, which is often
// long before V has (grid corners where states leave the box drift on).
// A band B restricts the criterion to the nodes where |V| <= B, the zero
// set's neighbourhood, for problems whose far values drift at the edges.
//
// The kernel is pure; the solver (stage_solver.cpp) owns the checkpoints.

#include <cstddef>
#include <limits>
#include <vector>

namespace hjc::rt {

/// What changed over one window.
struct WindowChange {
  double largest = 0.0;       ///< max over the nodes of |V - checkpoint|
  std::size_t at = 0;         ///< a node where it is largest
  std::size_t sign_changes = 0;  ///< nodes whose V >= 0 differs from the checkpoint's
  double banded = 0.0;        ///< ... the max over the nodes where |V| <= band (the criterion's)
  std::size_t banded_at = 0;  ///< a node where that is largest
};

/// The change of v (n values, T = double or float) from `checkpoint`,
/// over the nodes [begin, end); NaN counts as the largest change, and as
/// inside every band. `band` = inf: `banded` is `largest`.
template <class T>
WindowChange window_change(const T* v, const double* checkpoint, std::size_t begin, std::size_t end,
                           double band = std::numeric_limits<double>::infinity());

/// Of two parts' changes, the whole's.
WindowChange merge(const WindowChange& a, const WindowChange& b);

}  // namespace hjc::rt
