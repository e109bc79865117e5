// observed_order: the order observed from three grids (see observed_order.hpp).
#include "compiler/estimate/observed_order.hpp"


#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hjc::estimate {

namespace {

/// rise_per_node() along the last axis (unit stride): each line's interior
/// in one pass that vectorizes, its two ends one-sided (or wrapped).
void rise_along_last_axis(const rt::Axis& a, std::span<const double> v, std::vector<double>& out) {
  const std::size_t n = a.nodes;
  for (std::size_t base = 0; base < v.size(); base += n) {
    const double* __restrict line = v.data() + base;
    double* __restrict dst = out.data() + base;
    for (std::size_t i = 1; i + 1 < n; ++i) dst[i] = std::max(dst[i], std::abs(line[i + 1] - line[i - 1]) * 0.5);
    if (a.periodic) {
      dst[0] = std::max(dst[0], std::abs(line[1] - line[n - 1]) * 0.5);
      dst[n - 1] = std::max(dst[n - 1], std::abs(line[0] - line[n - 2]) * 0.5);
    } else {
      dst[0] = std::max(dst[0], std::abs(line[1] - line[0]));
      dst[n - 1] = std::max(dst[n - 1], std::abs(line[n - 1] - line[n - 2]));
    }
  }
}

}  // namespace

std::vector<double> rise_per_node(std::span<const rt::Axis> axes, std::span<const double> v) {
  std::vector<double> out(v.size(), 0.0);
  const std::size_t d = axes.size();
  for (std::size_t k = 0; k < d; ++k) {
    const std::size_t n = axes[k].nodes;
    if (n < 2) continue;
    const bool periodic = axes[k].periodic;
    std::size_t outer = 1, inner = 1;
    for (std::size_t j = 0; j < k; ++j) outer *= axes[j].nodes;
    for (std::size_t j = k + 1; j < d; ++j) inner *= axes[j].nodes;
    // the last axis a line at a time (the same values: a span of 2 is a product by 0.5, of 1 the difference)
    if (inner == 1 && n >= 3) {
      rise_along_last_axis(axes[k], v, out);
      continue;
    }
    for (std::size_t o = 0; o < outer; ++o)
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t a = i == 0 ? (periodic ? n - 1 : 0) : i - 1;
        const std::size_t b = i + 1 == n ? (periodic ? 0 : n - 1) : i + 1;
        const double span = periodic ? 2.0 : static_cast<double>(b - a);  // one-sided at an end
        // span is 1 or 2, so a product by 1 / span is exactly the quotient (and no division per node)
        const double inv = 1.0 / span;
        const double* __restrict va = v.data() + (o * n + a) * inner;
        const double* __restrict vb = v.data() + (o * n + b) * inner;
        double* __restrict dst = out.data() + (o * n + i) * inner;
        for (std::size_t m = 0; m < inner; ++m) dst[m] = std::max(dst[m], std::abs(vb[m] - va[m]) * inv);
      }
  }
  return out;
}

std::vector<double> convergence_ratio(std::span<const rt::Axis> axes, std::span<const double> fine,
                                      std::span<const double> d, std::span<const double> d2) {
  if (fine.size() != d.size() || d.size() != d2.size())
    throw std::invalid_argument("convergence_ratio: the arrays differ in size");
  auto out = rise_per_node(axes, fine);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = ratio_at(d[i], d2[i], out[i]);
  return out;
}

std::vector<double> observed_order(std::span<const rt::Axis> axes, std::span<const double> fine,
                                   std::span<const double> d, std::span<const double> d2) {
  auto p = convergence_ratio(axes, fine, d, d2);
  for (double& x : p) x = std::log2(x);
  return p;
}

}  // namespace hjc::estimate
