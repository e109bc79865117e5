#pragma once
// The GRA projection  v <- min(q, max(r, v))  (target tube r, constraint tube
// q, both at the step's new time), applied after every full time step, and
// the NaN check that must come before it (max/min would hide a NaN).
// Constant tubes are scalars; r = -inf or q = +inf are skipped entirely.
// V's values are T (double or float, the solver's precision); tubes are
// double and are rounded to T where they set V, so that v == T(r) holds
// exactly at a node the target set.

#include "runtime/sub_field.hpp"

#include <algorithm>
#include <cstddef>

namespace hjc::rt {

/// A tube as the projection reads it: values[i] or the scalar `value`.
struct TubeView {
  const double* values = nullptr;  ///< nullptr: the constant `value` (or `sub`)
  double value = 0.0;
  /// Set (values null): a field of some axes, read through its layout. The
  /// kernels below take arrays or constants only: a caller hands them a
  /// block of it spread into scratch (tube_block).
  const SubField* sub = nullptr;
};

/// The tube's value at node i.
inline double tube_at(const TubeView& t, std::size_t i) {
  return t.values ? t.values[i] : t.sub ? t.sub->at(i) : t.value;
}

/// The view of nodes [off, off + len) (its index 0 is node off): the array
/// from off, the constant, or a sub field spread into `scratch` (len doubles).
inline TubeView tube_block(const TubeView& t, std::size_t off, std::size_t len, double* scratch) {
  if (t.values) return TubeView{t.values + off, t.value};
  if (!t.sub) return t;
  t.sub->spread(off, len, scratch);
  return TubeView{scratch, t.value};
}

/// 1 when any of v[0..n) is NaN.
template <class T>
inline int any_nan(const T* __restrict v, std::size_t n) {
  int bad = 0;
  for (std::size_t i = 0; i < n; ++i) bad |= static_cast<int>(v[i] != v[i]);
  return bad;
}

/// v[i] <- min(hi, max(lo, v[i])) for i < n: the discrete maximum principle
/// of one step before the projection (stage_solver.cpp, "Bounds").
template <class T>
inline void clip_to_range(T* __restrict v, std::size_t n, double lo, double hi) {
  const T l = static_cast<T>(lo), h = static_cast<T>(hi);
  for (std::size_t i = 0; i < n; ++i) v[i] = std::min(h, std::max(l, v[i]));
}

/// Folds v[0..n) into the running range [lo, hi].
template <class T>
inline void extend_range(const T* __restrict v, std::size_t n, double& lo, double& hi) {
  double a = lo, b = hi;
  for (std::size_t i = 0; i < n; ++i) {
    a = std::min(a, static_cast<double>(v[i]));
    b = std::max(b, static_cast<double>(v[i]));
  }
  lo = a;
  hi = b;
}

/// What the projection with r, q can bring into the range of V at these n
/// nodes: hi <- max(hi, max_i min(r[i], q[i])) (a claim of the target
/// under the constraint), lo <- min(lo, min_i q[i]) (the constraint's cut).
inline void fold_claims(TubeView r, TubeView q, std::size_t n, double& lo, double& hi) {
  double a = lo, b = hi;
  if (q.values != nullptr) {
    const double* __restrict qv = q.values;
    for (std::size_t i = 0; i < n; ++i) a = std::min(a, qv[i]);
  } else {
    a = std::min(a, q.value);
  }
  if (r.values != nullptr) {
    const double* __restrict rv = r.values;
    if (q.values != nullptr) {
      const double* __restrict qv = q.values;
      for (std::size_t i = 0; i < n; ++i) b = std::max(b, std::min(rv[i], qv[i]));
    } else {
      const double qc = q.value;
      for (std::size_t i = 0; i < n; ++i) b = std::max(b, std::min(rv[i], qc));
    }
  } else if (r.value != -__builtin_inf()) {
    if (q.values != nullptr) {
      const double* __restrict qv = q.values;
      const double rc = r.value;
      for (std::size_t i = 0; i < n; ++i) b = std::max(b, std::min(rc, qv[i]));
    } else {
      b = std::max(b, std::min(r.value, q.value));
    }
  }
  lo = a;
  hi = b;
}

/// v[i] <- min(q[i], max(r[i], v[i])) for i < n; r and q read at the same
/// offset as v (the caller offsets their pointers).
/// R: the precision V is stored in (the tubes are rounded to it; a float
/// solver projects its values in double before storing them).
template <class T, class R = T>
inline void gra_project(T* __restrict v, std::size_t n, TubeView r, TubeView q) {
  if (r.values != nullptr) {
    const double* __restrict rv = r.values;
    for (std::size_t i = 0; i < n; ++i) v[i] = std::max(static_cast<T>(static_cast<R>(rv[i])), v[i]);
  } else if (r.value != -__builtin_inf()) {
    const T rc = static_cast<T>(static_cast<R>(r.value));
    for (std::size_t i = 0; i < n; ++i) v[i] = std::max(rc, v[i]);
  }
  if (q.values != nullptr) {
    const double* __restrict qv = q.values;
    for (std::size_t i = 0; i < n; ++i) v[i] = std::min(static_cast<T>(static_cast<R>(qv[i])), v[i]);
  } else if (q.value != __builtin_inf()) {
    const T qc = static_cast<T>(static_cast<R>(q.value));
    for (std::size_t i = 0; i < n; ++i) v[i] = std::min(qc, v[i]);
  }
}

namespace detail {
// mark_binding's loop with r and q each an array or one value, chosen at
// compile time so that the loop vectorizes (a pointer test per node would
// keep it scalar).
template <bool kRArray, bool kQArray, class T, class R>
inline bool mark_binding_loop(const T* __restrict v, std::size_t n, TubeView r, TubeView q,
                              unsigned char* __restrict b) {
  unsigned char changed = 0;
  const double* __restrict rv = r.values;
  const double* __restrict qv = q.values;
  for (std::size_t i = 0; i < n; ++i) {
    const T ri = static_cast<T>(static_cast<R>(kRArray ? rv[i] : r.value));
    const T qi = static_cast<T>(static_cast<R>(kQArray ? qv[i] : q.value));
    const auto m = static_cast<unsigned char>((v[i] == qi) | (v[i] == ri));
    changed |= static_cast<unsigned char>(m ^ b[i]);
    b[i] = m;
  }
  return changed != 0;
}
}  // namespace detail

/// b[i] <- 1 where the projection's bounds hold v[i] (v[i] == q[i] or
/// v[i] == r[i]): the nodes whose value the constraint or the target sets,
/// where the projection's kinks lie (local_bounds.hpp). Returns whether any
/// b[i] changed. R as for gra_project.
template <class T, class R = T>
inline bool mark_binding(const T* __restrict v, std::size_t n, TubeView r, TubeView q,
                         unsigned char* __restrict b) {
  if (r.values != nullptr)
    return q.values != nullptr ? detail::mark_binding_loop<true, true, T, R>(v, n, r, q, b)
                               : detail::mark_binding_loop<true, false, T, R>(v, n, r, q, b);
  return q.values != nullptr ? detail::mark_binding_loop<false, true, T, R>(v, n, r, q, b)
                             : detail::mark_binding_loop<false, false, T, R>(v, n, r, q, b);
}

namespace detail {
// How finish_loop reads a tube: an array, its constant, or not at all (the
// projection skips r = -inf and q = +inf; the mark still compares with it).
enum class TubeRead { array, value, skip };

template <TubeRead kR, TubeRead kQ, bool kClip, bool kMark, class T, class R>
inline bool finish_loop(T* __restrict v, std::size_t n, double lo, double hi, TubeView r, TubeView q,
                        unsigned char* __restrict b) {
  const T l = static_cast<T>(lo), h = static_cast<T>(hi);
  const double* __restrict rv = r.values;
  const double* __restrict qv = q.values;
  const T rc = static_cast<T>(static_cast<R>(r.value)), qc = static_cast<T>(static_cast<R>(q.value));
  unsigned char changed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    T x = v[i];
    if constexpr (kClip) x = std::min(h, std::max(l, x));
    const T ri = kR == TubeRead::array ? static_cast<T>(static_cast<R>(rv[i])) : rc;
    const T qi = kQ == TubeRead::array ? static_cast<T>(static_cast<R>(qv[i])) : qc;
    if constexpr (kR != TubeRead::skip) x = std::max(ri, x);
    if constexpr (kQ != TubeRead::skip) x = std::min(qi, x);
    v[i] = x;
    if constexpr (kMark) {
      const auto m = static_cast<unsigned char>((x == qi) | (x == ri));
      changed |= static_cast<unsigned char>(m ^ b[i]);
      b[i] = m;
    }
  }
  return changed != 0;
}

template <TubeRead kR, TubeRead kQ, class T, class R>
inline bool finish_values(T* v, std::size_t n, bool clip, double lo, double hi, TubeView r, TubeView q,
                          unsigned char* b) {
  if (clip)
    return b ? finish_loop<kR, kQ, true, true, T, R>(v, n, lo, hi, r, q, b)
             : finish_loop<kR, kQ, true, false, T, R>(v, n, lo, hi, r, q, b);
  return b ? finish_loop<kR, kQ, false, true, T, R>(v, n, lo, hi, r, q, b)
           : finish_loop<kR, kQ, false, false, T, R>(v, n, lo, hi, r, q, b);
}

template <TubeRead kR, class T, class R>
inline bool finish_values(T* v, std::size_t n, bool clip, double lo, double hi, TubeView r, TubeView q,
                          unsigned char* b) {
  if (q.values != nullptr) return finish_values<kR, TubeRead::array, T, R>(v, n, clip, lo, hi, r, q, b);
  if (q.value != __builtin_inf()) return finish_values<kR, TubeRead::value, T, R>(v, n, clip, lo, hi, r, q, b);
  return finish_values<kR, TubeRead::skip, T, R>(v, n, clip, lo, hi, r, q, b);
}
}  // namespace detail

/// One pass for the end of a step at n nodes: clip_to_range (if `clip`),
/// gra_project, and mark_binding (if b is not null; returns whether a mark
/// changed, else false). Every node goes through the same operations, in the
/// same order, as those three calls one after the other, so the values and
/// marks are bitwise theirs; it reads and writes v once instead of three
/// or four times. R as for gra_project.
template <class T, class R = T>
inline bool finish_values(T* v, std::size_t n, bool clip, double lo, double hi, TubeView r, TubeView q,
                          unsigned char* b) {
  using detail::TubeRead;
  if (r.values != nullptr) return detail::finish_values<TubeRead::array, T, R>(v, n, clip, lo, hi, r, q, b);
  if (r.value != -__builtin_inf()) return detail::finish_values<TubeRead::value, T, R>(v, n, clip, lo, hi, r, q, b);
  return detail::finish_values<TubeRead::skip, T, R>(v, n, clip, lo, hi, r, q, b);
}

}  // namespace hjc::rt
