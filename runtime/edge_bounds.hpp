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
// Such a stage hands its value on with traced ghosts (EdgeGhosts::traced):
// its value at the edge layer and the inner layer of each end face, and its
// lazy ceilings, from which any ghost is recomputed. That is 2 doubles per
// face node instead of 3, and a stage that reads it as its terminal with
// fixed tubes of its own is lazy too along the blocks' axis m: there its
// ceilings come from its tubes and the traced ghosts of l, and it keeps
// those 2 doubles per face node instead of 4; its other axes' ceilings are
// stored (store_axes; blocks.hpp, traced_stored_axes: recomputing them cost
// the warehouse 9% of its time). The warehouse's second stage: 7.7 B/node
// of edges instead of 9.2. One level only: a stage whose terminal is traced
// hands its own value on with stored ghosts, so a ceiling never costs more
// than two stages' arithmetic.
//
// Face layout: the node with flat index f has face index
// (f / (n_k stride_k)) stride_k + f % stride_k on axis k (axis k removed,
// row-major), so a block of the driver maps to a contiguous run of a face.

#include "runtime/boundary.hpp"
#include "runtime/grid.hpp"
#include "runtime/projection.hpp"

#include <array>
#include <cstddef>
#include <memory>
#include <vector>

namespace hjc::rt {

/// Face index on axis k of the node with flat index f (see above).
inline std::size_t face_index(const Grid& g, int k, std::size_t f) {
  const std::size_t s = g.stride(k), ns = g.extent(k) * s;
  return (f / ns) * s + f % s;
}

/// Number of nodes of one end face of axis k.
inline std::size_t face_size(const Grid& g, int k) { return g.size() / g.extent(k); }

class EdgeBounds;

/// The ghost values of a field beyond the end faces, k = 1..3 cells out, as
/// the stage that computed it extended it. Stored: lo[axis][k - 1][face node]
/// (and hi alike); empty vectors on periodic axes. Traced (`bounds` set):
/// the field's values at the edge layer and the inner layer of each end face,
/// lo_layers[axis][0 or 1][face node] (hi alike), and that stage's lazy
/// ceilings, from which ghosts() recomputes them bit for bit.
struct EdgeGhosts {
  std::vector<std::array<std::vector<double>, 3>> lo, hi;
  std::shared_ptr<const EdgeBounds> bounds;
  std::vector<std::array<std::vector<double>, 2>> lo_layers, hi_layers;
  /// Traced: the fields of the grid that the ceilings read (the stage's
  /// tubes; they stay alive as long as these ghosts do).
  std::vector<std::shared_ptr<const std::vector<double>>> fields;

  bool empty() const { return lo.empty() && !bounds; }
  bool traced() const { return bounds != nullptr; }
  /// The ghosts c = 1..3 cells out, out[(c - 1) count + j], of face nodes
  /// [face, face + count) of end `end` (0 low, 1 high) of axis `axis`, stored
  /// or traced; `scratch`: 4 count doubles for the traced ceilings.
  void ghosts(int axis, int end, std::size_t face, std::size_t count, double* out, double* scratch) const;
};

/// Stored ghosts with the values of traced ones (for a reader that would
/// otherwise keep the traced stage's fields alive).
EdgeGhosts stored_ghosts(const Grid& g, const EdgeGhosts& traced);

/// Doubles EdgeBounds holds for a grid (for memory estimates).
/// (`tubes_change`, `lazy`: as the EdgeBounds constructor's: the running
/// maxima and the terminal kept besides the ceilings, three times the
/// doubles; lazy: none, or with a traced terminal (`traced`) the 2 doubles
/// per face node of its traced ghosts, which it holds.)
/// With a traced terminal, `stored_axes` are those whose ceilings are stored
/// all the same (EdgeBounds::store_axes).
std::size_t edge_bounds_doubles(const Grid& g, bool tubes_change = true, bool lazy = false, bool traced = false,
                                const std::vector<char>& stored_axes = {});

/// The doubles of traced ghosts (EdgeGhosts::traced) on a grid.
std::size_t traced_ghosts_doubles(const Grid& g);

class EdgeBounds {
 public:
  EdgeBounds() = default;
  /// Every face starts with nothing claimable (ghosts held at the edge
  /// value). `tubes_change` keeps what absorb() needs (the tubes' running
  /// maxima and the terminal function at the faces); without it the
  /// ceilings are fixed by start(). `lazy` (only without tubes_change, and
  /// for a constant terminal or one with traced ghosts): no face arrays; the
  /// ceilings are recomputed from the tubes start() was given, which must
  /// stay alive and unchanged, and the terminal's traced ghosts.
  EdgeBounds(const Grid& g, bool tubes_change, bool lazy = false);

  /// The ceilings from the terminal function l (and, if it is a downstream
  /// stage's value, that stage's ghosts of it) and the tubes r, q at t1
  /// (values over the grid, or constants). Lazy bounds keep traced ghosts
  /// (their l is then that stage's value, whose face layers they hold).
  void start(const Grid& g, TubeView l, std::shared_ptr<const EdgeGhosts> l_ghosts, TubeView r, TubeView q);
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
  /// Whether they are recomputed from a terminal's traced ghosts.
  bool traced_terminal() const { return trace_ != nullptr; }
  /// Under a traced terminal, the axes (per axis, nonzero) whose ceilings
  /// start() stores all the same: those whose ceilings the blocks ask for
  /// several times a stage (blocks.hpp: traced_stored_axes). Before start().
  void store_axes(std::vector<char> axes) { stored_axes_ = std::move(axes); }

  /// Traced ghosts of v (lazy bounds of a constant terminal only): v's face
  /// layers and a copy of these bounds, which keeps `fields` (what its tube
  /// views point into, also held by `keep`) alive.
  template <class T>
  EdgeGhosts traced_ghosts_of(const Grid& g, const T* v,
                              std::vector<std::shared_ptr<const std::vector<double>>> fields,
                              std::vector<std::shared_ptr<const void>> keep) const;

  /// c_1..c_3 and c_0 of face nodes [face, face + count) of end `end` of
  /// axis k into out (4 count doubles: c_1 first), stored or computed.
  void ceilings_into(int k, int end, std::size_t face, std::size_t count, double* out) const;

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
  bool stored(int k) const {
    return trace_ && static_cast<std::size_t>(k) < stored_axes_.size() && stored_axes_[static_cast<std::size_t>(k)];
  }
  /// Lazy: c_1..c_3 and c_0 of face nodes [face, face + count) of one end
  /// of axis k, computed from r_, q_ and l_ as start() would have stored them.
  void compute_ceilings(int k, int end, std::size_t face, std::size_t count, double* out) const;
  /// compute_ceilings where r or q is a fold of sub fields (its values
  /// folded part by part); i: the range's first face multi-index, ext: the face's extents.
  void folded_ceilings(int k, std::size_t ie, std::size_t ix, const std::array<std::size_t, kMaxDims>& i,
                       const std::array<std::size_t, kMaxDims>& ext, std::size_t count, const double lk[3],
                       double* out) const;
  /// compute_ceilings under a terminal with traced ghosts (trace_).
  void traced_ceilings(int k, std::size_t ie, std::size_t ix, std::size_t face, std::size_t count,
                       double* out) const;
  /// The ceilings of a run of face nodes, stored or (lazy) computed into scratch.
  EdgeCeiling ceiling_at(int k, int end, std::size_t face, std::size_t count, std::vector<double>& scratch,
                         std::size_t slot) const;
  bool tubes_change_ = false, lazy_ = false;
  std::vector<char> edge_;             // per axis: non-periodic (has faces)
  std::vector<std::size_t> n_, s_;     // per axis: extent and stride (lazy)
  TubeView r_, q_;                     // lazy: the fixed tubes
  double l_ = 0.0;                     // lazy: the constant terminal
  std::shared_ptr<const EdgeGhosts> trace_;  // lazy: the terminal's traced ghosts (l_ then unused)
  std::vector<std::shared_ptr<const void>> keep_;  // a copy's: what r_ and q_ point into
  std::vector<char> stored_axes_;                  // store_axes()
  std::vector<Face> lo_, hi_;  // per axis; empty on periodic axes and when lazy
};

}  // namespace hjc::rt
