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
// run in parallel. clip_near works on one block.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "runtime/grid.hpp"

namespace hjc::rt {

/// Nodes around a binding node (v == r or v == q) whose steps are bounded.
inline constexpr int kLocalRadius = 2;

/// near <- 1 at the nodes of layers [begin, end) within `radius` nodes along
/// every axis of a node with binding 1, except nodes on a non-periodic edge
/// (their neighbourhood misses the values beyond the edge, which the edge
/// rule bounds). Returns the number of nodes set. `work` holds one layer.
std::size_t near_binding(const Grid& g, const std::uint8_t* binding, std::uint8_t* near, int radius,
                         std::size_t begin, std::size_t end, std::vector<std::uint8_t>& work);

/// For the len nodes of a block starting at flat index `off` (consecutive
/// nodes; any layout): where near[j], o[j] <- o[j] clipped to the range of v
/// over node off + j and its 2d axis neighbours (wrap-around on periodic
/// axes; near is never set on a non-periodic edge). Returns nothing; reads v,
/// writes o.
void clip_near(const Grid& g, const double* v, std::size_t off, std::size_t len, const std::uint8_t* near,
               double* o);

}  // namespace hjc::rt
