#pragma once
// Local bounds at the projection's kinks (stage_solver.cpp, "Local bounds").
//
// Where the target or the constraint sets V (v == r or v == q), the
// projection leaves a kink, and WENO5/ENO reconstructions across it create
// new local extrema: in a lane narrower than a stencil, V grew above every
// neighbour step after step (runtime/README.md, "Local bounds"). Within
// `kLocalRadius` nodes of such a node, a step may not move V further than
// its reach: with alpha_k bounding |f_k|, the exact step moves V by at most
// dt sum_k alpha_k |dV/dx_k|, and for V linear between nodes |dV/dx_k| dx_k
// is the rise (fall) to the higher (lower) neighbour along axis k. So
//   v - sum_k c_k fall_k  <=  v_new  <=  v + sum_k c_k rise_k,   c_k = alpha_k dt / dx_k.
// Exact for linear V; on curved V it costs what linear interpolation misses
// over one step, and at a kink the cell the scheme loses there anyway.
//
// near_binding works on one slab (layers [begin, end) of axis 0): it reads
// neighbouring layers of its input and writes only its own layers, so slabs
// run in parallel. clip_to_reach works on one block, in the cache.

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

/// The local bound at the len nodes of a block (the len = stride(m) nodes at
/// `off` whose indices on axes 0..m are fixed; m = -1: the whole grid):
/// where near[j], o[j] <- o[j] clipped to
///   [v - sum_k c_k max(0, v - min(v_k-, v_k+)), v + sum_k c_k max(0, max(v_k-, v_k+) - v)]
/// at node off + j, v_k-+ its neighbours along axis k (wrap-around on a
/// periodic axis; near is never set on a non-periodic edge) and
/// c_k = alpha_k dt / dx_k. up, down: len values of scratch each.
/// T: double or float (the solver's precision); c is converted to T. O:
/// T, or double for a float solver's values before they are stored.
template <class T, class O>
void clip_to_reach(const Grid& g, int m, const T* v, std::size_t off, std::size_t len, const double* c,
                   const std::uint8_t* near, O* o, T* up, T* down);

}  // namespace hjc::rt
