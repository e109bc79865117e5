#pragma once
// The GRA projection  v <- min(q, max(r, v))  (target tube r, constraint tube
// q, both at the step's new time), applied after every full time step, and
// the NaN check that must come before it (max/min would hide a NaN).
// Constant tubes are scalars; r = -inf or q = +inf are skipped entirely.

#include <algorithm>
#include <cstddef>

namespace hjc::rt {

/// A tube as the projection reads it: values[i] or the scalar `value`.
struct TubeView {
  const double* values = nullptr;  ///< nullptr: the constant `value`
  double value = 0.0;
};

/// 1 when any of v[0..n) is NaN.
inline int any_nan(const double* __restrict v, std::size_t n) {
  int bad = 0;
  for (std::size_t i = 0; i < n; ++i) bad |= static_cast<int>(v[i] != v[i]);
  return bad;
}

/// v[i] <- min(q[i], max(r[i], v[i])) for i < n; r and q read at the same
/// offset as v (the caller offsets their pointers).
inline void gra_project(double* __restrict v, std::size_t n, TubeView r, TubeView q) {
  if (r.values != nullptr) {
    const double* __restrict rv = r.values;
    for (std::size_t i = 0; i < n; ++i) v[i] = std::max(rv[i], v[i]);
  } else if (r.value != -__builtin_inf()) {
    const double rc = r.value;
    for (std::size_t i = 0; i < n; ++i) v[i] = std::max(rc, v[i]);
  }
  if (q.values != nullptr) {
    const double* __restrict qv = q.values;
    for (std::size_t i = 0; i < n; ++i) v[i] = std::min(qv[i], v[i]);
  } else if (q.value != __builtin_inf()) {
    const double qc = q.value;
    for (std::size_t i = 0; i < n; ++i) v[i] = std::min(qc, v[i]);
  }
}

}  // namespace hjc::rt
