// The derivative kernels. Each loop body is plain indexing over restrict
// pointers (no lambdas, no calls that GCC cannot inline) so that it
// vectorizes along the row with -fno-math-errno.

#include "runtime/derivatives/eno2.hpp"
#include "runtime/derivatives/eno3.hpp"
#include "runtime/derivatives/upwind1.hpp"
#include "runtime/derivatives/weno5.hpp"

#include <algorithm>
#include <cmath>

namespace hjc::rt {

void upwind1_row(const StencilRows& s, std::size_t n, double inv_dx, double* __restrict left,
                 double* __restrict right) {
  const double* __restrict a = s.row[2];
  const double* __restrict b = s.row[3];
  const double* __restrict c = s.row[4];
  for (std::size_t j = 0; j < n; ++j) {
    left[j] = (b[j] - a[j]) * inv_dx;
    right[j] = (c[j] - b[j]) * inv_dx;
  }
}

void eno2_row(const StencilRows& s, std::size_t n, double inv_dx, double* __restrict left,
              double* __restrict right) {
  const double* __restrict pm2 = s.row[1];
  const double* __restrict pm1 = s.row[2];
  const double* __restrict p0 = s.row[3];
  const double* __restrict pp1 = s.row[4];
  const double* __restrict pp2 = s.row[5];
  for (std::size_t j = 0; j < n; ++j) {
    const double dm = pm2[j] - 2.0 * pm1[j] + p0[j];  // D2_{i-1}
    const double d0 = pm1[j] - 2.0 * p0[j] + pp1[j];  // D2_i
    const double dp = p0[j] - 2.0 * pp1[j] + pp2[j];  // D2_{i+1}
    const double cl = std::fabs(dm) <= std::fabs(d0) ? dm : d0;
    const double cr = std::fabs(d0) <= std::fabs(dp) ? d0 : dp;
    left[j] = (p0[j] - pm1[j] + 0.5 * cl) * inv_dx;
    right[j] = (pp1[j] - p0[j] - 0.5 * cr) * inv_dx;
  }
}

void eno3_row(const StencilRows& s, std::size_t n, double inv_dx, double* __restrict left,
              double* __restrict right) {
  const double* __restrict pm3 = s.row[0];
  const double* __restrict pm2 = s.row[1];
  const double* __restrict pm1 = s.row[2];
  const double* __restrict p0 = s.row[3];
  const double* __restrict pp1 = s.row[4];
  const double* __restrict pp2 = s.row[5];
  const double* __restrict pp3 = s.row[6];
  constexpr double third = 1.0 / 3.0, sixth = 1.0 / 6.0;
  for (std::size_t j = 0; j < n; ++j) {
    // undivided second differences D2 at i-2..i+2
    const double e2m = pm3[j] - 2.0 * pm2[j] + pm1[j];
    const double e1m = pm2[j] - 2.0 * pm1[j] + p0[j];
    const double e0 = pm1[j] - 2.0 * p0[j] + pp1[j];
    const double e1p = p0[j] - 2.0 * pp1[j] + pp2[j];
    const double e2p = pp1[j] - 2.0 * pp2[j] + pp3[j];
    // undivided third differences at i-3/2, i-1/2, i+1/2, i+3/2
    const double t3m = e1m - e2m;
    const double t1m = e0 - e1m;
    const double t1p = e1p - e0;
    const double t3p = e2p - e1p;
    // left: k = i-1
    const bool lk = std::fabs(e1m) <= std::fabs(e0);  // chose D2_{i-1}: k* = i-2
    const double lc2 = lk ? e1m : e0;
    const double la = lk ? t3m : t1m;
    const double lb = lk ? t1m : t1p;
    const double lc3 = std::fabs(la) <= std::fabs(lb) ? la : lb;
    const double lf = lk ? third : -sixth;
    left[j] = (p0[j] - pm1[j] + 0.5 * lc2 + lf * lc3) * inv_dx;
    // right: k = i
    const bool rk = std::fabs(e0) <= std::fabs(e1p);  // chose D2_i: k* = i-1
    const double rc2 = rk ? e0 : e1p;
    const double ra = rk ? t1m : t1p;
    const double rb = rk ? t1p : t3p;
    const double rc3 = std::fabs(ra) <= std::fabs(rb) ? ra : rb;
    const double rf = rk ? -sixth : third;
    right[j] = (pp1[j] - p0[j] - 0.5 * rc2 + rf * rc3) * inv_dx;
  }
}

namespace {

// WENO5 of undivided differences v1..v5 (v = dx * the divided ones), with
// the smoothness indicators scaled by 12 (13 a^2 + 3 b^2) and eps scaled
// alike, so that the weights equal the textbook ones (weno5.hpp) up to
// rounding; returns 6 dx times the derivative. m = max v_k^2, floor = the
// scaled floor 12 * 1e-99 * dx^2.
inline double weno5_undivided(double v1, double v2, double v3, double v4, double v5, double m, double floor) {
  const double phi1 = 2.0 * v1 - 7.0 * v2 + 11.0 * v3;
  const double phi2 = -v2 + 5.0 * v3 + 2.0 * v4;
  const double phi3 = 2.0 * v3 + 5.0 * v4 - v5;
  const double a1 = v1 - 2.0 * v2 + v3, b1 = v1 - 4.0 * v2 + 3.0 * v3;
  const double a2 = v2 - 2.0 * v3 + v4, b2 = v2 - v4;
  const double a3 = v3 - 2.0 * v4 + v5, b3 = 3.0 * v3 - 4.0 * v4 + v5;
  const double eps = (12.0 * kWenoEpsilon) * m + floor;
  const double q1 = 13.0 * a1 * a1 + 3.0 * b1 * b1 + eps;
  const double q2 = 13.0 * a2 * a2 + 3.0 * b2 * b2 + eps;
  const double q3 = 13.0 * a3 * a3 + 3.0 * b3 * b3 + eps;
  const double al1 = 0.1 / (q1 * q1);
  const double al2 = 0.6 / (q2 * q2);
  const double al3 = 0.3 / (q3 * q3);
  return (al1 * phi1 + al2 * phi2 + al3 * phi3) / (al1 + al2 + al3);
}

// The two halves of weno5_undivided for the kernels that share smoothness
// weights between the sides of neighbouring nodes: the inverse squared
// (scaled) smoothness indicators 1 / (S_k + eps)^2 of the left-biased
// stencil of undivided differences v1..v5, and the weighted combination of
// the three candidate stencils given those inverses (the textbook weights
// 0.1, 0.6, 0.3). Same operations, in the same order, as weno5_undivided.
[[gnu::always_inline]] inline void weno5_inverse_betas(double v1, double v2, double v3, double v4, double v5,
                                                       double floor, double& b1, double& b2, double& b3) {
  const double mx = std::max(std::max(std::max(v1 * v1, v2 * v2), std::max(v3 * v3, v4 * v4)), v5 * v5);
  const double eps = (12.0 * kWenoEpsilon) * mx + floor;
  const double a1 = v1 - 2.0 * v2 + v3, c1 = v1 - 4.0 * v2 + 3.0 * v3;
  const double a2 = v2 - 2.0 * v3 + v4, c2 = v2 - v4;
  const double a3 = v3 - 2.0 * v4 + v5, c3 = 3.0 * v3 - 4.0 * v4 + v5;
  const double q1 = 13.0 * a1 * a1 + 3.0 * c1 * c1 + eps;
  const double q2 = 13.0 * a2 * a2 + 3.0 * c2 * c2 + eps;
  const double q3 = 13.0 * a3 * a3 + 3.0 * c3 * c3 + eps;
  b1 = 1.0 / (q1 * q1);
  b2 = 1.0 / (q2 * q2);
  b3 = 1.0 / (q3 * q3);
}

[[gnu::always_inline]] inline double weno5_combine(double v1, double v2, double v3, double v4, double v5,
                                                   double ib1, double ib2, double ib3) {
  const double phi1 = 2.0 * v1 - 7.0 * v2 + 11.0 * v3;
  const double phi2 = -v2 + 5.0 * v3 + 2.0 * v4;
  const double phi3 = 2.0 * v3 + 5.0 * v4 - v5;
  const double w1 = 0.1 * ib1, w2 = 0.6 * ib2, w3 = 0.3 * ib3;
  return (w1 * phi1 + w2 * phi2 + w3 * phi3) / (w1 + w2 + w3);
}

}  // namespace

void weno5_row(const StencilRows& s, std::size_t n, double inv_dx, double* __restrict left,
               double* __restrict right) {
  const double* __restrict r0 = s.row[0];
  const double* __restrict r1 = s.row[1];
  const double* __restrict r2 = s.row[2];
  const double* __restrict r3 = s.row[3];
  const double* __restrict r4 = s.row[4];
  const double* __restrict r5 = s.row[5];
  const double* __restrict r6 = s.row[6];
  const double scale = inv_dx / 6.0;
  const double floor = 12.0 * 1e-99 / (inv_dx * inv_dx);
  for (std::size_t j = 0; j < n; ++j) {
    const double d1 = r1[j] - r0[j];
    const double d2 = r2[j] - r1[j];
    const double d3 = r3[j] - r2[j];
    const double d4 = r4[j] - r3[j];
    const double d5 = r5[j] - r4[j];
    const double d6 = r6[j] - r5[j];
    const double mid = std::max(std::max(d2 * d2, d3 * d3), std::max(d4 * d4, d5 * d5));
    const double ml = std::max(mid, d1 * d1);
    const double mr = std::max(mid, d6 * d6);
    left[j] = scale * weno5_undivided(d1, d2, d3, d4, d5, ml, floor);
    right[j] = scale * weno5_undivided(d6, d5, d4, d3, d2, mr, floor);
  }
}

void weno5_left_betas(const StencilRows& s, int first, std::size_t n, double inv_dx, double* __restrict b1,
                      double* __restrict b2, double* __restrict b3) {
  const double* __restrict r0 = s.row[first];
  const double* __restrict r1 = s.row[first + 1];
  const double* __restrict r2 = s.row[first + 2];
  const double* __restrict r3 = s.row[first + 3];
  const double* __restrict r4 = s.row[first + 4];
  const double* __restrict r5 = s.row[first + 5];
  const double floor = 12.0 * 1e-99 / (inv_dx * inv_dx);
  for (std::size_t q = 0; q < n; ++q) {
    weno5_inverse_betas(r1[q] - r0[q], r2[q] - r1[q], r3[q] - r2[q], r4[q] - r3[q], r5[q] - r4[q], floor, b1[q],
                        b2[q], b3[q]);
  }
}

void weno5_from_betas(const StencilRows& s, std::size_t n, double inv_dx, const double* const* bc,
                      const double* const* bn, double* __restrict left, double* __restrict right) {
  const double* __restrict x0 = s.row[0];
  const double* __restrict x1 = s.row[1];
  const double* __restrict x2 = s.row[2];
  const double* __restrict x3 = s.row[3];
  const double* __restrict x4 = s.row[4];
  const double* __restrict x5 = s.row[5];
  const double* __restrict x6 = s.row[6];
  const double* __restrict g1 = bc[0];
  const double* __restrict g2 = bc[1];
  const double* __restrict g3 = bc[2];
  const double* __restrict h1 = bn[0];
  const double* __restrict h2 = bn[1];
  const double* __restrict h3 = bn[2];
  const double scale = inv_dx / 6.0;
  for (std::size_t j = 0; j < n; ++j) {
    const double d1 = x1[j] - x0[j];
    const double d2 = x2[j] - x1[j];
    const double d3 = x3[j] - x2[j];
    const double d4 = x4[j] - x3[j];
    const double d5 = x5[j] - x4[j];
    const double d6 = x6[j] - x5[j];
    left[j] = scale * weno5_combine(d1, d2, d3, d4, d5, g1[j], g2[j], g3[j]);
    right[j] = scale * weno5_combine(d6, d5, d4, d3, d2, h3[j], h2[j], h1[j]);
  }
}

void weno5_strided(const double* c, std::size_t outer, std::size_t chunk, std::size_t pchunk, std::size_t stride,
                   double inv_dx, double* __restrict left, double* __restrict right, double* __restrict work) {
  const std::size_t n = (outer - 1) * pchunk + chunk;  // positions from the first to the last output
  const std::size_t m = n + stride;                    // positions whose left-side weights are needed
  double* __restrict b1 = work;
  double* __restrict b2 = work + m;
  double* __restrict b3 = work + 2 * m;
  const double floor = 12.0 * 1e-99 / (inv_dx * inv_dx);
  const double* __restrict r0 = c - 3 * stride;
  const double* __restrict r1 = c - 2 * stride;
  const double* __restrict r2 = c - stride;
  const double* __restrict r3 = c;
  const double* __restrict r4 = c + stride;
  const double* __restrict r5 = c + 2 * stride;
  // pass 1: beta_k = 1 / (S_k + eps)^2 of the left-biased stencil at q
  for (std::size_t q = 0; q < m; ++q) {
    weno5_inverse_betas(r1[q] - r0[q], r2[q] - r1[q], r3[q] - r2[q], r4[q] - r3[q], r5[q] - r4[q], floor, b1[q],
                        b2[q], b3[q]);
  }
  // pass 2: D- at q with the betas of q; D+ at q with those of q + stride,
  // mirrored (its stencils are the left stencils of q + stride reversed)
  const double* __restrict r6 = c + 3 * stride;
  const double* __restrict e1 = b1 + stride;
  const double* __restrict e2 = b2 + stride;
  const double* __restrict e3 = b3 + stride;
  const double scale = inv_dx / 6.0;
  for (std::size_t o = 0; o < outer; ++o) {
    // chunk o: positions q0 + j, j < chunk; compact outputs at o * chunk + j
    const std::size_t q0 = o * pchunk;
    const double* __restrict x0 = r0 + q0;
    const double* __restrict x1 = r1 + q0;
    const double* __restrict x2 = r2 + q0;
    const double* __restrict x3 = r3 + q0;
    const double* __restrict x4 = r4 + q0;
    const double* __restrict x5 = r5 + q0;
    const double* __restrict x6 = r6 + q0;
    const double* __restrict g1 = b1 + q0;
    const double* __restrict g2 = b2 + q0;
    const double* __restrict g3 = b3 + q0;
    const double* __restrict h1 = e1 + q0;
    const double* __restrict h2 = e2 + q0;
    const double* __restrict h3 = e3 + q0;
    double* __restrict lo = left + o * chunk;
    double* __restrict ro = right + o * chunk;
    for (std::size_t j = 0; j < chunk; ++j) {
      const double d1 = x1[j] - x0[j];
      const double d2 = x2[j] - x1[j];
      const double d3 = x3[j] - x2[j];
      const double d4 = x4[j] - x3[j];
      const double d5 = x5[j] - x4[j];
      const double d6 = x6[j] - x5[j];
      lo[j] = scale * weno5_combine(d1, d2, d3, d4, d5, g1[j], g2[j], g3[j]);
      ro[j] = scale * weno5_combine(d6, d5, d4, d3, d2, h3[j], h2[j], h1[j]);
    }
  }
}

}  // namespace hjc::rt
