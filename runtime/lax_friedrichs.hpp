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

// T: double or float (the solver's precision).

#include <cstddef>

namespace hjc::rt {

/// hhat[j] += alpha * (right[j] - left[j]) / 2  (global LF: one alpha per axis).
template <class T>
inline void lax_friedrichs_add_global(T* __restrict hhat, double alpha, const T* __restrict left,
                                      const T* __restrict right, std::size_t n) {
  const T a = static_cast<T>(0.5 * alpha);
  for (std::size_t j = 0; j < n; ++j) hhat[j] += a * (right[j] - left[j]);
}

/// hhat[j] += alpha[j] * (right[j] - left[j]) / 2  (local LF: alpha per node).
template <class T>
inline void lax_friedrichs_add_local(T* __restrict hhat, const T* __restrict alpha, const T* __restrict left,
                                     const T* __restrict right, std::size_t n) {
  for (std::size_t j = 0; j < n; ++j) hhat[j] += T(0.5) * alpha[j] * (right[j] - left[j]);
}

/// p[j] = (left[j] + right[j]) / 2: the costate at which H is evaluated.
template <class T>
inline void central_costate(T* __restrict p, const T* __restrict left, const T* __restrict right, std::size_t n) {
  for (std::size_t j = 0; j < n; ++j) p[j] = T(0.5) * (left[j] + right[j]);
}

}  // namespace hjc::rt
