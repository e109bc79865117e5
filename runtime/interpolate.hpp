#pragma once
// Values and gradients of a gridded value function between the nodes.
//
// A value array is stored row-major over its axes: axis 0 slowest, the last
// axis unit-stride (the runtime's storage order; HDF5 files keep it). Node i
// of axis k sits at lower_k + i * h_k with h_k = (upper_k - lower_k) / (n_k - 1),
// or h_k = (upper_k - lower_k) / n_k on a periodic axis (whose node at upper_k
// is the node at lower_k, not stored).
//
// value: multilinear interpolation of the node values.
// gradient: central differences at the nodes (one-sided at non-periodic ends,
// wrapped on periodic axes), interpolated multilinearly the same way; this is
// continuous, unlike the derivative of the multilinear interpolant.
// Periodic axes wrap any coordinate; a coordinate outside [lo, hi] of a
// non-periodic axis (beyond a rounding tolerance of 1e-9 h) is an error.

#include "runtime/grid.hpp"

#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace hjc::rt {

/// A point outside the grid (or not a number); what() names the axis, the
/// coordinate and the axis range.
class OutsideGrid : public std::out_of_range {
 public:
  using std::out_of_range::out_of_range;
};

/// Number of nodes of a grid with these axes (product of the node counts).
std::size_t node_count(std::span<const Axis> axes) noexcept;

/// V(x) by multilinear interpolation. `values` holds node_count(axes) numbers,
/// row-major; `x` one coordinate per axis. Throws OutsideGrid, and
/// std::invalid_argument when the sizes do not match.
double interpolate(std::span<const Axis> axes, std::span<const double> values,
                   std::span<const double> x);

/// grad V(x), one component per axis (see the header comment).
std::vector<double> interpolate_gradient(std::span<const Axis> axes,
                                         std::span<const double> values,
                                         std::span<const double> x);

/// The largest node value of the grid cell that holds x: over the corners
/// that multilinear interpolation gives a weight (at a node, its value).
/// Throws as interpolate() does.
double cell_max(std::span<const Axis> axes, std::span<const double> values, std::span<const double> x);

}  // namespace hjc::rt
