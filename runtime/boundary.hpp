#pragma once
// Ghost layers of width kGhostWidth (3) beyond each end of an axis:
//   extrapolate: v[-k] = v[0] + k min(v[0] - v[1], 0),
//                v[n-1+k] = v[n-1] + k min(v[n-1] - v[n-2], 0)
//     linear extrapolation where V falls toward the edge, constant where it
//     rises: a ghost is never above the edge value. Plain linear
//     extrapolation makes D- = D+ at the edge node (no Lax-Friedrichs
//     dissipation there), and where V peaks at the edge the maximizer's
//     growth fed itself (a 2-D reach value grew to 11x its target's maximum;
//     runtime/README.md). Lower ghosts can only lower the result of a
//     monotone scheme, so the clamp errs on the side of V too low, i.e. of
//     not claiming satisfiability.
//   periodic:    v[-k] = v[n-k],                  v[n-1+k] = v[k-1]
// (a periodic axis stores no duplicate node at hi, so this is plain wrap-around).

#include "runtime/derivatives/stencil.hpp"
#include "runtime/grid.hpp"

#include <cstddef>

namespace hjc::rt {

/// The ghost value k cells beyond an edge whose value is `edge` and whose
/// inner neighbour is `next` (the rule above).
inline double extrapolated_ghost(double edge, double next, double k) {
  const double slope = edge - next;
  return edge + k * (slope < 0.0 ? slope : 0.0);
}

/// Copies the n values src[0], src[stride], ... into line[3 .. n+3) and fills
/// line[0..3) and line[n+3 .. n+6) with ghosts. line has n + 6 entries.
void fill_ghosted_line(const double* src, std::size_t n, std::size_t stride, AxisBoundary b, double* line);

/// The same for a block of a field along an inner axis: `outer` chunks, chunk
/// o holding n x inner values at src + o n inner (n nodes of the axis, each a
/// run of `inner` contiguous values), are copied to dst + o (n + 6) inner + 3 inner
/// with 3 ghost runs before and after each chunk. dst has outer (n + 6) inner
/// entries; a kernel then reads the axis at stride `inner` as one long row.
void fill_padded_axis(const double* src, std::size_t outer, std::size_t n, std::size_t inner, AxisBoundary b,
                      double* dst);

/// The seven stencil rows around index i (0 <= i < n) along an axis of n
/// nodes and stride `stride`, rows of `len` values starting at `row0` (the
/// row of index i). Rows outside [0, n) are wrap-around pointers (periodic) or
/// extrapolated into `scratch` (6 * len values; only used near the ends).
StencilRows stencil_rows_along(const double* row0, std::size_t i, std::size_t n, std::size_t stride,
                               std::size_t len, AxisBoundary b, double* scratch);

}  // namespace hjc::rt
