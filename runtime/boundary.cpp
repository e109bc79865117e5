#include "runtime/boundary.hpp"

#include <algorithm>

namespace hjc::rt {

void fill_ghosted_line(const double* src, std::size_t n, std::size_t stride, AxisBoundary b, double* line) {
  constexpr std::size_t g = kGhostWidth;
  if (stride == 1) {
    for (std::size_t k = 0; k < n; ++k) line[g + k] = src[k];
  } else {
    for (std::size_t k = 0; k < n; ++k) line[g + k] = src[k * stride];
  }
  double* v = line + g;
  if (b == AxisBoundary::periodic) {
    for (std::size_t k = 1; k <= g; ++k) {
      v[-static_cast<std::ptrdiff_t>(k)] = v[n - k];
      v[n - 1 + k] = v[k - 1];
    }
  } else {
    for (std::size_t k = 1; k <= g; ++k) {
      const double kk = static_cast<double>(k);
      v[-static_cast<std::ptrdiff_t>(k)] = extrapolated_ghost(v[0], v[1], kk);
      v[n - 1 + k] = extrapolated_ghost(v[n - 1], v[n - 2], kk);
    }
  }
}

void fill_padded_axis(const double* src, std::size_t outer, std::size_t n, std::size_t inner, AxisBoundary b,
                      double* dst) {
  constexpr std::size_t g = kGhostWidth;
  for (std::size_t o = 0; o < outer; ++o) {
    const double* __restrict s = src + o * n * inner;
    double* __restrict d = dst + o * (n + 2 * g) * inner + g * inner;  // node 0 of the chunk
    std::copy(s, s + n * inner, d);
    for (std::size_t k = 1; k <= g; ++k) {
      double* __restrict lo = d - k * inner;
      double* __restrict hi = d + (n - 1 + k) * inner;
      if (b == AxisBoundary::periodic) {
        std::copy(s + (n - k) * inner, s + (n - k + 1) * inner, lo);
        std::copy(s + (k - 1) * inner, s + k * inner, hi);
      } else {
        const double kk = static_cast<double>(k);
        const double* __restrict a0 = s;
        const double* __restrict a1 = s + inner;
        const double* __restrict z0 = s + (n - 1) * inner;
        const double* __restrict z1 = s + (n - 2) * inner;
        for (std::size_t j = 0; j < inner; ++j) {
          lo[j] = extrapolated_ghost(a0[j], a1[j], kk);
          hi[j] = extrapolated_ghost(z0[j], z1[j], kk);
        }
      }
    }
  }
}

StencilRows stencil_rows_along(const double* row0, std::size_t i, std::size_t n, std::size_t stride,
                               std::size_t len, AxisBoundary b, double* scratch) {
  StencilRows s{};
  const auto si = static_cast<std::ptrdiff_t>(i);
  const auto sn = static_cast<std::ptrdiff_t>(n);
  const auto ss = static_cast<std::ptrdiff_t>(stride);
  std::size_t used = 0;
  for (std::ptrdiff_t r = -3; r <= 3; ++r) {
    const std::ptrdiff_t k = si + r;
    if (k >= 0 && k < sn) {
      s.row[r + 3] = row0 + r * ss;
    } else if (b == AxisBoundary::periodic) {
      const std::ptrdiff_t w = k < 0 ? k + sn : k - sn;
      s.row[r + 3] = row0 + (w - si) * ss;
    } else {
      // extrapolate from the two nodes at the nearer end (boundary.hpp's rule)
      const std::ptrdiff_t e = k < 0 ? 0 : sn - 1;
      const std::ptrdiff_t e2 = k < 0 ? 1 : sn - 2;
      const double dist = static_cast<double>(k < 0 ? -k : k - (sn - 1));
      const double* __restrict pe = row0 + (e - si) * ss;
      const double* __restrict pe2 = row0 + (e2 - si) * ss;
      double* __restrict out = scratch + used * len;
      for (std::size_t j = 0; j < len; ++j) out[j] = extrapolated_ghost(pe[j], pe2[j], dist);
      s.row[r + 3] = out;
      ++used;
    }
  }
  return s;
}

}  // namespace hjc::rt
