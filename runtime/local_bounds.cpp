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

void box_range(const Grid& g, int m, const double* v, std::size_t off, std::size_t len, double* lo, double* hi,
               double* work_lo, double* work_hi) {
  // axes 0..m: whole blocks at offsets +-stride(k), folded one axis at a time
  // into lo / hi (a block on a non-periodic edge of such an axis has only
  // one neighbour there)
  const MultiIndex idx = g.multi(off);
  std::copy(v + off, v + off + len, lo);
  std::copy(v + off, v + off + len, hi);
  // the offsets of the 3^(m+1) blocks, built axis by axis
  std::size_t blocks[81];
  int count = 1;
  blocks[0] = off;
  for (int k = 0; k <= m; ++k) {
    const std::size_t n = g.extent(k), s = g.stride(k), ik = idx[static_cast<std::size_t>(k)];
    const bool wrap = g.boundary(k) == AxisBoundary::periodic;
    const int base = count;
    for (int b = 0; b < base; ++b) {
      if (ik > 0) blocks[count++] = blocks[b] - s;
      else if (wrap) blocks[count++] = blocks[b] + (n - 1) * s;
      if (ik + 1 < n) blocks[count++] = blocks[b] + s;
      else if (wrap) blocks[count++] = blocks[b] - (n - 1) * s;
    }
  }
  for (int b = 1; b < count; ++b) {
    const double* w = v + blocks[b];
    for (std::size_t j = 0; j < len; ++j) {
      lo[j] = w[j] < lo[j] ? w[j] : lo[j];
      hi[j] = w[j] > hi[j] ? w[j] : hi[j];
    }
  }
  // axes after m: within the block, as within_layer does within a layer
  double* wl = work_lo;
  double* wh = work_hi;
  for (int a = m + 1; a < g.dims(); ++a) {
    const std::size_t n = g.extent(a), s = g.stride(a), chunk = n * s, outer = len / chunk;
    const bool wrap = g.boundary(a) == AxisBoundary::periodic;
    std::copy(lo, lo + len, wl);
    std::copy(hi, hi + len, wh);
    for (std::size_t o = 0; o < outer; ++o) {
      const double* il = wl + o * chunk;
      const double* ih = wh + o * chunk;
      double* ol = lo + o * chunk;
      double* oh = hi + o * chunk;
      auto fold = [&](std::size_t c, std::size_t from) {
        ol[c] = il[from] < ol[c] ? il[from] : ol[c];
        oh[c] = ih[from] > oh[c] ? ih[from] : oh[c];
      };
      if (s >= chunk) continue;
      for (std::size_t c = 0; c + s < chunk; ++c) fold(c, c + s);
      for (std::size_t c = s; c < chunk; ++c) fold(c, c - s);
      if (wrap) {
        for (std::size_t c = chunk - s; c < chunk; ++c) fold(c, c + s - chunk);
        for (std::size_t c = 0; c < s; ++c) fold(c, c + chunk - s);
      }
    }
  }
}

}  // namespace hjc::rt
