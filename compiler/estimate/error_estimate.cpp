// error_estimate: e(x) from V_h and I V_2h (see error_estimate.hpp).
#include "compiler/estimate/error_estimate.hpp"

#include "compiler/estimate/morphology.hpp"
#include "compiler/estimate/observed_order.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace hjc::estimate {

static_assert(kOrder == kLowestOrder, "the refinement advice assumes the lowest order the estimate uses");

namespace {

/// The edge term: per non-periodic axis, V's rise over one node toward an
/// end within kEdgeNodes of it (central differences, one-sided at the
/// ends), weighted down linearly with the distance; the largest over the
/// axes. Axis 0 of a window counts the distance on the whole axis.
std::vector<double> edge_rise(std::span<const rt::Axis> axes, std::span<const double> v, const Window* window) {
  std::vector<double> out(v.size(), 0.0);
  const std::size_t d = axes.size();
  for (std::size_t k = 0; k < d; ++k) {
    const std::size_t n = axes[k].nodes;
    const bool whole = k != 0 || window == nullptr;
    if ((whole ? axes[k].periodic : window->periodic) || n < 2) continue;
    const std::size_t offset = whole ? 0 : window->offset, total = whole ? n : window->total;
    std::size_t outer = 1, inner = 1;
    for (std::size_t j = 0; j < k; ++j) outer *= axes[j].nodes;
    for (std::size_t j = k + 1; j < d; ++j) inner *= axes[j].nodes;
    for (std::size_t i = 0; i < n; ++i) {
      const double from_lo = static_cast<double>(offset + i), from_hi = static_cast<double>(total - 1 - (offset + i));
      const double w_lo = std::max(0.0, 1.0 - from_lo / kEdgeNodes), w_hi = std::max(0.0, 1.0 - from_hi / kEdgeNodes);
      if (w_lo == 0.0 && w_hi == 0.0) continue;
      const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? n - 1 : i + 1;
      // b - a is 1 or 2, so a product by its inverse is exactly the quotient
      const double inv = 1.0 / static_cast<double>(b - a);
      for (std::size_t o = 0; o < outer; ++o) {
        const std::size_t base = o * n * inner;
        const double* __restrict va = v.data() + base + a * inner;
        const double* __restrict vb = v.data() + base + b * inner;
        double* __restrict dst = out.data() + base + i * inner;
        for (std::size_t m = 0; m < inner; ++m) {
          const double slope = (vb[m] - va[m]) * inv;  // per node, toward hi
          double e = dst[m];  // std::max({e, w_hi * slope, -w_lo * slope}), as selects
          const double up = w_hi * slope, down = -w_lo * slope;
          e = e < up ? up : e;
          e = e < down ? down : e;
          dst[m] = e;
        }
      }
    }
  }
  return out;
}

}  // namespace

std::vector<double> estimate_error(std::span<const rt::Axis> axes, std::span<const double> fine,
                                   std::span<const double> coarse, std::span<const double> coarser_difference,
                                   rt::Precision precision, const Window* window) {
  if (fine.size() != coarse.size()) throw std::invalid_argument("estimate_error: the two value arrays differ in size");
  if (!coarser_difference.empty() && coarser_difference.size() != fine.size())
    throw std::invalid_argument("estimate_error: the coarser grid's difference differs in size");
  std::vector<double> e(fine.size());
  for (std::size_t i = 0; i < fine.size(); ++i) e[i] = std::abs(fine[i] - coarse[i]);
  // a window's floor is of the whole grid's largest |V| (NaN ignored, as std::max does)
  double vmax = 0;
  if (window)
    vmax = window->vmax;
  else
    for (double v : fine) vmax = std::max(vmax, std::abs(v));
  close(axes, e, kCloseRadius);
  const auto edge = edge_rise(axes, fine, window);
  const double eps = precision == rt::Precision::float32 ? static_cast<double>(std::numeric_limits<float>::epsilon())
                                                         : std::numeric_limits<double>::epsilon();
  const double floor = kRoundingUlps * eps * vmax;
  // one pass: Richardson with 2^p (ratio_at, as convergence_ratio() gives it), then the edge term and the floor
  // (std::max({a, b, c}) as selects: the first largest, so that the loops vectorize)
  auto largest = [](double a, double b, double c) {
    a = a < b ? b : a;
    return a < c ? c : a;
  };
  double* __restrict ep = e.data();
  const double* __restrict edge_p = edge.data();
  if (coarser_difference.empty()) {
    const double divisor = std::exp2(kLowestOrder) - 1.0;
    for (std::size_t i = 0; i < e.size(); ++i)
      ep[i] = stored_error(largest(kSafety * (ep[i] / divisor), kEdgeRise * edge_p[i], floor));
  } else {
    const auto rise = rise_per_node(axes, fine);
    const double* __restrict d2 = coarser_difference.data();
    const double* __restrict rp = rise.data();
    for (std::size_t i = 0; i < e.size(); ++i) {
      const double d = ep[i] / (ratio_at(ep[i], d2[i], rp[i]) - 1.0);
      ep[i] = stored_error(largest(kSafety * d, kEdgeRise * edge_p[i], floor));
    }
  }
  return e;
}

std::vector<double> estimate_error(std::span<const rt::Axis> axes, std::span<const double> fine,
                                   std::span<const double> coarse, rt::Precision precision) {
  return estimate_error(axes, fine, coarse, {}, precision);
}

}  // namespace hjc::estimate
