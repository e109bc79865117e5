#pragma once
// Lax-Friedrichs numerical Hamiltonian for the BACKWARD equation.
//
// The runtime integrates v_t + H(x, t, grad v) = 0 backward from t1, i.e.
// v_s = H(grad v) in s = t1 - t. Written as v_s + (-H) = 0, the monotone
// Lax-Friedrichs flux of -H gives
//   v_s = Hhat(p-, p+) = H((p- + p+) / 2) + sum_i alpha_i (p+_i - p-_i) / 2,
// alpha_i >= max |dH/dp_i|. (p+ - p-) / 2 ~ (dx / 2) v_xx: the sign makes the
// term a diffusion in s, which is what monotonicity needs. Never flipped per
// problem; tests/runtime pin it with expanding and shrinking disks.

#include <cstddef>

namespace hjc::rt {

/// hhat[j] += alpha * (right[j] - left[j]) / 2  (global LF: one alpha per axis).
inline void lax_friedrichs_add_global(double* __restrict hhat, double alpha, const double* __restrict left,
                                      const double* __restrict right, std::size_t n) {
  const double a = 0.5 * alpha;
  for (std::size_t j = 0; j < n; ++j) hhat[j] += a * (right[j] - left[j]);
}

/// hhat[j] += alpha[j] * (right[j] - left[j]) / 2  (local LF: alpha per node).
inline void lax_friedrichs_add_local(double* __restrict hhat, const double* __restrict alpha,
                                     const double* __restrict left, const double* __restrict right, std::size_t n) {
  for (std::size_t j = 0; j < n; ++j) hhat[j] += 0.5 * alpha[j] * (right[j] - left[j]);
}

/// p[j] = (left[j] + right[j]) / 2: the costate at which H is evaluated.
inline void central_costate(double* __restrict p, const double* __restrict left, const double* __restrict right,
                            std::size_t n) {
  for (std::size_t j = 0; j < n; ++j) p[j] = 0.5 * (left[j] + right[j]);
}

}  // namespace hjc::rt
