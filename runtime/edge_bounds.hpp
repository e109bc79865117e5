#pragma once
// What the sources of a stage say about the region beyond the grid's edges,
// for the ghost rule of boundary.hpp.
//
// The GRA value is a max over claim times s of min(r, q) along the path (or
// min(l, q) at the end), so V can be large only where one of the values the
// stage can still claim is large: the terminal value min(q, max(r, l)) at
// t1, or min(q(s), r(s)) at a time s still ahead in the backward solve. For
// each node of each end face of every non-periodic axis, EdgeBounds keeps
// the running maximum U of those values at the edge node and at its inner
// neighbour; the ghost rule reads the level U_edge and the outward slope
// U_edge - U_next per cell (NaN, from inf - inf, counts as 0).
//
// Face layout: the node with flat index f has face index
// (f / (n_k stride_k)) stride_k + f % stride_k on axis k (axis k removed,
// row-major), so a block of the driver maps to a contiguous run of a face.

#include "runtime/boundary.hpp"
#include "runtime/grid.hpp"
#include "runtime/projection.hpp"

#include <cstddef>
#include <vector>

namespace hjc::rt {

/// Face index on axis k of the node with flat index f (see above).
inline std::size_t face_index(const Grid& g, int k, std::size_t f) {
  const std::size_t s = g.stride(k), ns = g.extent(k) * s;
  return (f / ns) * s + f % s;
}

/// Number of nodes of one end face of axis k.
inline std::size_t face_size(const Grid& g, int k) { return g.size() / g.extent(k); }

/// Doubles EdgeBounds holds for a grid (for memory estimates).
std::size_t edge_bounds_doubles(const Grid& g);

class EdgeBounds {
 public:
  EdgeBounds() = default;
  /// Every face starts with U = -inf (ghosts held at the edge value) until
  /// something is absorbed.
  explicit EdgeBounds(const Grid& g);

  /// U <- max(U, min(a, b)) at the edge nodes and their neighbours, then
  /// the slopes anew (a, b: tubes over the whole grid, or constants).
  void absorb(const Grid& g, TubeView a, TubeView b);

  /// Folds the ghost values of v (k = 1..3 cells beyond each end of each
  /// non-periodic axis, by boundary.hpp's rule) into the range [lo, hi]:
  /// those above their edge value into hi, those below it into lo. Only the
  /// ghosts of the nodes in layers [layer0, layer1) of axis 0 (a slab; a
  /// 1-D grid has the one layer 0), so that threads can share the work.
  void ghost_range(const Grid& g, const double* v, std::size_t layer0, std::size_t layer1, double& lo,
                   double& hi) const;

  /// Ceilings of axis k for the nodes whose face indices start at `face`
  /// (contiguous); {} (no cap) on a periodic axis.
  EdgeRise rise(int k, std::size_t face) const;

 private:
  struct Face {
    std::vector<double> u_edge, u_next, slope;  // per face node
  };
  std::vector<Face> lo_, hi_;  // per axis; empty on periodic axes
};

}  // namespace hjc::rt
