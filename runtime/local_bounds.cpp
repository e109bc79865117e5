#include "runtime/local_bounds.hpp"

#include <algorithm>

namespace hjc::rt {
namespace {

// Index j of a neighbour k steps from i on an axis of n nodes, or -1 past a
// non-periodic edge.
std::ptrdiff_t neighbour(std::ptrdiff_t i, std::ptrdiff_t k, std::ptrdiff_t n, bool wrap) {
  std::ptrdiff_t j = i + k;
  if (j >= 0 && j < n) return j;
  if (!wrap) return -1;
  return ((j % n) + n) % n;
}

// dst layer <- op over the layers of src within `radius` along axis 0.
template <class T, class Op>
void across_layers(const Grid& g, const T* src, T* dst, std::size_t layer, int radius, Op op) {
  const std::size_t s = g.stride(0);
  const auto n = static_cast<std::ptrdiff_t>(g.extent(0));
  const bool wrap = g.boundary(0) == AxisBoundary::periodic;
  T* out = dst + layer * s;
  std::copy(src + layer * s, src + (layer + 1) * s, out);
  for (std::ptrdiff_t k = -radius; k <= radius; ++k) {
    const std::ptrdiff_t j = k == 0 ? -1 : neighbour(static_cast<std::ptrdiff_t>(layer), k, n, wrap);
    if (j < 0) continue;
    const T* in = src + static_cast<std::size_t>(j) * s;
    for (std::size_t c = 0; c < s; ++c) out[c] = op(out[c], in[c]);
  }
}

// In place along axis a >= 1 within one layer (a copy in `work`). For each
// shift k the rows i whose neighbour i + k exists form one contiguous run of
// (rows x stride) values, so every inner loop is unit-stride; a periodic
// axis adds the wrapped rows.
template <class T, class Op>
void within_layer(const Grid& g, T* layer, int axis, int radius, std::vector<T>& work, Op op) {
  const std::size_t n = g.extent(axis), s = g.stride(axis), chunk = n * s, outer = g.stride(0) / chunk;
  const bool wrap = g.boundary(axis) == AxisBoundary::periodic;
  work.assign(layer, layer + g.stride(0));
  for (std::size_t o = 0; o < outer; ++o) {
    const T* in = work.data() + o * chunk;
    T* out = layer + o * chunk;
    for (int k = 1; k <= radius; ++k) {
      const std::size_t sh = static_cast<std::size_t>(k) * s;
      if (sh >= chunk) break;
      // out[i] with neighbour i + k (rows 0 .. n-1-k), then i - k (rows k .. n-1)
      for (std::size_t c = 0; c + sh < chunk; ++c) out[c] = op(out[c], in[c + sh]);
      for (std::size_t c = sh; c < chunk; ++c) out[c] = op(out[c], in[c - sh]);
      if (wrap) {
        for (std::size_t c = chunk - sh; c < chunk; ++c) out[c] = op(out[c], in[c + sh - chunk]);
        for (std::size_t c = 0; c < sh; ++c) out[c] = op(out[c], in[c + chunk - sh]);
      }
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
  auto any = [](std::uint8_t a, std::uint8_t b) { return static_cast<std::uint8_t>(a | b); };
  const std::size_t s = g.stride(0);
  std::size_t count = 0;
  for (std::size_t layer = begin; layer < end; ++layer) {
    std::uint8_t* out = near + layer * s;
    across_layers(g, binding, near, layer, radius, any);
    for (int a = 1; a < g.dims(); ++a) within_layer(g, out, a, radius, work, any);
    clear_edges(g, out, layer);
    for (std::size_t c = 0; c < s; ++c) count += out[c];
  }
  return count;
}

void clip_near(const Grid& g, const double* v, std::size_t off, std::size_t len, const std::uint8_t* near,
               double* o) {
  const int d = g.dims();
  MultiIndex idx = g.multi(off);
  for (std::size_t j = 0; j < len; ++j) {
    if (near[j]) {
      const std::size_t i = off + j;
      double lo = v[i], hi = v[i];
      for (int k = 0; k < d; ++k) {
        const std::size_t ik = idx[static_cast<std::size_t>(k)], n = g.extent(k), s = g.stride(k);
        // near is never set on a non-periodic edge: both neighbours exist
        const std::size_t down = ik > 0 ? i - s : i + (n - 1) * s;
        const std::size_t up = ik + 1 < n ? i + s : i - (n - 1) * s;
        lo = std::min(lo, std::min(v[down], v[up]));
        hi = std::max(hi, std::max(v[down], v[up]));
      }
      o[j] = std::min(hi, std::max(lo, o[j]));
    }
    for (int k = d - 1; k >= 0; --k) {  // the next node's multi-index
      if (++idx[static_cast<std::size_t>(k)] < g.extent(k)) break;
      idx[static_cast<std::size_t>(k)] = 0;
    }
  }
}

}  // namespace hjc::rt
