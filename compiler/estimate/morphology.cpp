// morphology: dilation, erosion and closing over boxes of nodes (see morphology.hpp).
#include "compiler/estimate/morphology.hpp"

#include <algorithm>
#include <cstddef>

namespace hjc::estimate {

namespace {

/// Along each of the first `axis_count` axes in turn, values[i] = pick over
/// the nodes within `radius` of i on that axis (a box filter is the product
/// of its axis filters).
/// Each line of the axis is one pass per offset over whole rows of the
/// axes after it (`inner` contiguous values), so the inner loops vectorize.
template <class Pick>
void filter(std::span<const rt::Axis> axes, std::vector<double>& values, std::size_t radius, Pick pick,
            std::size_t axis_count) {
  if (radius == 0) return;
  const std::size_t d = axes.size();
  std::vector<double> out(values.size());
  for (std::size_t k = 0; k < axis_count; ++k) {
    const std::size_t n = axes[k].nodes;
    if (n < 2) continue;
    std::size_t outer = 1, inner = 1;
    for (std::size_t j = 0; j < k; ++j) outer *= axes[j].nodes;
    for (std::size_t j = k + 1; j < d; ++j) inner *= axes[j].nodes;
    const auto r = static_cast<std::ptrdiff_t>(std::min(radius, n - 1));
    const auto nn = static_cast<std::ptrdiff_t>(n);
    std::copy(values.begin(), values.end(), out.begin());
    for (std::size_t o = 0; o < outer; ++o) {
      const std::size_t base = o * n * inner;
      for (std::ptrdiff_t s = -r; s <= r; ++s) {
        if (s == 0) continue;
        for (std::ptrdiff_t i = 0; i < nn; ++i) {
          std::ptrdiff_t j = i + s;
          if (axes[k].periodic)
            j = ((j % nn) + nn) % nn;
          else if (j < 0 || j >= nn)
            continue;
          double* dst = out.data() + base + static_cast<std::size_t>(i) * inner;
          const double* other = values.data() + base + static_cast<std::size_t>(j) * inner;
          if (inner == 1) {
            *dst = pick(*dst, *other);
            continue;
          }
          for (std::size_t m = 0; m < inner; ++m) dst[m] = pick(dst[m], other[m]);
        }
      }
    }
    values.swap(out);
  }
}

/// The last axis (unit stride) of every line at once, radius 1: the
/// largest (smallest) of each value and its two neighbours, which the
/// compiler vectorizes; `filter` for the other axes and radii.
template <class Pick>
void filter_last_axis_radius_one(std::span<const rt::Axis> axes, std::vector<double>& values, Pick pick) {
  const rt::Axis& a = axes.back();
  const std::size_t n = a.nodes;
  if (n < 2) return;
  std::vector<double> out(values.size());
  for (std::size_t base = 0; base < values.size(); base += n) {
    const double* v = values.data() + base;
    double* w = out.data() + base;
    for (std::size_t i = 1; i + 1 < n; ++i) w[i] = pick(pick(v[i - 1], v[i]), v[i + 1]);
    w[0] = pick(v[0], v[1]);
    w[n - 1] = pick(v[n - 1], v[n - 2]);
    if (a.periodic) {
      w[0] = pick(w[0], v[n - 1]);
      w[n - 1] = pick(w[n - 1], v[0]);
    }
  }
  values.swap(out);
}

template <class Pick>
void box_filter(std::span<const rt::Axis> axes, std::vector<double>& values, std::size_t radius, Pick pick) {
  if (radius != 1 || axes.empty()) return filter(axes, values, radius, pick, axes.size());
  filter(axes, values, 1, pick, axes.size() - 1);  // the leading axes: whole rows of the last one at a time
  filter_last_axis_radius_one(axes, values, pick);
}

}  // namespace

void dilate(std::span<const rt::Axis> axes, std::vector<double>& values, std::size_t radius) {
  box_filter(axes, values, radius, [](double a, double b) { return std::max(a, b); });
}

void erode(std::span<const rt::Axis> axes, std::vector<double>& values, std::size_t radius) {
  box_filter(axes, values, radius, [](double a, double b) { return std::min(a, b); });
}

void close(std::span<const rt::Axis> axes, std::vector<double>& values, std::size_t radius) {
  dilate(axes, values, radius);
  erode(axes, values, radius);
}

}  // namespace hjc::estimate
