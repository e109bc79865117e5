#include "runtime/boundary.hpp"

#include <algorithm>

namespace hjc::rt {
namespace {

constexpr double kInf = __builtin_inf();

// The ghost k cells out with the ceiling at position j (none: linear).
inline double ghost_at(double edge, double next, EdgeCeiling c, std::size_t j, int k) {
  return c.cap[0] ? extrapolated_ghost(edge, next, c.cap[k - 1][j], ceiling_rise(c.cap[k - 1][j], c.base[j]),
                                       static_cast<double>(k))
                : extrapolated_ghost(edge, next, kInf, 0.0, static_cast<double>(k));
}

// out[k - 1][j] = the ghost k cells beyond edge[j] (inner neighbour next[j])
// for k = k0..k1 (1 <= k0 <= k1 <= 3) and j < n, the ceiling read at
// position at + j: one pass over the edge rows for every ghost row.
template <class T>
void ghost_rows(const T* __restrict edge, const T* __restrict next, EdgeCeiling c, std::size_t at, int k0, int k1,
                T* const* out, std::size_t n) {
  T* __restrict o1 = out[0];
  T* __restrict o2 = out[1];
  T* __restrict o3 = out[2];
  const bool capped = c.cap[0] != nullptr;
  if (k0 == 1 && k1 == 3) {  // the common case, branch-free inner loop
    if (capped) {
      const double* __restrict c1 = c.cap[0] + at;
      const double* __restrict c2 = c.cap[1] + at;
      const double* __restrict c3 = c.cap[2] + at;
      const double* __restrict c0 = c.base + at;
      for (std::size_t j = 0; j < n; ++j) {
        o1[j] = extrapolated_ghost(edge[j], next[j], c1[j], ceiling_rise(c1[j], c0[j]), 1.0);
        o2[j] = extrapolated_ghost(edge[j], next[j], c2[j], ceiling_rise(c2[j], c0[j]), 2.0);
        o3[j] = extrapolated_ghost(edge[j], next[j], c3[j], ceiling_rise(c3[j], c0[j]), 3.0);
      }
    } else {
      for (std::size_t j = 0; j < n; ++j) {
        o1[j] = extrapolated_ghost(edge[j], next[j], kInf, 0.0, 1.0);
        o2[j] = extrapolated_ghost(edge[j], next[j], kInf, 0.0, 2.0);
        o3[j] = extrapolated_ghost(edge[j], next[j], kInf, 0.0, 3.0);
      }
    }
    return;
  }
  for (int k = k0; k <= k1; ++k) {
    T* __restrict o = out[k - 1];
    const double kk = static_cast<double>(k);
    if (capped) {
      const double* __restrict ck = c.cap[k - 1] + at;
      const double* __restrict c0 = c.base + at;
      for (std::size_t j = 0; j < n; ++j)
        o[j] = extrapolated_ghost(edge[j], next[j], ck[j], ceiling_rise(ck[j], c0[j]), kk);
    } else {
      for (std::size_t j = 0; j < n; ++j) o[j] = extrapolated_ghost(edge[j], next[j], kInf, 0.0, kk);
    }
  }
}

}  // namespace

template <class T>
void fill_ghosted_line(const T* src, std::size_t n, std::size_t stride, AxisBoundary b, T* line, EdgeRise rise) {
  constexpr std::size_t g = kGhostWidth;
  if (stride == 1) {
    for (std::size_t k = 0; k < n; ++k) line[g + k] = src[k];
  } else {
    for (std::size_t k = 0; k < n; ++k) line[g + k] = src[k * stride];
  }
  T* v = line + g;
  if (b == AxisBoundary::periodic) {
    for (std::size_t k = 1; k <= g; ++k) {
      v[-static_cast<std::ptrdiff_t>(k)] = v[n - k];
      v[n - 1 + k] = v[k - 1];
    }
  } else {
    for (std::size_t k = 1; k <= g; ++k) {
      v[-static_cast<std::ptrdiff_t>(k)] = ghost_at(v[0], v[1], rise.lo, 0, static_cast<int>(k));
      v[n - 1 + k] = ghost_at(v[n - 1], v[n - 2], rise.hi, 0, static_cast<int>(k));
    }
  }
}

template <class T>
void fill_padded_axis(const T* src, std::size_t outer, std::size_t n, std::size_t inner, AxisBoundary b, T* dst,
                      EdgeRise rise) {
  constexpr std::size_t g = kGhostWidth;
  for (std::size_t o = 0; o < outer; ++o) {
    const T* __restrict s = src + o * n * inner;
    T* __restrict d = dst + o * (n + 2 * g) * inner + g * inner;  // node 0 of the chunk
    std::copy(s, s + n * inner, d);
    if (b == AxisBoundary::periodic) {
      for (std::size_t k = 1; k <= g; ++k) {
        std::copy(s + (n - k) * inner, s + (n - k + 1) * inner, d - k * inner);
        std::copy(s + (k - 1) * inner, s + k * inner, d + (n - 1 + k) * inner);
      }
    } else if (inner == 1) {  // the last axis: six scalar ghosts per chunk
      const std::size_t at = o;
      for (int end = 0; end < 2; ++end) {
        const double e = end == 0 ? s[0] : s[n - 1], x = end == 0 ? s[1] : s[n - 2];  // the rule in double
        const EdgeCeiling c = end == 0 ? rise.lo : rise.hi;
        T* base = end == 0 ? d : d + n - 1;
        const std::ptrdiff_t dir = end == 0 ? -1 : 1;
        for (int k = 1; k <= 3; ++k) base[dir * k] = static_cast<T>(ghost_at(e, x, c, at, k));
      }
    } else {
      T* const lo[3] = {d - inner, d - 2 * inner, d - 3 * inner};
      T* const hi[3] = {d + n * inner, d + (n + 1) * inner, d + (n + 2) * inner};
      ghost_rows(s, s + inner, rise.lo, o * inner, 1, 3, lo, inner);
      ghost_rows(s + (n - 1) * inner, s + (n - 2) * inner, rise.hi, o * inner, 1, 3, hi, inner);
    }
  }
}

namespace {

template <class T>
StencilRowsT<T> rows_along(const T* row0, std::size_t i, std::size_t n, std::size_t stride, std::size_t len,
                           AxisBoundary b, T* scratch, EdgeRise rise, bool all_three, bool lo_kept, bool hi_kept) {
  StencilRowsT<T> s{};
  const auto si = static_cast<std::ptrdiff_t>(i);
  const auto sn = static_cast<std::ptrdiff_t>(n);
  const auto ss = static_cast<std::ptrdiff_t>(stride);
  int below = 0, above = 0;  // ghost rows needed beyond each end
  for (std::ptrdiff_t r = -3; r <= 3; ++r) {
    const std::ptrdiff_t k = si + r;
    if (k >= 0 && k < sn) {
      s.row[r + 3] = row0 + r * ss;
    } else if (b == AxisBoundary::periodic) {
      const std::ptrdiff_t w = k < 0 ? k + sn : k - sn;
      s.row[r + 3] = row0 + (w - si) * ss;
    } else if (k < 0) {
      below = std::max(below, static_cast<int>(-k));
    } else {
      above = std::max(above, static_cast<int>(k - (sn - 1)));
    }
  }
  // ghost rows k cells beyond an end go to scratch row k - 1 (below) or
  // 3 + k - 1 (above); rows are extrapolated from the two nodes at that end
  // (boundary.hpp's rule), all of one end in one pass
  T* const lo[3] = {scratch, scratch + len, scratch + 2 * len};
  T* const hi[3] = {scratch + 3 * len, scratch + 4 * len, scratch + 5 * len};
  if (below > 0) {
    if (!lo_kept) ghost_rows(row0 - si * ss, row0 + (1 - si) * ss, rise.lo, 0, 1, all_three ? 3 : below, lo, len);
    for (int k = 1; k <= below; ++k) s.row[3 - si - k] = lo[k - 1];
  }
  if (above > 0) {
    if (!hi_kept)
      ghost_rows(row0 + (sn - 1 - si) * ss, row0 + (sn - 2 - si) * ss, rise.hi, 0, 1, all_three ? 3 : above, hi, len);
    for (int k = 1; k <= above; ++k) s.row[3 + (sn - 1 - si) + k] = hi[k - 1];
  }
  return s;
}

}  // namespace

template <class T>
StencilRowsT<T> stencil_rows_along(const T* row0, std::size_t i, std::size_t n, std::size_t stride, std::size_t len,
                                   AxisBoundary b, T* scratch, EdgeRise rise) {
  return rows_along(row0, i, n, stride, len, b, scratch, rise, false, false, false);
}

template <class T>
StencilRowsT<T> stencil_rows_along_kept(const T* row0, std::size_t i, std::size_t n, std::size_t stride,
                                        std::size_t len, AxisBoundary b, T* scratch, EdgeRise rise, bool lo_kept,
                                        bool hi_kept) {
  return rows_along(row0, i, n, stride, len, b, scratch, rise, true, lo_kept, hi_kept);
}

#define HJC_BOUNDARY(T)                                                                                          \
  template void fill_ghosted_line<T>(const T*, std::size_t, std::size_t, AxisBoundary, T*, EdgeRise);             \
  template void fill_padded_axis<T>(const T*, std::size_t, std::size_t, std::size_t, AxisBoundary, T*, EdgeRise); \
  template StencilRowsT<T> stencil_rows_along<T>(const T*, std::size_t, std::size_t, std::size_t, std::size_t,    \
                                                 AxisBoundary, T*, EdgeRise);                                     \
  template StencilRowsT<T> stencil_rows_along_kept<T>(const T*, std::size_t, std::size_t, std::size_t,            \
                                                      std::size_t, AxisBoundary, T*, EdgeRise, bool, bool);
HJC_BOUNDARY(double)
HJC_BOUNDARY(float)
#undef HJC_BOUNDARY

}  // namespace hjc::rt
