#pragma once
// error_estimate: the estimate e(x) of the error of a value array V_h at
// each node, from the same value on the coarser grid (coarse_grid.hpp)
// carried to V_h's nodes, I V_2h. docs/accuracy.md ("Error bars") has what
// it assumes, where it fails, and the calibration behind every constant.
//
//   D    = |V_h - I V_2h|: Richardson with order 1, the order of the errors
//          that matter for the sign of V (kinks, plateaus, edges): if
//          V_h - V ~ C h, then V_h - V = (V_h - V_2h) / (2 - 1);
//   e    = kSafety * close(D), the closing over boxes of 3^d nodes (a
//          dilation, then an erosion, morphology.hpp) filling the dips
//          where the difference changes sign without widening what it covers;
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

#include <cstddef>
#include <span>
#include <vector>

namespace hjc::estimate {

inline constexpr double kOrder = 1.0;          // p of e ~ h^p (Richardson; the refinement advice)
inline constexpr double kSafety = 1.25;        // over the Richardson estimate
inline constexpr std::size_t kCloseRadius = 1; // nodes of the closing's box around a node
inline constexpr double kEdgeRise = 2.0;       // times V's rise over one node toward an edge
inline constexpr double kEdgeNodes = 6.0;      // nodes from an edge over which that term fades
inline constexpr double kRoundingUlps = 64.0;  // the floor, in units of eps * max |V|
inline constexpr int kStoredBits = 8;          // significant bits of the stored e

/// e at every node of `axes` (row-major, like `fine`); `coarse` is the
/// coarser grid's value at the same nodes (prolong()).
std::vector<double> estimate_error(std::span<const rt::Axis> axes, std::span<const double> fine,
                                   std::span<const double> coarse, rt::Precision precision);

/// `e` rounded up to the next float32 with kStoredBits significant bits
/// (exactly representable in float32, never below e).
double stored_error(double e);

}  // namespace hjc::estimate
