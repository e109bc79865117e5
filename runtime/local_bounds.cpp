#include "runtime/local_bounds.hpp"

#include <algorithm>

namespace hjc::rt {
namespace {

constexpr int kMaxRadius = 8;  // near_binding's radius: at most this

// dst layer <- the OR of the layers of src within `radius` along axis 0, in
// one pass over up to 2 radius + 1 rows.
void across_layers(const Grid& g, const std::uint8_t* src, std::uint8_t* dst, std::size_t layer, int radius) {
  const std::size_t s = g.stride(0);
  const auto n = static_cast<std::ptrdiff_t>(g.extent(0));
  const bool wrap = g.boundary(0) == AxisBoundary::periodic;
  const std::uint8_t* rows[2 * kMaxRadius + 1]{};
  int count = 0;
  for (std::ptrdiff_t k = -radius; k <= radius; ++k) {
    std::ptrdiff_t j = static_cast<std::ptrdiff_t>(layer) + k;
    if (j < 0 || j >= n) {
      if (!wrap) continue;
      j = ((j % n) + n) % n;
    }
    rows[count++] = src + static_cast<std::size_t>(j) * s;
  }
  std::uint8_t* out = dst + layer * s;
  std::copy(rows[0], rows[0] + s, out);
  for (int r = 1; r < count; ++r) {
    const std::uint8_t* in = rows[r];
    for (std::size_t c = 0; c < s; ++c) out[c] = static_cast<std::uint8_t>(out[c] | in[c]);
  }
}

// out <- the OR of in over the rows within one along axis a >= 1 (rows of
// stride(a) values; wrap-around on a periodic axis), for one layer.
void dilate_once(const Grid& g, int axis, const std::uint8_t* __restrict in_layer, std::uint8_t* __restrict out_layer) {
  const std::size_t n = g.extent(axis), s = g.stride(axis), chunk = n * s, outer = g.stride(0) / chunk;
  const bool wrap = g.boundary(axis) == AxisBoundary::periodic;
  const std::size_t last = chunk - s;
  if (s == 1) {
    // the unit-stride axis: its rows are short (21 nodes in the 4-D specs),
    // so the layer is one run, every row's two ends then made again
    const std::size_t size = outer * chunk;
    for (std::size_t c = 1; c + 1 < size; ++c)
      out_layer[c] = static_cast<std::uint8_t>(in_layer[c - 1] | in_layer[c] | in_layer[c + 1]);
    for (std::size_t o = 0; o < outer; ++o) {
      const std::uint8_t* in = in_layer + o * chunk;
      std::uint8_t* out = out_layer + o * chunk;
      out[0] = static_cast<std::uint8_t>(in[0] | in[1] | (wrap ? in[last] : 0));
      out[last] = static_cast<std::uint8_t>(in[last] | in[last - 1] | (wrap ? in[0] : 0));
    }
    return;
  }
  for (std::size_t o = 0; o < outer; ++o) {
    const std::uint8_t* __restrict in = in_layer + o * chunk;
    std::uint8_t* __restrict out = out_layer + o * chunk;
    for (std::size_t c = s; c < last; ++c) out[c] = static_cast<std::uint8_t>(in[c - s] | in[c] | in[c + s]);
    for (std::size_t c = 0; c < s; ++c) {
      out[c] = static_cast<std::uint8_t>(in[c] | in[c + s] | (wrap ? in[last + c] : 0));
      out[last + c] = static_cast<std::uint8_t>(in[last + c] | in[last + c - s] | (wrap ? in[c] : 0));
    }
  }
}

// Zeroes the nodes of `layer` that lie on a non-periodic edge.
void clear_edges(const Grid& g, std::uint8_t* layer, std::size_t index) {
  const std::size_t size = g.stride(0);
  if (g.boundary(0) != AxisBoundary::periodic && (index == 0 || index + 1 == g.extent(0))) {
    std::fill(layer, layer + size, std::uint8_t{0});
    return;
  }
  for (int a = 1; a < g.dims(); ++a) {
    if (g.boundary(a) == AxisBoundary::periodic) continue;
    const std::size_t n = g.extent(a), s = g.stride(a), outer = size / (n * s);
    for (std::size_t o = 0; o < outer; ++o) {
      std::fill(layer + o * n * s, layer + o * n * s + s, std::uint8_t{0});
      std::fill(layer + o * n * s + (n - 1) * s, layer + (o + 1) * n * s, std::uint8_t{0});
    }
  }
}

}  // namespace

std::size_t near_binding(const Grid& g, const std::uint8_t* binding, std::uint8_t* near, int radius,
                         std::size_t begin, std::size_t end, std::vector<std::uint8_t>& work) {
  const std::size_t s = g.stride(0);
  work.resize(s);
  radius = std::min(radius, kMaxRadius);
  std::size_t count = 0;
  for (std::size_t layer = begin; layer < end; ++layer) {
    std::uint8_t* out = near + layer * s;
    across_layers(g, binding, near, layer, radius);
    // radius passes of radius one along each further axis, alternating
    // between the layer and `work` (an even number of passes ends in the layer)
    for (int a = 1; a < g.dims(); ++a)
      for (int r = 0; r < radius; ++r) {
        const bool to_work = (((a - 1) * radius + r) % 2) == 0;
        if (to_work) dilate_once(g, a, out, work.data());
        else dilate_once(g, a, work.data(), out);
      }
    if (((g.dims() - 1) * radius) % 2 == 1) std::copy(work.begin(), work.end(), out);
    clear_edges(g, out, layer);
    for (std::size_t c = 0; c < s; ++c) count += out[c];
  }
  return count;
}

namespace {

// up[j] (+)= c max(0, max(a[j], b[j]) - x[j]), down[j] (+)= c max(0, x[j] -
// min(a[j], b[j])) for j < n; the first axis assigns
template <bool kFirst, class T>
void add_rise(const T* __restrict x, const T* __restrict a, const T* __restrict b, T c,
              std::size_t n, T* __restrict up, T* __restrict down) {
  for (std::size_t j = 0; j < n; ++j) {
    const T hi = std::max(a[j], b[j]) - x[j], lo = x[j] - std::min(a[j], b[j]);
    const T u = c * (hi > T(0) ? hi : T(0)), w = c * (lo > T(0) ? lo : T(0));
    up[j] = kFirst ? u : up[j] + u;
    down[j] = kFirst ? w : down[j] + w;
  }
}
template <class T>
void add_rise(bool first, const T* x, const T* a, const T* b, T c, std::size_t n, T* up,
              T* down) {
  if (first) add_rise<true, T>(x, a, b, c, n, up, down);
  else add_rise<false, T>(x, a, b, c, n, up, down);
}

// The same along a unit-stride axis of n nodes, for `rows` consecutive rows
// of it, in one call: the interior of each row, then its two ends (their
// outer neighbour by wrap-around, or themselves). The arithmetic of every
// node is add_rise's, so the result is bitwise the same as a call per row
// and end; the calls were most of the cost on short rows.
template <bool kFirst, class T>
void add_rise_rows(const T* __restrict x, std::size_t n, std::size_t rows, bool wrap, T c,
                   T* __restrict up, T* __restrict down) {
  auto one = [&](std::size_t j, T a, T b) {
    const T hi = std::max(a, b) - x[j], lo = x[j] - std::min(a, b);
    const T u = c * (hi > T(0) ? hi : T(0)), w = c * (lo > T(0) ? lo : T(0));
    up[j] = kFirst ? u : up[j] + u;
    down[j] = kFirst ? w : down[j] + w;
  };
  for (std::size_t r = 0; r < rows; ++r) {
    const std::size_t base = r * n, last = base + n - 1;
    for (std::size_t j = base + 1; j < last; ++j) {
      const T hi = std::max(x[j - 1], x[j + 1]) - x[j], lo = x[j] - std::min(x[j - 1], x[j + 1]);
      const T u = c * (hi > T(0) ? hi : T(0)), w = c * (lo > T(0) ? lo : T(0));
      up[j] = kFirst ? u : up[j] + u;
      down[j] = kFirst ? w : down[j] + w;
    }
    one(base, wrap ? x[last] : x[base], x[base + 1]);
    one(last, x[last - 1], wrap ? x[base] : x[last]);
  }
}

}  // namespace

template <class T, class O>
void clip_to_reach(const Grid& g, int m, const T* v, std::size_t off, std::size_t len, const double* cd,
                   const std::uint8_t* near, O* o, T* up, T* down) {
  const T* x = v + off;
  T c[kMaxDims];
  for (int k = 0; k < g.dims(); ++k) c[k] = static_cast<T>(cd[k]);
  const MultiIndex idx = g.multi(off);
  // axes 0..m: the neighbouring blocks at -+stride(k); on a non-periodic edge
  // the block itself stands in (near is 0 there, and it adds nothing)
  for (int k = 0; k <= m; ++k) {
    const std::size_t n = g.extent(k), s = g.stride(k), ik = idx[static_cast<std::size_t>(k)];
    const bool wrap = g.boundary(k) == AxisBoundary::periodic;
    const T* a = ik > 0 ? x - s : (wrap ? x + (n - 1) * s : x);
    const T* b = ik + 1 < n ? x + s : (wrap ? x - (n - 1) * s : x);
    add_rise(k == 0, x, a, b, c[k], len, up, down);
  }
  // axes after m: within the block; the first and last rows of each chunk
  // take their outer neighbour by wrap-around, or themselves
  for (int k = m + 1; k < g.dims(); ++k) {
    const std::size_t n = g.extent(k), s = g.stride(k), chunk = n * s, outer = len / chunk, last = chunk - s;
    const bool wrap = g.boundary(k) == AxisBoundary::periodic;
    if (s == 1 && n >= 2) {  // the last axis: every row in one call
      if (k == 0) add_rise_rows<true, T>(x, n, outer, wrap, c[k], up, down);
      else add_rise_rows<false, T>(x, n, outer, wrap, c[k], up, down);
      continue;
    }
    for (std::size_t ch = 0; ch < outer; ++ch) {
      const std::size_t base = ch * chunk;
      const T* xc = x + base;
      const bool first = k == 0;  // m = -1: axis 0 lies within the block
      add_rise(first, xc + s, xc, xc + 2 * s, c[k], last - s, up + base + s, down + base + s);
      add_rise(first, xc, wrap ? xc + last : xc, xc + s, c[k], s, up + base, down + base);
      add_rise(first, xc + last, xc + last - s, wrap ? xc : xc + last, c[k], s, up + base + last,
               down + base + last);
    }
  }
  for (std::size_t j = 0; j < len; ++j) {
    const T hi = x[j] + up[j], lo = x[j] - down[j];
    const O clipped = o[j] > hi ? static_cast<O>(hi) : (o[j] < lo ? static_cast<O>(lo) : o[j]);
    o[j] = near[j] ? clipped : o[j];
  }
}

template void clip_to_reach<double, double>(const Grid&, int, const double*, std::size_t, std::size_t,
                                            const double*, const std::uint8_t*, double*, double*, double*);
template void clip_to_reach<float, float>(const Grid&, int, const float*, std::size_t, std::size_t, const double*,
                                          const std::uint8_t*, float*, float*, float*);
template void clip_to_reach<float, double>(const Grid&, int, const float*, std::size_t, std::size_t,
                                           const double*, const std::uint8_t*, double*, float*, float*);

}  // namespace hjc::rt

