#include "runtime/boundary.hpp"

#include <algorithm>

namespace hjc::rt {
namespace {

constexpr double kInf = __builtin_inf();

// The ghost k cells out with the ceiling at position j (none: linear).
inline double ghost_at(double edge, double next, EdgeCeiling c, std::size_t j, double k) {
  return c.level ? extrapolated_ghost(edge, next, c.level[j], c.slope[j], k) : extrapolated_ghost(edge, next, kInf, 0.0, k);
}

// out[j] = the ghost k cells beyond edge[j] (inner neighbour next[j]) for j < n
void ghost_run(const double* __restrict edge, const double* __restrict next, EdgeCeiling c, std::size_t at,
               double k, double* __restrict out, std::size_t n) {
  if (c.level) {
    const double* __restrict u = c.level + at;
    const double* __restrict s = c.slope + at;
    for (std::size_t j = 0; j < n; ++j) out[j] = extrapolated_ghost(edge[j], next[j], u[j], s[j], k);
  } else {
    for (std::size_t j = 0; j < n; ++j) out[j] = extrapolated_ghost(edge[j], next[j], kInf, 0.0, k);
  }
}

}  // namespace


void fill_ghosted_line(const double* src, std::size_t n, std::size_t stride, AxisBoundary b, double* line,
                       EdgeRise rise) {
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
      v[-static_cast<std::ptrdiff_t>(k)] = ghost_at(v[0], v[1], rise.lo, 0, kk);
      v[n - 1 + k] = ghost_at(v[n - 1], v[n - 2], rise.hi, 0, kk);
    }
  }
}

void fill_padded_axis(const double* src, std::size_t outer, std::size_t n, std::size_t inner, AxisBoundary b,
                      double* dst, EdgeRise rise) {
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
        ghost_run(a0, a1, rise.lo, o * inner, kk, lo, inner);
        ghost_run(z0, z1, rise.hi, o * inner, kk, hi, inner);
      }
    }
  }
}

StencilRows stencil_rows_along(const double* row0, std::size_t i, std::size_t n, std::size_t stride,
                               std::size_t len, AxisBoundary b, double* scratch, EdgeRise rise) {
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
      ghost_run(pe, pe2, k < 0 ? rise.lo : rise.hi, 0, dist, out, len);
      s.row[r + 3] = out;
      ++used;
    }
  }
  return s;
}

}  // namespace hjc::rt
