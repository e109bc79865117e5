#pragma once
// Ghost layers of width kGhostWidth (3) beyond each end of an axis.
//
//   extrapolate: v[-k] = min(v[0] + k (v[0] - v[1]), max(v[0] + a_k, c_k)),
//     alike at the upper end: linear extrapolation of V, capped by what the
//     stage's sources allow beyond that edge node. c_k is the largest value
//     the stage could claim k cells out, min(Q, max(R, L)) of the target r,
//     the constraint q and the terminal function l each extrapolated
//     linearly from the edge (edge_bounds.hpp), and a_k = max(c_k - c_0, 0)
//     its rise from the edge. The cap lets V rise beyond the edge as fast
//     as the claimable value does (a target that grows outward: V = x + 1
//     for `F[0,2] x` keeps its slope), or up to it (an avoid value below its
//     constraint q, e.g. an evader flying away). Where V falls toward the
//     edge this is plain linear extrapolation. A rise that nothing backs is
//     what made V grow by itself at an edge: with linear ghosts the edge
//     node gets no Lax-Friedrichs dissipation, outgrew its neighbour, and
//     the ghosts then fed the ramp; there the ghost is held at the edge
//     value. The ingredients are extrapolated one by one because their
//     min/max can have a kink at the edge node (q rising, r falling) that a
//     linear extrapolation of the min would miss. runtime/README.md, "Grid
//     edges", has the measurements that chose this rule.
//   periodic:    v[-k] = v[n-k],                  v[n-1+k] = v[k-1]
// (a periodic axis stores no duplicate node at hi, so this is plain wrap-around).

#include "runtime/derivatives/stencil.hpp"
#include "runtime/grid.hpp"

#include <cstddef>

namespace hjc::rt {

/// The ghost value k cells beyond an edge whose value is `edge` and whose
/// inner neighbour is `next`, under the claimable value c_k k cells out and
/// its rise a_k >= 0 from the edge (the rule above; c_k = +inf: plain linear
/// extrapolation; c_k = -inf, a_k = 0: never above the edge value).
inline double extrapolated_ghost(double edge, double next, double c_k, double a_k, double k) {
  const double lin = edge + k * (edge - next);
  const double rise = edge + a_k;
  const double cap = rise > c_k ? rise : c_k;
  return lin < cap ? lin : cap;  // a NaN lin (inf - inf) gives the cap
}

/// The claimable values c_1, c_2, c_3 beyond one end and c_0 at the edge
/// node itself (a_k = max(c_k - c_0, 0), NaN counting as 0), per node of the
/// run being extended (layout at each function); null: no cap (plain linear
/// extrapolation).
struct EdgeCeiling {
  const double* cap[3] = {nullptr, nullptr, nullptr};
  const double* base = nullptr;
};

/// a_k from c_k and c_0 (the rule above).
inline double ceiling_rise(double c_k, double c_0) {
  const double a = c_k - c_0;
  return a > 0.0 ? a : 0.0;  // NaN (inf - inf) -> 0
}

/// The ceilings of both ends of one axis.
struct EdgeRise {
  EdgeCeiling lo, hi;
};

/// Copies the n values src[0], src[stride], ... into line[3 .. n+3) and fills
/// line[0..3) and line[n+3 .. n+6) with ghosts (rise: one value per end).
/// line has n + 6 entries.
/// (Each function here exists for T = double and T = float: V's values in
/// the solver's precision; the ghost rule itself is evaluated in double and
/// rounded to T.)
template <class T>
void fill_ghosted_line(const T* src, std::size_t n, std::size_t stride, AxisBoundary b, T* line, EdgeRise rise = {});

/// The same for a block of a field along an inner axis: `outer` chunks, chunk
/// o holding n x inner values at src + o n inner (n nodes of the axis, each a
/// run of `inner` contiguous values), are copied to dst + o (n + 6) inner + 3 inner
/// with 3 ghost runs before and after each chunk. dst has outer (n + 6) inner
/// entries; a kernel then reads the axis at stride `inner` as one long row.
/// rise.lo / rise.hi hold outer x inner values (chunk o, position j at o inner + j).
template <class T>
void fill_padded_axis(const T* src, std::size_t outer, std::size_t n, std::size_t inner, AxisBoundary b, T* dst,
                      EdgeRise rise = {});

/// The seven stencil rows around index i (0 <= i < n) along an axis of n
/// nodes and stride `stride`, rows of `len` values starting at `row0` (the
/// row of index i). Rows outside [0, n) are wrap-around pointers (periodic) or
/// extrapolated into `scratch` (6 * len values; only used near the ends).
/// rise.lo / rise.hi hold len values, one per position of the row.
template <class T>
StencilRowsT<T> stencil_rows_along(const T* row0, std::size_t i, std::size_t n, std::size_t stride, std::size_t len,
                                   AxisBoundary b, T* scratch, EdgeRise rise = {});

/// The same, for a driver that walks the axis and keeps `scratch` from one
/// index to the next: the ghost rows of an end are made all three at once
/// (scratch rows 0..2 below, 3..5 above) unless `lo_kept` / `hi_kept` say
/// scratch already holds them for this row's run, and are then read from
/// there. Bitwise the same rows as stencil_rows_along.
template <class T>
StencilRowsT<T> stencil_rows_along_kept(const T* row0, std::size_t i, std::size_t n, std::size_t stride,
                                        std::size_t len, AxisBoundary b, T* scratch, EdgeRise rise, bool lo_kept,
                                        bool hi_kept);

}  // namespace hjc::rt
