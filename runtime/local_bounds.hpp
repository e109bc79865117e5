#pragma once
// Local bounds at the projection's kinks (stage_solver.cpp, "Local bounds").
//
// Where the target or the constraint sets V (v == r or v == q), the
// projection leaves a kink, and WENO5/ENO reconstructions across it create
// new local extrema: in a lane narrower than a stencil, V grew above every
// neighbour step after step (runtime/README.md, "Local bounds"). Within
// `kLocalRadius` nodes of such a node, a step may not take V outside the
// range of its 3^d neighbourhood at the step's start: the exact evolution
// over one step (CFL <= 1) reads V only within one cell, so it keeps V
// within that range up to the error of linear interpolation, which at a
// kink is already the scheme's own.
//
// near_binding works on one slab (layers [begin, end) of axis 0): it reads
// neighbouring layers of its input and writes only its own layers, so slabs
// run in parallel. box_range works on one block, in the cache.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "runtime/grid.hpp"

namespace hjc::rt {

/// Nodes around a binding node (v == r or v == q) whose steps are bounded.
inline constexpr int kLocalRadius = 2;

/// near <- 1 at the nodes of layers [begin, end) within `radius` (<= 8) nodes along
/// every axis of a node with binding 1, except nodes on a non-periodic edge
/// (their neighbourhood misses the values beyond the edge, which the edge
/// rule bounds). Returns the number of nodes set. `work` holds one layer.
std::size_t near_binding(const Grid& g, const std::uint8_t* binding, std::uint8_t* near, int radius,
                         std::size_t begin, std::size_t end, std::vector<std::uint8_t>& work);

/// lo / hi <- the min / max of v over the 3^d box around each node of a
/// block: the len = stride(m) nodes at `off` whose indices on axes 0..m are
/// fixed (m = -1: the whole grid). Wrap-around on periodic axes; truncated
/// at the other edges. work_lo, work_hi: len values each.
void box_range(const Grid& g, int m, const double* v, std::size_t off, std::size_t len, double* lo, double* hi,
               double* work_lo, double* work_hi);

/// o[i] <- min(hi[i], max(lo[i], o[i])) where near[i], for i < n.
inline void clip_near(double* __restrict o, std::size_t n, const std::uint8_t* __restrict near,
                      const double* __restrict lo, const double* __restrict hi) {
  for (std::size_t i = 0; i < n; ++i) {
    const double c = o[i] < lo[i] ? lo[i] : (o[i] > hi[i] ? hi[i] : o[i]);
    o[i] = near[i] ? c : o[i];
  }
}

}  // namespace hjc::rt
