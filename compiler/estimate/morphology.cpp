// morphology: dilation, erosion and closing over boxes of nodes (see morphology.hpp).
#include "compiler/estimate/morphology.hpp"

#include <algorithm>
#include <cstddef>

namespace hjc::estimate {

namespace {

/// Along each of the first `axis_count` axes in turn, values[i] = pick over
/// the nodes within `radius` of i on that axis (a box filter is the product
/// of its axis filters).
/// Each node of the axis is one pass over whole rows of the axes after it
/// (`inner` contiguous values): its row is the pick of the rows within
/// `radius`, the one written kept in cache while they are read, and the
/// inner loops vectorize.
template <class Pick>
void filter(std::span<const rt::Axis> axes, std::vector<double>& values, std::vector<double>& out,
            std::size_t radius, Pick pick, std::size_t axis_count) {
  if (radius == 0) return;
  const std::size_t d = axes.size();
  out.resize(values.size());
  std::vector<const double*> rows;
  for (std::size_t k = 0; k < axis_count; ++k) {
    const std::size_t n = axes[k].nodes;
    if (n < 2) continue;
    std::size_t outer = 1, inner = 1;
    for (std::size_t j = 0; j < k; ++j) outer *= axes[j].nodes;
    for (std::size_t j = k + 1; j < d; ++j) inner *= axes[j].nodes;
    const auto r = static_cast<std::ptrdiff_t>(std::min(radius, n - 1));
    const auto nn = static_cast<std::ptrdiff_t>(n);
    for (std::size_t o = 0; o < outer; ++o) {
      const std::size_t base = o * n * inner;
      for (std::ptrdiff_t i = 0; i < nn; ++i) {
        rows.clear();  // the node's own row first, then those within r (wrapped, or cut at the ends)
        for (std::ptrdiff_t s = 0; s <= 2 * r; ++s) {
          std::ptrdiff_t j = i + (s % 2 == 0 ? s / 2 : -(s + 1) / 2);
          if (axes[k].periodic)
            j = ((j % nn) + nn) % nn;
          else if (j < 0 || j >= nn)
            continue;
          rows.push_back(values.data() + base + static_cast<std::size_t>(j) * inner);
        }
        double* __restrict dst = out.data() + base + static_cast<std::size_t>(i) * inner;
        const double* __restrict first = rows[0];
        const double* __restrict second = rows[1];  // rows has 2 at least: r >= 1 and n >= 2
        for (std::size_t m = 0; m < inner; ++m) dst[m] = pick(first[m], second[m]);
        for (std::size_t c = 2; c < rows.size(); ++c) {
          const double* __restrict other = rows[c];
          for (std::size_t m = 0; m < inner; ++m) dst[m] = pick(dst[m], other[m]);
        }
      }
    }
    values.swap(out);
  }
}

/// The interior nodes [R, n - R) of a line, each the pick of the 2 R + 1
/// around it, in one vectorized pass.
template <std::size_t R, class Pick>
void line_interior(const double* __restrict v, double* __restrict w, std::size_t n, Pick pick) {
  for (std::size_t i = R; i + R < n; ++i) {
    double x = v[i];
    for (std::size_t s = 1; s <= R; ++s) x = pick(x, pick(v[i - s], v[i + s]));
    w[i] = x;
  }
}

/// The last axis (unit stride) of every line at once: the largest (smallest)
/// of each value and its neighbours within `radius`, one pass over the nodes
/// that have that many on both sides (which the compiler vectorizes; radius
/// 1 and 2 unrolled, others one pass per offset), the nodes within `radius`
/// of an end one by one (wrapped on a periodic axis); `filter` for the
/// other axes.
template <class Pick>
void filter_last_axis(std::span<const rt::Axis> axes, std::vector<double>& values, std::vector<double>& out,
                      std::size_t radius, Pick pick) {
  const rt::Axis& a = axes.back();
  const std::size_t n = a.nodes;
  if (n < 2) return;
  const std::size_t r = std::min(radius, n - 1);
  out.resize(values.size());
  for (std::size_t base = 0; base < values.size(); base += n) {
    const double* __restrict v = values.data() + base;
    double* __restrict w = out.data() + base;
    if (n > 2 * r) {
      if (r == 1) {
        line_interior<1>(v, w, n, pick);
      } else if (r == 2) {
        line_interior<2>(v, w, n, pick);
      } else {
        for (std::size_t i = r; i + r < n; ++i) w[i] = v[i];
        for (std::size_t s = 1; s <= r; ++s)
          for (std::size_t i = r; i + r < n; ++i) w[i] = pick(w[i], pick(v[i - s], v[i + s]));
      }
    }
    const auto end_node = [&](std::size_t i) {
      double x = v[i];
      for (std::size_t s = 1; s <= r; ++s) {
        if (i >= s)
          x = pick(x, v[i - s]);
        else if (a.periodic)
          x = pick(x, v[i + n - s]);
        if (i + s < n)
          x = pick(x, v[i + s]);
        else if (a.periodic)
          x = pick(x, v[i + s - n]);
      }
      w[i] = x;
    };
    for (std::size_t i = 0; i < std::min(r, n); ++i) end_node(i);
    for (std::size_t i = std::max(r, n - r); i < n; ++i) end_node(i);
  }
  values.swap(out);
}

/// `scratch` takes turns with `values` as the output of a pass (its values
/// on entry do not matter; each pass writes every node): one buffer for
/// all passes of a closing.
template <class Pick>
void box_filter(std::span<const rt::Axis> axes, std::vector<double>& values, std::vector<double>& scratch,
                std::size_t radius, Pick pick) {
  if (radius == 0 || axes.empty()) return;
  filter(axes, values, scratch, radius, pick, axes.size() - 1);  // the leading axes: whole rows of the last one
  filter_last_axis(axes, values, scratch, radius, pick);
}

constexpr auto kLarger = [](double a, double b) { return std::max(a, b); };
constexpr auto kSmaller = [](double a, double b) { return std::min(a, b); };

}  // namespace

void dilate(std::span<const rt::Axis> axes, std::vector<double>& values, std::size_t radius) {
  std::vector<double> scratch;
  box_filter(axes, values, scratch, radius, kLarger);
}

void erode(std::span<const rt::Axis> axes, std::vector<double>& values, std::size_t radius) {
  std::vector<double> scratch;
  box_filter(axes, values, scratch, radius, kSmaller);
}

void close(std::span<const rt::Axis> axes, std::vector<double>& values, std::size_t radius) {
  std::vector<double> scratch;
  box_filter(axes, values, scratch, radius, kLarger);
  box_filter(axes, values, scratch, radius, kSmaller);
}

}  // namespace hjc::estimate
