#pragma once
// morphology: the largest and the smallest value within a box of nodes
// around each node (grey-scale dilation and erosion), axis by axis; a
// periodic axis wraps, a non-periodic one is cut at its ends. The error
// estimate closes its differences with them (error_estimate.hpp).

#include "runtime/grid.hpp"

#include <cstddef>
#include <span>
#include <vector>

namespace hjc::estimate {

/// values[i] becomes the largest value within `radius` nodes of node i along every axis.
void dilate(std::span<const rt::Axis> axes, std::vector<double>& values, std::size_t radius);
/// values[i] becomes the smallest value within `radius` nodes of node i along every axis.
void erode(std::span<const rt::Axis> axes, std::vector<double>& values, std::size_t radius);
/// Dilation, then erosion: fills dips narrower than the box (2 radius + 1
/// nodes) up to the values around them, and leaves the rest (the extent of
/// what is large, in particular) as it was.
void close(std::span<const rt::Axis> axes, std::vector<double>& values, std::size_t radius);

}  // namespace hjc::estimate
