#pragma once
// Fifth-order WENO (Jiang-Shu weights; Osher-Fedkiw, "Level Set Methods",
// sec. 3.4). With the one-sided differences d_k = (v_{i-3+k} - v_{i-4+k}) / dx,
// k = 1..6:
//   D- v_i = weno(d1, d2, d3, d4, d5),   D+ v_i = weno(d6, d5, d4, d3, d2),
//   weno(v1..v5) = w1 (v1/3 - 7 v2/6 + 11 v3/6) + w2 (-v2/6 + 5 v3/6 + v4/3)
//                + w3 (v3/3 + 5 v4/6 - v5/6),
//   S1 = 13/12 (v1 - 2v2 + v3)^2 + 1/4 (v1 - 4v2 + 3v3)^2
//   S2 = 13/12 (v2 - 2v3 + v4)^2 + 1/4 (v2 - v4)^2
//   S3 = 13/12 (v3 - 2v4 + v5)^2 + 1/4 (3v3 - 4v4 + v5)^2
//   a_k = (0.1, 0.6, 0.3)_k / (S_k + eps)^2,  w_k = a_k / (a1 + a2 + a3),
//   eps = 1e-6 max(v1^2, ..., v5^2) + 1e-99  (ToolboxLS "maxOverNeighbor").
// The kernel works on undivided differences with S and eps scaled by
// 12 dx^2 (13 a^2 + 3 b^2): the same weights up to rounding, fewer products.

#include "runtime/derivatives/stencil.hpp"

#include <type_traits>

namespace hjc::rt {

inline constexpr double kWenoEpsilon = 1e-6;

/// weno5_strided with run buffers: chunks shorter than this along the
/// unit-stride axis are computed in one run. With 21 nodes (the 4-D specs'
/// short axes) a chunk is one float vector and a remainder, and the run is
/// 2-5% faster on the robots benchmark in float; with 50 (Air3D's psi) the
/// 12% of ghost positions the run also computes made it 5-8% slower.
inline constexpr std::size_t kWenoShortChunk = 32;

/// The floor added to the scaled smoothness indicators (with eps above) so
/// that a flat stencil divides by no zero: 12 * 1e-99 dx^2 in double. In
/// float that underflows, and 1 / (S + eps)^2 must stay a normal float, so
/// the floor is 1e-18 in V units: it matters only where every undivided
/// difference is below about 3e-7, under a float's resolution of V, where
/// the weights become the linear ones.
template <class T>
inline T weno5_floor(double inv_dx) {
  if constexpr (std::is_same_v<T, float>) {
    return 1e-18f;
  } else {
    return 12.0 * 1e-99 / (inv_dx * inv_dx);
  }
}

template <class T>
void weno5_row(const StencilRowsT<T>& s, std::size_t n, std::type_identity_t<T> inv_dx, T* left, T* right);

/// The two halves of weno5_row for a driver that walks an axis row by row
/// and keeps the weights of one row for the next (D+ at row i uses the
/// left-biased weights of row i + 1, mirrored):
/// weno5_left_betas: beta_k = 1 / (S_k + eps)^2 (scaled as in the kernel) of
/// the left-biased stencils of the row whose offsets -3..+2 are
/// s.row[first .. first + 5] (first = 0: row i; first = 1: row i + 1).
template <class T>
void weno5_left_betas(const StencilRowsT<T>& s, int first, std::size_t n, std::type_identity_t<T> inv_dx, T* b1,
                      T* b2, T* b3);
/// D-, D+ at row i from its 7 rows, its betas bc[0..2] and those of row i + 1, bn[0..2].
template <class T>
void weno5_from_betas(const StencilRowsT<T>& s, std::size_t n, std::type_identity_t<T> inv_dx, const T* const* bc,
                      const T* const* bn, T* left, T* right);

/// The same along an axis sampled at `stride` in one padded buffer (the
/// layout of fill_padded_axis): `outer` chunks of `chunk` output positions,
/// chunk o starting at c + o * pchunk; c[q + k stride] is the neighbour k of
/// position q (valid for k in -3..3). Outputs are compact: chunk o's
/// derivatives go to left/right + o * chunk. D+ at q uses the left-biased
/// stencils of q + stride mirrored, so the smoothness indicators and their
/// weights are computed once per position instead of twice.
/// `work`: 3 ((outer - 1) pchunk + chunk + stride) values. With run_left
/// and run_right (n = (outer - 1) pchunk + chunk values each), short chunks
/// along the unit-stride axis (stride 1, chunk < kWenoShortChunk) are
/// computed as one run over the whole buffer, ghosts between the chunks
/// included, and then compacted: bitwise the same, at full vector width.
/// Central = true: `left` and `right` get the form the solver's block loop
/// reads instead, the costate (D- + D+) / 2 and the jump D+ - D- (as
/// sides_to_central makes them from the stored sides, bitwise), formed in
/// the short chunks' compaction where there is one.
template <class T, bool Central = false>
void weno5_strided(const T* c, std::size_t outer, std::size_t chunk, std::size_t pchunk, std::size_t stride,
                   std::type_identity_t<T> inv_dx, T* left, T* right, T* work, T* run_left = nullptr,
                   T* run_right = nullptr);

}  // namespace hjc::rt
