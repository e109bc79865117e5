#pragma once
// Slow literal transcriptions of the formulas the optimized kernels
// implement, for the "kernel vs. literal twin" tests. Written from the
// textbook (Osher-Fedkiw, "Level Set Methods", ch. 3) with divided
// differences, one node at a time, no vectorization concerns.

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace hjc::test {

/// phi(k) for any integer k (ghosts included): the caller's extension.
using Line = std::function<double(long)>;

/// The ghost k >= 1 cells beyond an edge (boundary.hpp's rule, read off its
/// comment): V extended linearly from the edge value and its inner
/// neighbour, but never above the larger of the edge value raised by a_k
/// (the claimable value's rise k cells out) and that claimable value c_k.
/// No ceiling: c_k = +inf.
inline double ghost_literal(double edge, double next, double c_k, double a_k, long k) {
  const double linear = edge + static_cast<double>(k) * (edge - next);
  return std::min(linear, std::max(edge + a_k, c_k));
}

/// a_k = max(c_k - c_0, 0), with 0 where the difference is undefined (inf - inf).
inline double rise_literal(double c_k, double c_0) {
  const double a = c_k - c_0;
  return std::isnan(a) || a < 0.0 ? 0.0 : a;
}

/// ENO of order 1, 2 or 3 (O-F 3.3): D- (left) or D+ (right) at node i.
inline double eno_literal(const Line& phi, long i, double dx, int order, bool left) {
  auto D1 = [&](long j) { return (phi(j + 1) - phi(j)) / dx; };            // D1 at j+1/2
  auto D2 = [&](long j) { return (D1(j) - D1(j - 1)) / (2.0 * dx); };      // D2 at j
  auto D3 = [&](long j) { return (D2(j + 1) - D2(j)) / (3.0 * dx); };      // D3 at j+1/2
  const long k = left ? i - 1 : i;
  double q = D1(k);
  if (order == 1) return q;
  double c;
  long ks;
  if (std::fabs(D2(k)) <= std::fabs(D2(k + 1))) {
    c = D2(k);
    ks = k - 1;
  } else {
    c = D2(k + 1);
    ks = k;
  }
  q += c * static_cast<double>(2 * (i - k) - 1) * dx;
  if (order == 2) return q;
  const double cs = std::fabs(D3(ks)) <= std::fabs(D3(ks + 1)) ? D3(ks) : D3(ks + 1);
  const double m = static_cast<double>(i - ks);
  q += cs * (3.0 * m * m - 6.0 * m + 2.0) * dx * dx;
  return q;
}

/// WENO5 (O-F 3.4, Jiang-Shu weights, eps = 1e-6 max v_k^2 + 1e-99).
inline double weno5_literal(const Line& phi, long i, double dx, bool left) {
  double v[6];
  if (left) {
    for (int k = 1; k <= 5; ++k) v[k] = (phi(i - 3 + k) - phi(i - 4 + k)) / dx;  // D- phi at i-2..i+2
  } else {
    for (int k = 1; k <= 5; ++k) v[k] = (phi(i + 4 - k) - phi(i + 3 - k)) / dx;  // D+ phi at i+2..i-2
  }
  const double p1 = v[1] / 3 - 7 * v[2] / 6 + 11 * v[3] / 6;
  const double p2 = -v[2] / 6 + 5 * v[3] / 6 + v[4] / 3;
  const double p3 = v[3] / 3 + 5 * v[4] / 6 - v[5] / 6;
  const double S1 = 13.0 / 12 * std::pow(v[1] - 2 * v[2] + v[3], 2) + 0.25 * std::pow(v[1] - 4 * v[2] + 3 * v[3], 2);
  const double S2 = 13.0 / 12 * std::pow(v[2] - 2 * v[3] + v[4], 2) + 0.25 * std::pow(v[2] - v[4], 2);
  const double S3 = 13.0 / 12 * std::pow(v[3] - 2 * v[4] + v[5], 2) + 0.25 * std::pow(3 * v[3] - 4 * v[4] + v[5], 2);
  double mx = 0;
  for (int k = 1; k <= 5; ++k) mx = std::max(mx, v[k] * v[k]);
  const double eps = 1e-6 * mx + 1e-99;
  const double a1 = 0.1 / std::pow(S1 + eps, 2);
  const double a2 = 0.6 / std::pow(S2 + eps, 2);
  const double a3 = 0.3 / std::pow(S3 + eps, 2);
  const double s = a1 + a2 + a3;
  return a1 / s * p1 + a2 / s * p2 + a3 / s * p3;
}

/// The scheme by name: 0 upwind1, 1 eno2, 2 eno3, 3 weno5.
inline double derivative_literal(int scheme, const Line& phi, long i, double dx, bool left) {
  if (scheme == 3) return weno5_literal(phi, i, dx, left);
  return eno_literal(phi, i, dx, scheme + 1, left);
}

}  // namespace hjc::test
