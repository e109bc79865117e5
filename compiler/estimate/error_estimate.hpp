#pragma once
// error_estimate: the estimate e(x) of the error of a value array V_h at
// each node, from the same value on the coarser grid (coarse_grid.hpp)
// carried to V_h's nodes, I V_2h, and, where the grid can be coarsened
// twice, the difference of the coarser grid from the one coarser again,
// D2 = |V_2h - I V_4h| carried to V_h's nodes. docs/accuracy.md ("Error
// bars") has what it assumes, where it fails, and the calibration behind
// every constant.
//
//   D    = close(|V_h - I V_2h|), the closing over boxes of 5^d nodes (a
//          dilation, then an erosion, morphology.hpp) filling the dips
//          where the difference changes sign, or where the two grids miss
//          V alike over a few nodes, without widening what it covers; D2
//          likewise, closed over 5^d nodes of the coarser grid (2^-d of
//          the work of closing it on V_h's nodes);
//   2^p  = the observed convergence ratio D2 / D, clamped to [2, 4] where
//          V's rise over a node is large against D and 2 elsewhere
//          (observed_order.hpp): p = 1 on plateaus and kinks, whose errors
//          decide the sign of V, and everywhere without D2 (an axis too
//          small to coarsen twice, or the third grid narrower than the
//          scheme's stencil);
//   e    = kSafety * D / (2^p - 1): Richardson with the observed order,
//          if V_h - V ~ C h^p then V_h - V = (V_h - V_2h) / (2^p - 1);
//   e   >= kEdgeRise * w * (the rise of V_h over one node toward a
//          non-periodic edge), w falling linearly from 1 at the edge to 0
//          kEdgeNodes nodes in: V there is only as good as the task's
//          functions continued past the edge, which no refinement shows;
//   e   >= kRoundingUlps * eps * max |V_h| (eps of the precision V was
//          computed in);
//   e is rounded up to a float32 with kStoredBits significant bits (the
//          file stores it so, and compresses it well).

#include "runtime/grid.hpp"
#include "runtime/problem.hpp"

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace hjc::estimate {

inline constexpr double kOrder = 1.0;          // p of e ~ h^p the refinement advice assumes (the lowest observed)
inline constexpr double kSafety = 1.25;        // over the Richardson estimate
inline constexpr std::size_t kCloseRadius = 2; // nodes of the closing's box around a node (5^d)
inline constexpr double kEdgeRise = 1.75;      // times V's rise over one node toward an edge
inline constexpr double kEdgeNodes = 8.0;      // nodes from an edge over which that term fades
inline constexpr double kRoundingUlps = 64.0;  // the floor, in units of eps * max |V|
inline constexpr int kStoredBits = 8;          // significant bits of the stored e

/// e at every node of `axes` (row-major, like `fine`); `coarse` is the
/// coarser grid's value at the same nodes (prolong()), `coarser_difference`
/// |V_2h - I V_4h| closed on the coarser grid and carried to the same
/// nodes, or empty where there is no third grid (then p = 1 everywhere).
/// Layers of axis 0 of a larger grid that the arrays hold (slab_estimate.hpp
/// cuts the grid so): `axes[0]` is then the window's layers, not periodic;
/// the edge term along axis 0 takes the whole axis's ends, and the floor the
/// whole grid's largest |V|. The layers within 2 of a window's end that is
/// not an end of the whole axis get wrong values (the closing and the
/// differences see a cut there): the caller drops them.
struct Window {
  std::size_t offset = 0;  ///< the window's first layer on the whole axis 0 (unused when periodic)
  std::size_t total = 0;   ///< the whole axis 0's nodes
  bool periodic = false;   ///< the whole axis 0 is periodic: no edge term along it
  double vmax = 0;         ///< the largest |V| over the whole grid
};

std::vector<double> estimate_error(std::span<const rt::Axis> axes, std::span<const double> fine,
                                   std::span<const double> coarse, std::span<const double> coarser_difference,
                                   rt::Precision precision, const Window* window = nullptr);
/// The same without a third grid: p = 1 (Richardson with order 1).
std::vector<double> estimate_error(std::span<const rt::Axis> axes, std::span<const double> fine,
                                   std::span<const double> coarse, rt::Precision precision);

/// `e` rounded up to the next float32 with kStoredBits significant bits
/// (exactly representable in float32, never below e).
inline double stored_error(double e) {
  // written as selects, so that a loop over the nodes vectorizes: 0 for
  // e <= 0 or NaN, the largest float from it up, else e rounded up
  constexpr double top = static_cast<double>(std::numeric_limits<float>::max());
  const bool positive = e > 0, below_top = e < top;
  const double x = positive & below_top ? e : 1.0;  // what is rounded (1: a value in range, unused)
  // positive floats order like their bits: the next float up is bits + 1
  std::uint32_t bits = std::bit_cast<std::uint32_t>(static_cast<float>(x));
  bits += static_cast<double>(std::bit_cast<float>(bits)) < x ? 1u : 0u;
  // keep kStoredBits significant bits (1 implicit + the leading mantissa bits), rounding up
  constexpr std::uint32_t drop = (std::uint32_t{1} << (24 - kStoredBits)) - 1;
  bits = (bits & drop) != 0 ? (bits | drop) + 1 : bits;
  const float f = std::bit_cast<float>(bits);
  const double rounded = f <= std::numeric_limits<float>::max() ? static_cast<double>(f) : top;  // not inf
  return !positive ? 0.0 : !below_top ? top : rounded;
}

}  // namespace hjc::estimate
