#pragma once
// What the sources of a stage say about the region beyond the grid's edges,
// for the ghost rule of boundary.hpp and the step bounds of the driver.
//
// The GRA value is a max over claim times s of min(r, q) along the path (or
// min(l, q) at the end), so V can be large beyond an edge only where the
// stage could claim a large value there. For each node of each end face of
// every non-periodic axis, EdgeBounds keeps, at the edge node and at its
// inner neighbour, the running maxima R of the target r and Q of the
// constraint q over the times solved so far, and the terminal function L.
// Each is extrapolated linearly beyond the edge (a non-finite slope counts
// as 0), except a terminal function that is the value of a downstream stage:
// it comes with that stage's own ghosts (EdgeGhosts), so that V1(x, 40) is
// extended beyond the edge as stage 1 extended it, not as a free line. The
// claimable value k cells out is
//   c_k = min(Q_k, max(R_k, L_k)),
// with its rise a_k = max(c_k - c_0, 0) from the edge (NaN counts as 0). The
// ingredients are extrapolated one by one: their min/max may have a kink
// at the edge node itself (q rising outward while r falls) that a linear
// extrapolation of c_0 and c_1 would miss.
//
// A stage whose tubes are fixed (constants or fields held for the whole
// solve) and whose terminal is a constant keeps no face arrays at all
// (`lazy`): its ceilings never change, and rise() recomputes them from r, q
// and l for the face nodes a block asks for, into the caller's scratch,
// with the same operations, so V is the same bit for bit. That saves the
// 64 / n_k bytes per node of each non-periodic axis k that the stored
// ceilings cost (33 B/node on the quadrotor's 9 to 11 nodes per axis).
//
// Face layout: the node with flat index f has face index
// (f / (n_k stride_k)) stride_k + f % stride_k on axis k (axis k removed,
// row-major), so a block of the driver maps to a contiguous run of a face.

#include "runtime/boundary.hpp"
#include "runtime/grid.hpp"
#include "runtime/projection.hpp"

#include <array>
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

/// The ghost values of a field beyond the end faces, k = 1..3 cells out, as
/// the stage that computed it extended it: lo[axis][k - 1][face node] (and
/// hi alike); empty vectors on periodic axes.
struct EdgeGhosts {
  std::vector<std::array<std::vector<double>, 3>> lo, hi;
  bool empty() const { return lo.empty(); }
};

/// Doubles EdgeBounds holds for a grid (for memory estimates).
/// (`tubes_change`, `lazy`: as the EdgeBounds constructor's: the running
/// maxima and the terminal kept besides the ceilings, three times the
/// doubles; lazy: none.)
std::size_t edge_bounds_doubles(const Grid& g, bool tubes_change = true, bool lazy = false);

class EdgeBounds {
 public:
  EdgeBounds() = default;
  /// Every face starts with nothing claimable (ghosts held at the edge
  /// value). `tubes_change` keeps what absorb() needs (the tubes' running
  /// maxima and the terminal function at the faces); without it the
  /// ceilings are fixed by start(). `lazy` (only without tubes_change, and
  /// for a constant terminal): no face arrays; the ceilings are recomputed
  /// from the tubes start() was given, which must stay alive and unchanged.
  EdgeBounds(const Grid& g, bool tubes_change, bool lazy = false);

  /// The ceilings from the terminal function l (and, if it is a downstream
  /// stage's value, that stage's ghosts of it) and the tubes r, q at t1
  /// (values over the grid, or constants).
  void start(const Grid& g, TubeView l, const EdgeGhosts* l_ghosts, TubeView r, TubeView q);
  /// R <- max(R, r), Q <- max(Q, q) at the edge nodes and their
  /// neighbours, then the ceilings anew (only with tubes_change).
  void absorb(const Grid& g, TubeView r, TubeView q);

  /// Folds the ghost values of v (k = 1..3 cells beyond each end of each
  /// non-periodic axis, by boundary.hpp's rule) into the range [lo, hi]:
  /// those above their edge value into hi, those below it into lo. Only the
  /// ghosts of the nodes in layers [layer0, layer1) of axis 0 (a slab; a
  /// 1-D grid has the one layer 0), so that threads can share the work.
  /// (T: double or float, the solver's precision; the range is in double.)
  /// `scratch`: lazy ceilings are computed into it (a worker's, reused).
  template <class T>
  void ghost_range(const Grid& g, const T* v, std::size_t layer0, std::size_t layer1, double& lo, double& hi,
                   std::vector<double>& scratch) const;

  /// The ghosts of v by boundary.hpp's rule under the current ceilings.
  template <class T>
  EdgeGhosts ghosts_of(const Grid& g, const T* v) const;

  /// Ceilings of axis k for the `count` nodes whose face indices start at
  /// `face` (contiguous); {} (no cap) on a periodic axis. Lazy bounds write
  /// them into `scratch` (8 count doubles; the pointers are valid until its
  /// next use), stored ones point into their faces. `lo`, `hi`: the ends
  /// the caller reads (an end left out is {}: it must not be read).
  EdgeRise rise(int k, std::size_t face, std::size_t count, std::vector<double>& scratch, bool lo = true,
                bool hi = true) const;

  /// Whether the ceilings are recomputed rather than stored.
  bool lazy() const { return lazy_; }

 private:
  struct Face {
    std::vector<double> cap[3], base;  // c_1..c_3 and c_0, per face node
    // with tubes_change: the running maxima of r and q and the terminal l,
    // at the edge node (e) and its inner neighbour (n); l 1..3 cells out
    std::vector<double> r_e, r_n, q_e, q_n, l_e, l_out[3];
  };
  void derive(Face& f) const;
  static EdgeCeiling ceiling(const Face& f, std::size_t at);
  bool edge(int k) const { return static_cast<std::size_t>(k) < edge_.size() && edge_[static_cast<std::size_t>(k)]; }
  /// Lazy: c_1..c_3 and c_0 of face nodes [face, face + count) of one end
  /// of axis k, computed from r_, q_ and l_ as start() would have stored them.
  void compute_ceilings(int k, int end, std::size_t face, std::size_t count, double* out) const;
  /// compute_ceilings where r or q is a fold of sub fields (its values
  /// folded part by part); i: the range's first face multi-index, ext: the face's extents.
  void folded_ceilings(int k, std::size_t ie, std::size_t ix, const std::array<std::size_t, kMaxDims>& i,
                       const std::array<std::size_t, kMaxDims>& ext, std::size_t count, const double lk[3],
                       double* out) const;
  /// The ceilings of a run of face nodes, stored or (lazy) computed into scratch.
  EdgeCeiling ceiling_at(int k, int end, std::size_t face, std::size_t count, std::vector<double>& scratch,
                         std::size_t slot) const;
  bool tubes_change_ = false, lazy_ = false;
  std::vector<char> edge_;             // per axis: non-periodic (has faces)
  std::vector<std::size_t> n_, s_;     // per axis: extent and stride (lazy)
  TubeView r_, q_;                     // lazy: the fixed tubes
  double l_ = 0.0;                     // lazy: the constant terminal
  std::vector<Face> lo_, hi_;  // per axis; empty on periodic axes and when lazy
};

}  // namespace hjc::rt
