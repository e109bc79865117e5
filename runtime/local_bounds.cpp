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
void dilate_once(const Grid& g, int axis, const std::uint8_t* in_layer, std::uint8_t* out_layer) {
  const std::size_t n = g.extent(axis), s = g.stride(axis), chunk = n * s, outer = g.stride(0) / chunk;
  const bool wrap = g.boundary(axis) == AxisBoundary::periodic;
  const std::size_t last = chunk - s;
  for (std::size_t o = 0; o < outer; ++o) {
    const std::uint8_t* in = in_layer + o * chunk;
    std::uint8_t* out = out_layer + o * chunk;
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

void box_range(const Grid& g, int m, const double* v, std::size_t off, std::size_t len, double* lo, double* hi,
               double* work_lo, double* work_hi) {
  // The passes alternate between (lo, hi) and (work_lo, work_hi), starting
  // where an even number of passes is left, so that the last writes lo, hi.
  const int inner = g.dims() - 1 - m;
  double* al = inner % 2 == 0 ? lo : work_lo;
  double* ah = inner % 2 == 0 ? hi : work_hi;
  double* bl = inner % 2 == 0 ? work_lo : lo;
  double* bh = inner % 2 == 0 ? work_hi : hi;
  // axes 0..m: the block and its neighbours at offsets +-stride(k) (the
  // 3^(m+1) blocks built axis by axis; on a non-periodic edge of such an
  // axis a block has one neighbour there)
  const MultiIndex idx = g.multi(off);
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
  {
    const double* w0 = v + blocks[0];
    for (std::size_t j = 0; j < len; ++j) al[j] = ah[j] = w0[j];
  }
  for (int b = 1; b < count; ++b) {
    const double* w = v + blocks[b];
    for (std::size_t j = 0; j < len; ++j) {
      al[j] = w[j] < al[j] ? w[j] : al[j];
      ah[j] = w[j] > ah[j] ? w[j] : ah[j];
    }
  }
  // axes after m, within the block: out = op(in[i - 1], in[i], in[i + 1])
  // along the axis, rows of `s` values at a time
  for (int a = m + 1; a < g.dims(); ++a) {
    const std::size_t n = g.extent(a), s = g.stride(a), chunk = n * s, outer = len / chunk;
    const bool wrap = g.boundary(a) == AxisBoundary::periodic;
    for (std::size_t o = 0; o < outer; ++o) {
      const double* il = al + o * chunk;
      const double* ih = ah + o * chunk;
      double* ol = bl + o * chunk;
      double* oh = bh + o * chunk;
      for (std::size_t c = s; c + s < chunk; ++c) {
        const double l3 = std::min(il[c - s], il[c + s]), h3 = std::max(ih[c - s], ih[c + s]);
        ol[c] = l3 < il[c] ? l3 : il[c];
        oh[c] = h3 > ih[c] ? h3 : ih[c];
      }
      // the first and the last row: one neighbour inside, one by wrap-around
      const std::size_t last = chunk - s;
      for (std::size_t c = 0; c < s; ++c) {
        double l0 = std::min(il[c], il[c + s]), h0 = std::max(ih[c], ih[c + s]);
        double l1 = std::min(il[last + c], il[last + c - s]), h1 = std::max(ih[last + c], ih[last + c - s]);
        if (wrap) {
          l0 = std::min(l0, il[last + c]);
          h0 = std::max(h0, ih[last + c]);
          l1 = std::min(l1, il[c]);
          h1 = std::max(h1, ih[c]);
        }
        ol[c] = l0;
        oh[c] = h0;
        ol[last + c] = l1;
        oh[last + c] = h1;
      }
    }
    std::swap(al, bl);
    std::swap(ah, bh);
  }
}

}  // namespace hjc::rt
