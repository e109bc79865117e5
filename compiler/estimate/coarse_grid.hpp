#pragma once
// coarse_grid: the coarser grid an error estimate compares with
// (error_estimate.hpp), and values carried from it to the finer grid's nodes.
//
// Every axis of n nodes gets (n + 1) / 2 over the same bounds: on a
// non-periodic axis with odd n the coarse nodes are every other fine node,
// both ends included; on a periodic axis with even n likewise (the node at
// the upper bound is the one at the lower). Other counts give a spacing
// close to twice the fine one, and the coarse values are interpolated
// between their nodes.

#include "runtime/grid.hpp"

#include <span>
#include <vector>

namespace hjc::estimate {

/// The coarser axes of `fine`; throws std::invalid_argument naming the axis
/// when it has too few nodes for a coarser grid (5, or 8 on a periodic axis).
std::vector<rt::Axis> coarse_axes(std::span<const rt::Axis> fine);

/// `values` (row-major over `from`) at every node of `to`, whose axes have
/// the same bounds and periodicity: multilinear, one axis at a time. Where
/// a node of `to` is one of `from` (within 1e-9 of a spacing) its value is
/// copied.
std::vector<double> prolong(std::span<const rt::Axis> from, std::span<const double> values,
                            std::span<const rt::Axis> to);
/// The same at the layers `layers0` of axis 0 of `to` only (its node
/// indices, in that order, repeats allowed): the result has layers0.size()
/// layers, each bitwise the layer of the whole prolong().
std::vector<double> prolong_layers(std::span<const rt::Axis> from, std::span<const double> values,
                                   std::span<const rt::Axis> to, std::span<const std::size_t> layers0);

}  // namespace hjc::estimate
