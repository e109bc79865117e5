// The derivative kernels, for T = double and T = float (instantiated at the
// end). Each loop body is plain indexing over restrict pointers (no
// lambdas, no calls that GCC cannot inline) so that it vectorizes along the
// row with -fno-math-errno; constants are T(...) so that a float loop stays
// float.

#include "runtime/derivatives/eno2.hpp"
#include "runtime/derivatives/eno3.hpp"
#include "runtime/derivatives/upwind1.hpp"
#include "runtime/derivatives/weno5.hpp"

#include <algorithm>
#include <cmath>

namespace hjc::rt {

template <class T>
void upwind1_row(const StencilRowsT<T>& s, std::size_t n, std::type_identity_t<T> inv_dx, T* __restrict left,
                 T* __restrict right) {
  const T* __restrict a = s.row[2];
  const T* __restrict b = s.row[3];
  const T* __restrict c = s.row[4];
  for (std::size_t j = 0; j < n; ++j) {
    left[j] = (b[j] - a[j]) * inv_dx;
    right[j] = (c[j] - b[j]) * inv_dx;
  }
}

template <class T>
void eno2_row(const StencilRowsT<T>& s, std::size_t n, std::type_identity_t<T> inv_dx, T* __restrict left,
              T* __restrict right) {
  const T* __restrict pm2 = s.row[1];
  const T* __restrict pm1 = s.row[2];
  const T* __restrict p0 = s.row[3];
  const T* __restrict pp1 = s.row[4];
  const T* __restrict pp2 = s.row[5];
  for (std::size_t j = 0; j < n; ++j) {
    const T dm = pm2[j] - T(2.0) * pm1[j] + p0[j];  // D2_{i-1}
    const T d0 = pm1[j] - T(2.0) * p0[j] + pp1[j];  // D2_i
    const T dp = p0[j] - T(2.0) * pp1[j] + pp2[j];  // D2_{i+1}
    const T cl = std::fabs(dm) <= std::fabs(d0) ? dm : d0;
    const T cr = std::fabs(d0) <= std::fabs(dp) ? d0 : dp;
    left[j] = (p0[j] - pm1[j] + T(0.5) * cl) * inv_dx;
    right[j] = (pp1[j] - p0[j] - T(0.5) * cr) * inv_dx;
  }
}

template <class T>
void eno3_row(const StencilRowsT<T>& s, std::size_t n, std::type_identity_t<T> inv_dx, T* __restrict left,
              T* __restrict right) {
  const T* __restrict pm3 = s.row[0];
  const T* __restrict pm2 = s.row[1];
  const T* __restrict pm1 = s.row[2];
  const T* __restrict p0 = s.row[3];
  const T* __restrict pp1 = s.row[4];
  const T* __restrict pp2 = s.row[5];
  const T* __restrict pp3 = s.row[6];
  constexpr T third = T(1.0) / T(3.0), sixth = T(1.0) / T(6.0);
  for (std::size_t j = 0; j < n; ++j) {
    // undivided second differences D2 at i-2..i+2
    const T e2m = pm3[j] - T(2.0) * pm2[j] + pm1[j];
    const T e1m = pm2[j] - T(2.0) * pm1[j] + p0[j];
    const T e0 = pm1[j] - T(2.0) * p0[j] + pp1[j];
    const T e1p = p0[j] - T(2.0) * pp1[j] + pp2[j];
    const T e2p = pp1[j] - T(2.0) * pp2[j] + pp3[j];
    // undivided third differences at i-3/2, i-1/2, i+1/2, i+3/2
    const T t3m = e1m - e2m;
    const T t1m = e0 - e1m;
    const T t1p = e1p - e0;
    const T t3p = e2p - e1p;
    // left: k = i-1
    const bool lk = std::fabs(e1m) <= std::fabs(e0);  // chose D2_{i-1}: k* = i-2
    const T lc2 = lk ? e1m : e0;
    const T la = lk ? t3m : t1m;
    const T lb = lk ? t1m : t1p;
    const T lc3 = std::fabs(la) <= std::fabs(lb) ? la : lb;
    const T lf = lk ? third : -sixth;
    left[j] = (p0[j] - pm1[j] + T(0.5) * lc2 + lf * lc3) * inv_dx;
    // right: k = i
    const bool rk = std::fabs(e0) <= std::fabs(e1p);  // chose D2_i: k* = i-1
    const T rc2 = rk ? e0 : e1p;
    const T ra = rk ? t1m : t1p;
    const T rb = rk ? t1p : t3p;
    const T rc3 = std::fabs(ra) <= std::fabs(rb) ? ra : rb;
    const T rf = rk ? -sixth : third;
    right[j] = (pp1[j] - p0[j] - T(0.5) * rc2 + rf * rc3) * inv_dx;
  }
}

namespace {

// WENO5 of undivided differences v1..v5 (v = dx * the divided ones), with
// the smoothness indicators scaled by 12 (13 a^2 + 3 b^2) and eps scaled
// alike, so that the weights equal the textbook ones (weno5.hpp) up to
// rounding; returns 6 dx times the derivative. m = max v_k^2, floor = the
// scaled floor (weno5_floor: 12 * 1e-99 * dx^2 in double).
template <class T>
inline T weno5_undivided(T v1, T v2, T v3, T v4, T v5, T m, T floor) {
  const T phi1 = T(2.0) * v1 - T(7.0) * v2 + T(11.0) * v3;
  const T phi2 = -v2 + T(5.0) * v3 + T(2.0) * v4;
  const T phi3 = T(2.0) * v3 + T(5.0) * v4 - v5;
  const T a1 = v1 - T(2.0) * v2 + v3, b1 = v1 - T(4.0) * v2 + T(3.0) * v3;
  const T a2 = v2 - T(2.0) * v3 + v4, b2 = v2 - v4;
  const T a3 = v3 - T(2.0) * v4 + v5, b3 = T(3.0) * v3 - T(4.0) * v4 + v5;
  const T eps = T(12.0 * kWenoEpsilon) * m + floor;
  const T q1 = T(13.0) * a1 * a1 + T(3.0) * b1 * b1 + eps;
  const T q2 = T(13.0) * a2 * a2 + T(3.0) * b2 * b2 + eps;
  const T q3 = T(13.0) * a3 * a3 + T(3.0) * b3 * b3 + eps;
  const T al1 = T(0.1) / (q1 * q1);
  const T al2 = T(0.6) / (q2 * q2);
  const T al3 = T(0.3) / (q3 * q3);
  return (al1 * phi1 + al2 * phi2 + al3 * phi3) / (al1 + al2 + al3);
}

// The two halves of weno5_undivided for the kernels that share smoothness
// weights between the sides of neighbouring nodes: the inverse squared
// (scaled) smoothness indicators 1 / (S_k + eps)^2 of the left-biased
// stencil of undivided differences v1..v5, and the weighted combination of
// the three candidate stencils given those inverses (the textbook weights
// 0.1, 0.6, 0.3). Same operations, in the same order, as weno5_undivided.
template <class T>
[[gnu::always_inline]] inline void weno5_inverse_betas(T v1, T v2, T v3, T v4, T v5,
                                                       T floor, T& b1, T& b2, T& b3) {
  const T mx = std::max(std::max(std::max(v1 * v1, v2 * v2), std::max(v3 * v3, v4 * v4)), v5 * v5);
  const T eps = T(12.0 * kWenoEpsilon) * mx + floor;
  const T a1 = v1 - T(2.0) * v2 + v3, c1 = v1 - T(4.0) * v2 + T(3.0) * v3;
  const T a2 = v2 - T(2.0) * v3 + v4, c2 = v2 - v4;
  const T a3 = v3 - T(2.0) * v4 + v5, c3 = T(3.0) * v3 - T(4.0) * v4 + v5;
  const T q1 = T(13.0) * a1 * a1 + T(3.0) * c1 * c1 + eps;
  const T q2 = T(13.0) * a2 * a2 + T(3.0) * c2 * c2 + eps;
  const T q3 = T(13.0) * a3 * a3 + T(3.0) * c3 * c3 + eps;
  b1 = T(1.0) / (q1 * q1);
  b2 = T(1.0) / (q2 * q2);
  b3 = T(1.0) / (q3 * q3);
}

template <class T>
[[gnu::always_inline]] inline T weno5_combine(T v1, T v2, T v3, T v4, T v5,
                                                   T ib1, T ib2, T ib3) {
  const T phi1 = T(2.0) * v1 - T(7.0) * v2 + T(11.0) * v3;
  const T phi2 = -v2 + T(5.0) * v3 + T(2.0) * v4;
  const T phi3 = T(2.0) * v3 + T(5.0) * v4 - v5;
  const T w1 = T(0.1) * ib1, w2 = T(0.6) * ib2, w3 = T(0.3) * ib3;
  return (w1 * phi1 + w2 * phi2 + w3 * phi3) / (w1 + w2 + w3);
}

}  // namespace

template <class T>
void weno5_row(const StencilRowsT<T>& s, std::size_t n, std::type_identity_t<T> inv_dx, T* __restrict left,
               T* __restrict right) {
  const T* __restrict r0 = s.row[0];
  const T* __restrict r1 = s.row[1];
  const T* __restrict r2 = s.row[2];
  const T* __restrict r3 = s.row[3];
  const T* __restrict r4 = s.row[4];
  const T* __restrict r5 = s.row[5];
  const T* __restrict r6 = s.row[6];
  const T scale = inv_dx / T(6.0);
  const T floor = weno5_floor<T>(inv_dx);
  for (std::size_t j = 0; j < n; ++j) {
    const T d1 = r1[j] - r0[j];
    const T d2 = r2[j] - r1[j];
    const T d3 = r3[j] - r2[j];
    const T d4 = r4[j] - r3[j];
    const T d5 = r5[j] - r4[j];
    const T d6 = r6[j] - r5[j];
    const T mid = std::max(std::max(d2 * d2, d3 * d3), std::max(d4 * d4, d5 * d5));
    const T ml = std::max(mid, d1 * d1);
    const T mr = std::max(mid, d6 * d6);
    left[j] = scale * weno5_undivided(d1, d2, d3, d4, d5, ml, floor);
    right[j] = scale * weno5_undivided(d6, d5, d4, d3, d2, mr, floor);
  }
}

template <class T>
void weno5_left_betas(const StencilRowsT<T>& s, int first, std::size_t n, std::type_identity_t<T> inv_dx, T* __restrict b1,
                      T* __restrict b2, T* __restrict b3) {
  const T* __restrict r0 = s.row[first];
  const T* __restrict r1 = s.row[first + 1];
  const T* __restrict r2 = s.row[first + 2];
  const T* __restrict r3 = s.row[first + 3];
  const T* __restrict r4 = s.row[first + 4];
  const T* __restrict r5 = s.row[first + 5];
  const T floor = weno5_floor<T>(inv_dx);
  for (std::size_t q = 0; q < n; ++q) {
    weno5_inverse_betas(r1[q] - r0[q], r2[q] - r1[q], r3[q] - r2[q], r4[q] - r3[q], r5[q] - r4[q], floor, b1[q],
                        b2[q], b3[q]);
  }
}

template <class T>
void weno5_from_betas(const StencilRowsT<T>& s, std::size_t n, std::type_identity_t<T> inv_dx, const T* const* bc,
                      const T* const* bn, T* __restrict left, T* __restrict right) {
  const T* __restrict x0 = s.row[0];
  const T* __restrict x1 = s.row[1];
  const T* __restrict x2 = s.row[2];
  const T* __restrict x3 = s.row[3];
  const T* __restrict x4 = s.row[4];
  const T* __restrict x5 = s.row[5];
  const T* __restrict x6 = s.row[6];
  const T* __restrict g1 = bc[0];
  const T* __restrict g2 = bc[1];
  const T* __restrict g3 = bc[2];
  const T* __restrict h1 = bn[0];
  const T* __restrict h2 = bn[1];
  const T* __restrict h3 = bn[2];
  const T scale = inv_dx / T(6.0);
  for (std::size_t j = 0; j < n; ++j) {
    const T d1 = x1[j] - x0[j];
    const T d2 = x2[j] - x1[j];
    const T d3 = x3[j] - x2[j];
    const T d4 = x4[j] - x3[j];
    const T d5 = x5[j] - x4[j];
    const T d6 = x6[j] - x5[j];
    left[j] = scale * weno5_combine(d1, d2, d3, d4, d5, g1[j], g2[j], g3[j]);
    right[j] = scale * weno5_combine(d6, d5, d4, d3, d2, h3[j], h2[j], h1[j]);
  }
}

template <class T, bool Central>
void weno5_strided(const T* c, std::size_t outer, std::size_t chunk, std::size_t pchunk, std::size_t stride,
                   std::type_identity_t<T> inv_dx, T* __restrict left, T* __restrict right, T* __restrict work,
                   T* __restrict run_left, T* __restrict run_right) {
  const std::size_t n = (outer - 1) * pchunk + chunk;  // positions from the first to the last output
  const std::size_t m = n + stride;                    // positions whose left-side weights are needed
  T* __restrict b1 = work;
  T* __restrict b2 = work + m;
  T* __restrict b3 = work + 2 * m;
  const T floor = weno5_floor<T>(inv_dx);
  const T* __restrict r0 = c - 3 * stride;
  const T* __restrict r1 = c - 2 * stride;
  const T* __restrict r2 = c - stride;
  const T* __restrict r3 = c;
  const T* __restrict r4 = c + stride;
  const T* __restrict r5 = c + 2 * stride;
  // pass 1: beta_k = 1 / (S_k + eps)^2 of the left-biased stencil at q
  for (std::size_t q = 0; q < m; ++q) {
    weno5_inverse_betas(r1[q] - r0[q], r2[q] - r1[q], r3[q] - r2[q], r4[q] - r3[q], r5[q] - r4[q], floor, b1[q],
                        b2[q], b3[q]);
  }
  // pass 2: D- at q with the betas of q; D+ at q with those of q + stride,
  // mirrored (its stencils are the left stencils of q + stride reversed)
  const T* __restrict r6 = c + 3 * stride;
  const T* __restrict e1 = b1 + stride;
  const T* __restrict e2 = b2 + stride;
  const T* __restrict e3 = b3 + stride;
  const T scale = inv_dx / T(6.0);
  if (run_left != nullptr && stride == 1 && outer > 1 && chunk < kWenoShortChunk) {
    // short chunks along the unit-stride axis: one long run over every
    // position (the ghosts between chunks included) at full vector width,
    // then the chunks compacted; per position the same arithmetic
    for (std::size_t q = 0; q < n; ++q) {
      const T d1 = r1[q] - r0[q];
      const T d2 = r2[q] - r1[q];
      const T d3 = r3[q] - r2[q];
      const T d4 = r4[q] - r3[q];
      const T d5 = r5[q] - r4[q];
      const T d6 = r6[q] - r5[q];
      run_left[q] = scale * weno5_combine(d1, d2, d3, d4, d5, b1[q], b2[q], b3[q]);
      run_right[q] = scale * weno5_combine(d6, d5, d4, d3, d2, e3[q], e2[q], e1[q]);
    }
    for (std::size_t o = 0; o < outer; ++o) {
      if constexpr (Central) {  // from the stored sides, as sides_to_central
        const T* __restrict rl = run_left + o * pchunk;
        const T* __restrict rr = run_right + o * pchunk;
        T* __restrict lo = left + o * chunk;
        T* __restrict ro = right + o * chunk;
        for (std::size_t j = 0; j < chunk; ++j) {
          const T l = rl[j], r = rr[j];
          lo[j] = T(0.5) * (l + r);
          ro[j] = r - l;
        }
      } else {
        std::copy(run_left + o * pchunk, run_left + o * pchunk + chunk, left + o * chunk);
        std::copy(run_right + o * pchunk, run_right + o * pchunk + chunk, right + o * chunk);
      }
    }
    return;
  }
  for (std::size_t o = 0; o < outer; ++o) {
    // chunk o: positions q0 + j, j < chunk; compact outputs at o * chunk + j
    const std::size_t q0 = o * pchunk;
    const T* __restrict x0 = r0 + q0;
    const T* __restrict x1 = r1 + q0;
    const T* __restrict x2 = r2 + q0;
    const T* __restrict x3 = r3 + q0;
    const T* __restrict x4 = r4 + q0;
    const T* __restrict x5 = r5 + q0;
    const T* __restrict x6 = r6 + q0;
    const T* __restrict g1 = b1 + q0;
    const T* __restrict g2 = b2 + q0;
    const T* __restrict g3 = b3 + q0;
    const T* __restrict h1 = e1 + q0;
    const T* __restrict h2 = e2 + q0;
    const T* __restrict h3 = e3 + q0;
    T* __restrict lo = left + o * chunk;
    T* __restrict ro = right + o * chunk;
    for (std::size_t j = 0; j < chunk; ++j) {
      const T d1 = x1[j] - x0[j];
      const T d2 = x2[j] - x1[j];
      const T d3 = x3[j] - x2[j];
      const T d4 = x4[j] - x3[j];
      const T d5 = x5[j] - x4[j];
      const T d6 = x6[j] - x5[j];
      lo[j] = scale * weno5_combine(d1, d2, d3, d4, d5, g1[j], g2[j], g3[j]);
      ro[j] = scale * weno5_combine(d6, d5, d4, d3, d2, h3[j], h2[j], h1[j]);
    }
  }
  if constexpr (Central) {  // a pass of its own over the stored sides, as sides_to_central
    for (std::size_t j = 0; j < outer * chunk; ++j) {
      const T l = left[j], r = right[j];
      left[j] = T(0.5) * (l + r);
      right[j] = r - l;
    }
  }
}

// The two precisions the solver runs in (SolverSettings::precision).
#define HJC_DERIVATIVE_KERNELS(T)                                                                                \
  template void upwind1_row<T>(const StencilRowsT<T>&, std::size_t, T, T*, T*);                               \
  template void eno2_row<T>(const StencilRowsT<T>&, std::size_t, T, T*, T*);                                  \
  template void eno3_row<T>(const StencilRowsT<T>&, std::size_t, T, T*, T*);                                  \
  template void weno5_row<T>(const StencilRowsT<T>&, std::size_t, T, T*, T*);                                 \
  template void weno5_left_betas<T>(const StencilRowsT<T>&, int, std::size_t, T, T*, T*, T*);                 \
  template void weno5_from_betas<T>(const StencilRowsT<T>&, std::size_t, T, const T* const*, const T* const*, \
                                    T*, T*);                                                                  \
  template void weno5_strided<T, false>(const T*, std::size_t, std::size_t, std::size_t, std::size_t, T, T*, T*,  \
                                        T*, T*, T*);                                                            \
  template void weno5_strided<T, true>(const T*, std::size_t, std::size_t, std::size_t, std::size_t, T, T*, T*,   \
                                       T*, T*, T*);
HJC_DERIVATIVE_KERNELS(double)
HJC_DERIVATIVE_KERNELS(float)
#undef HJC_DERIVATIVE_KERNELS

}  // namespace hjc::rt
