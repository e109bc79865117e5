#pragma once
// slab_estimate: the error estimate of one value array (error_estimate.hpp)
// on a thread pool, in one batch. The fine grid is cut along axis 0 into a
// slab per thread; each thread carries the coarse arrays to its slab's
// layers and kSlabHalo more on each side (prolong_layers), estimates e there
// as a Window, and keeps its own layers: the closing's dilation and erosion
// each reach kCloseRadius layers, the differences of the order and the edge
// term one, so 2 x kCloseRadius layers of halo give every kept layer exactly
// the value of the estimate over the whole grid, bit for bit. A periodic
// axis 0 is unrolled into the window. One batch per array: the passes of the
// estimate are each too short (0.1 ms on Air3D's grid) for the pool's
// wake-ups to pay per pass.

#include "compiler/estimate/error_estimate.hpp"
#include "runtime/grid.hpp"
#include "runtime/parallel.hpp"
#include "runtime/problem.hpp"

#include <span>
#include <vector>

namespace hjc::estimate {

/// The layers of halo each slab's window has on each side.
inline constexpr std::size_t kSlabHalo = 2 * kCloseRadius;
static_assert(kSlabHalo >= 1, "the differences of the order and the edge term reach one layer");

/// estimate_error(fine_axes, fine, I coarse, I coarser_difference, precision)
/// with I = prolong from `coarse_axes`, the same bits, computed by slabs on
/// `pool` (serially over the whole grid when the pool has one thread or
/// axis 0 is too short for a slab per thread). `coarser_difference` is on
/// the coarse grid (closed there), or empty. `halo` is the layers each
/// window adds on each side (fewer than kSlabHalo give wrong values at the
/// slabs' ends: the tests' negative control).
std::vector<double> estimate_error_on_slabs(rt::ThreadPool* pool, std::span<const rt::Axis> fine_axes,
                                            std::span<const double> fine, std::span<const rt::Axis> coarse_axes,
                                            std::span<const double> coarse,
                                            std::span<const double> coarser_difference, rt::Precision precision,
                                            std::size_t halo = kSlabHalo);

}  // namespace hjc::estimate
