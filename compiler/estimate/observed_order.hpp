#pragma once
// observed_order: the order p at which V converges at each node, observed
// from three grids, for the error estimate's Richardson step
// (error_estimate.hpp). With D = |V_h - I V_2h| and D2 = |V_2h - I V_4h|
// carried to V_h's nodes (both closed, morphology.hpp: D on V_h's grid, D2
// on the coarser one), V_h - V ~ C h^p gives D2 / D = 2^p: the ratio 2^p,
// clamped to [2^kLowestOrder, 2^kHighestOrder], is what the estimate
// divides by (2^p - 1).
//
// The ratio is trusted only where the difference is small against V's own
// variation over a node: D <= (V_h's rise over one node there) /
// kFlatness. Where it is not, V is flat (a plateau, whose error is where a
// target's peak falls between the nodes) or bends within a node (a kink):
// those errors converge at order 1 or less, and their D2 / D says nothing
// (Counter-Example 1's plateau at 301 nodes has D2 / D = 3.8 for an error
// of exactly first order, because its coarsest grid misses the peak by
// more), so p = kLowestOrder there. docs/accuracy.md ("Error bars") has
// the calibration of kFlatness.

#include "runtime/grid.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace hjc::estimate {

inline constexpr double kLowestOrder = 1.0;   // p where the ratio is not trusted, or below 2
inline constexpr double kHighestOrder = 2.0;  // the scheme's order in smooth regions: p never above it
inline constexpr double kFlatness = 2.0;      // D at most V's rise over one node / kFlatness for p > 1

/// 2^p at one node from its closed differences d, d2 and V's rise over a
/// node there (convergence_ratio() node by node).
inline double ratio_at(double d, double d2, double rise) {
  const double lowest = std::exp2(kLowestOrder), highest = std::exp2(kHighestOrder);
  const bool trusted = (kFlatness * d <= rise) & (d > 0);  // & not &&: no branch
  // std::clamp(d2 / d, lowest, highest) where trusted, written as selects so
  // that a loop over the nodes vectorizes (the same values)
  const double q = d2 / d;
  const double clamped = q < lowest ? lowest : highest < q ? highest : q;
  return trusted ? clamped : lowest;
}

/// 2^p at every node of `axes` (row-major): D2 / D clamped to [2^kLowestOrder,
/// 2^kHighestOrder] where V's rise allows it, 2^kLowestOrder elsewhere.
/// `fine` is V_h, `d` and `d2` the closed differences at V_h's nodes.
std::vector<double> convergence_ratio(std::span<const rt::Axis> axes, std::span<const double> fine,
                                      std::span<const double> d, std::span<const double> d2);

/// p = log2 of convergence_ratio() at every node (what the tests and the docs speak of).
std::vector<double> observed_order(std::span<const rt::Axis> axes, std::span<const double> fine,
                                   std::span<const double> d, std::span<const double> d2);

/// The largest |V(i+1) - V(i-1)| / 2 over the axes at every node (one-sided
/// at a non-periodic end): V's rise over one node there. (Its smallest
/// within the closing's box, a more cautious test, made e no safer on the
/// calibration's problems and less tight: docs/accuracy.md.)
std::vector<double> rise_per_node(std::span<const rt::Axis> axes, std::span<const double> v);

}  // namespace hjc::estimate
