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

/// The form the block loop reads the two one-sided derivatives in: the
/// central costate p = (left + right) / 2, at which H is evaluated, and the
/// jump right - left that the dissipation scales. In place: `right` becomes
/// the jump.
template <class T>
inline void sides_to_central(T* __restrict p, const T* __restrict left, T* __restrict right, std::size_t n) {
  for (std::size_t j = 0; j < n; ++j) {
    const T l = left[j], r = right[j];
    p[j] = T(0.5) * (l + r);
    right[j] = r - l;
  }
}

namespace detail {
template <class T, int K>
inline void lax_friedrichs_add_global_k(T* __restrict hhat, const T* a, const T* const* jump, std::size_t n) {
  for (std::size_t j = 0; j < n; ++j) {
    T h = hhat[j];
    for (int k = 0; k < K; ++k) h += a[k] * jump[k][j];
    hhat[j] = h;
  }
}
}  // namespace detail

/// Global LF (one alpha per axis) over `axes` axes in one pass: for
/// k = 0, 1, ... in turn, hhat[j] += a[k] * jump[k][j], a[k] = alpha_k / 2
/// rounded to T and jump = right - left (axes <= 6).
template <class T>
inline void lax_friedrichs_add_global(T* __restrict hhat, const T* a, const T* const* jump, int axes,
                                      std::size_t n) {
  switch (axes) {
    case 0: return;
    case 1: return detail::lax_friedrichs_add_global_k<T, 1>(hhat, a, jump, n);
    case 2: return detail::lax_friedrichs_add_global_k<T, 2>(hhat, a, jump, n);
    case 3: return detail::lax_friedrichs_add_global_k<T, 3>(hhat, a, jump, n);
    case 4: return detail::lax_friedrichs_add_global_k<T, 4>(hhat, a, jump, n);
    case 5: return detail::lax_friedrichs_add_global_k<T, 5>(hhat, a, jump, n);
    default: return detail::lax_friedrichs_add_global_k<T, 6>(hhat, a, jump, n);
  }
}

/// hhat[j] += alpha[j] * jump[j] / 2  (local LF: alpha per node).
template <class T>
inline void lax_friedrichs_add_local(T* __restrict hhat, const T* __restrict alpha, const T* __restrict jump,
                                     std::size_t n) {
  for (std::size_t j = 0; j < n; ++j) hhat[j] += T(0.5) * alpha[j] * jump[j];
}

}  // namespace hjc::rt
