#include "runtime/hamiltonian.hpp"

#include <fmt/core.h>

#include <stdexcept>

#include <algorithm>
#include <cmath>

namespace hjc::rt {

#ifdef __FP_FAST_FMA
const bool kRowKernelsFuseMultiplyAdd = true;
#else
const bool kRowKernelsFuseMultiplyAdd = false;
#endif

namespace {

// a * b + c as the compiler contracts `c += a * b` where the hardware has a
// fused multiply-add (-march=native), else two roundings
template <class T>
[[gnu::always_inline]] inline T madd(T a, T b, T c) {
#ifdef __FP_FAST_FMA
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}

// out = c * x
template <class T>
void set_mul(T* __restrict out, const CoefViewT<T>& c, std::size_t off, const T* __restrict x, std::size_t n) {
  if (c.data != nullptr) {
    const T* __restrict a = c.data + off;
    for (std::size_t j = 0; j < n; ++j) out[j] = a[j] * x[j];
  } else {
    const T v = c.value;
    for (std::size_t j = 0; j < n; ++j) out[j] = v * x[j];
  }
}

// out += c * x
template <class T>
void add_mul(T* __restrict out, const CoefViewT<T>& c, std::size_t off, const T* __restrict x, std::size_t n) {
  if (c.data != nullptr) {
    const T* __restrict a = c.data + off;
    for (std::size_t j = 0; j < n; ++j) out[j] += a[j] * x[j];
  } else {
    const T v = c.value;
    for (std::size_t j = 0; j < n; ++j) out[j] += v * x[j];
  }
}

// The fused form of a sum of terms c * p_dim: K field terms (a[k][j]) and
// then C constant ones (v[c]), in that order, in one pass, with the
// operations of set_mul / add_mul one term at a time (from zero when
// `from_zero`, as hamiltonian_row's drift; else from the first product, as
// column_dot), so bitwise the same as those passes.
template <class T, int K, int C, bool FromZero>
void sum_terms_k(T* __restrict out, const T* const* a, const T* const* xa, const T* v, const T* const* xc,
                 std::size_t n) {
  // the terms' pointers as locals, so that the loop below is one straight
  // body per node once the term loops are unrolled (they have constant trip counts)
  const T* __restrict ap[K > 0 ? K : 1];
  const T* __restrict xp[K > 0 ? K : 1];
  const T* __restrict cp[C > 0 ? C : 1];
  T cv[C > 0 ? C : 1];
  for (int t = 0; t < K; ++t) {
    ap[t] = a[t];
    xp[t] = xa[t];
  }
  for (int t = 0; t < C; ++t) {
    cp[t] = xc[t];
    cv[t] = v[t];
  }
  constexpr int k0 = !FromZero && K > 0 ? 1 : 0;   // field terms after the first product
  constexpr int c0 = !FromZero && K == 0 ? 1 : 0;  // constant terms after it
  for (std::size_t j = 0; j < n; ++j) {
    T acc;
    if constexpr (FromZero) {
      acc = T(0);
    } else if constexpr (K > 0) {  // the first product, rounded on its own (set_mul)
      acc = ap[0][j] * xp[0][j];
    } else {
      acc = cv[0] * cp[0][j];
    }
#pragma GCC unroll 4
    for (int t = k0; t < K; ++t) acc = madd(ap[t][j], xp[t][j], acc);
#pragma GCC unroll 4
    for (int t = c0; t < C; ++t) acc = madd(cv[t], cp[t][j], acc);
    out[j] = acc;
  }
}

// out = the terms' sum (fields first, then constants) in one pass when the
// terms come in that order and are at most 4; false otherwise (nothing
// written).
template <class T>
bool sum_terms_fused(T* __restrict out, const std::vector<CoefTermT<T>>& terms, std::size_t off, const T* const* p,
                     bool from_zero, std::size_t n) {
  if (terms.size() > 4) return false;
  const T* a[4];
  const T* xa[4];
  const T* xc[4];
  T v[4];
  int K = 0, C = 0;
  for (const CoefTermT<T>& t : terms) {
    if (t.c.data != nullptr) {
      if (C > 0) return false;  // a field after a constant: not this order
      a[K] = t.c.data + off;
      xa[K++] = p[t.dim];
    } else {
      v[C] = t.c.value;
      xc[C++] = p[t.dim];
    }
  }
  switch (K * 5 + C) {
#define HJC_SUM_CASE(KK, CC)                                                           \
  case KK * 5 + CC:                                                                    \
    if (from_zero)                                                                     \
      sum_terms_k<T, KK, CC, true>(out, a, xa, v, xc, n);                              \
    else                                                                               \
      sum_terms_k<T, KK, CC, false>(out, a, xa, v, xc, n);                             \
    return true;
    HJC_SUM_CASE(0, 1) HJC_SUM_CASE(0, 2) HJC_SUM_CASE(0, 3) HJC_SUM_CASE(0, 4)
    HJC_SUM_CASE(1, 0) HJC_SUM_CASE(1, 1) HJC_SUM_CASE(1, 2) HJC_SUM_CASE(1, 3)
    HJC_SUM_CASE(2, 0) HJC_SUM_CASE(2, 1) HJC_SUM_CASE(2, 2)
    HJC_SUM_CASE(3, 0) HJC_SUM_CASE(3, 1)
    HJC_SUM_CASE(4, 0)
#undef HJC_SUM_CASE
    default: return false;
  }
}

// s = sum over the terms of c * p_dim; false when there are no terms (s = 0)
template <class T>
bool column_dot(T* __restrict s, const std::vector<CoefTermT<T>>& col, std::size_t off, const T* const* p,
                std::size_t n) {
  if (col.empty()) return false;
  if (sum_terms_fused(s, col, off, p, /*from_zero=*/false, n)) return true;
  set_mul(s, col[0].c, off, p[col[0].dim], n);
  for (std::size_t k = 1; k < col.size(); ++k) add_mul(s, col[k].c, off, p[col[k].dim], n);
  return true;
}

// The values of a column's dot product G_c . p over the row: a column with a
// single constant entry g is p_dim scaled by g (no pass); otherwise it is
// summed into `s`. nullptr when the column is empty.
template <class T>
const T* column_values(T* __restrict s, const std::vector<CoefTermT<T>>& col, std::size_t off,
                            const T* const* p, std::size_t n, T& scale) {
  if (col.empty()) return nullptr;
  if (col.size() == 1 && col[0].c.data == nullptr) {
    scale = col[0].c.value;
    return p[col[0].dim];
  }
  scale = 1.0;
  column_dot(s, col, off, p, n);
  return s;
}

// out += s . m + rho |s| over a ball of M components, s_c = g_c x_c (k_c =
// g_c m_c, q_c = g_c^2): the general path's sums (add_factor, below) in one
// pass, bitwise: there the later terms are contracted into multiply-adds
// onto the rounded first (madd spells that out, so that the first product
// is not contracted instead).
template <class T, int M>
void add_ball_k(T* __restrict out, const T* const* x, const T* k, const T* q, T rho, std::size_t n) {
  const T* __restrict xp[M];
  T kk[M], qq[M];
  for (int c = 0; c < M; ++c) {
    xp[c] = x[c];
    kk[c] = k[c];
    qq[c] = q[c];
  }
  for (std::size_t j = 0; j < n; ++j) {
    T dot = xp[0][j] * kk[0], nn = qq[0] * xp[0][j] * xp[0][j];
#pragma GCC unroll 4
    for (int c = 1; c < M; ++c) {
      dot = madd(xp[c][j], kk[c], dot);
      nn = madd(qq[c] * xp[c][j], xp[c][j], nn);
    }
    out[j] += dot + rho * std::sqrt(nn);
  }
}

// H += (maximize ? max : min) over the factor of s . u
template <class T>
void add_factor(const FactorTermsT<T>& f, bool maximize, std::size_t off, std::size_t n, const T* const* p,
                T* __restrict out, const HamiltonianScratchT<T>& sc) {
  if (f.set.kind == SetFactor::Kind::box) {
    for (std::size_t c = 0; c < f.columns.size(); ++c) {
      T g = 1.0;
      const T* __restrict x = column_values(sc.s, f.columns[c], off, p, n, g);
      if (x == nullptr) continue;
      const T lo = g * f.set.lo[c], hi = g * f.set.hi[c];
      if (maximize) {
        for (std::size_t j = 0; j < n; ++j) out[j] += std::max(x[j] * lo, x[j] * hi);
      } else {
        for (std::size_t j = 0; j < n; ++j) out[j] += std::min(x[j] * lo, x[j] * hi);
      }
    }
    return;
  }
  // ball: out += s . m +- rho |s|, s_c = g_c x_c
  const T rho = maximize ? f.set.radius : -f.set.radius;
  const T* x[4] = {nullptr, nullptr, nullptr, nullptr};
  T k[4] = {0, 0, 0, 0}, q[4] = {0, 0, 0, 0};
  std::size_t used = 0;
  bool simple = f.columns.size() <= 4;
  for (std::size_t c = 0; c < f.columns.size() && simple; ++c) {
    T g = 1.0;
    if (f.columns[c].empty()) continue;
    if (f.columns[c].size() != 1 || f.columns[c][0].c.data != nullptr) {
      simple = false;
      break;
    }
    g = f.columns[c][0].c.value;
    x[used] = p[f.columns[c][0].dim];
    k[used] = g * f.set.center[c];
    q[used] = g * g;
    ++used;
  }
  if (simple) {  // the common case: each of at most 4 components enters one state with a constant gain; one pass
    if (used == 0) return;
    const T* __restrict x0 = x[0];
    if (used == 1) {
      const T k0 = k[0], r0 = rho * std::sqrt(q[0]);
      for (std::size_t j = 0; j < n; ++j) out[j] += k0 * x0[j] + r0 * std::fabs(x0[j]);
      return;
    }
    const T* __restrict x1 = x[1];
    const T k0 = k[0], k1 = k[1], q0 = q[0], q1 = q[1];
    if (used > 2) {  // 3 or 4 components (d[4] of two planar robots)
      if (used == 3) {
        add_ball_k<T, 3>(out, x, k, q, rho, n);
      } else {
        add_ball_k<T, 4>(out, x, k, q, rho, n);
      }
      return;
    }
    if (k0 == 0.0 && k1 == 0.0) {
      for (std::size_t j = 0; j < n; ++j) out[j] += rho * std::sqrt(q0 * x0[j] * x0[j] + q1 * x1[j] * x1[j]);
    } else {
      for (std::size_t j = 0; j < n; ++j)
        out[j] += k0 * x0[j] + k1 * x1[j] + rho * std::sqrt(q0 * x0[j] * x0[j] + q1 * x1[j] * x1[j]);
    }
    return;
  }
  T* __restrict dot = sc.dot;
  T* __restrict nn = sc.nn;
  bool any = false;
  for (std::size_t c = 0; c < f.columns.size(); ++c) {
    T g = 1.0;
    const T* __restrict v = column_values(sc.s, f.columns[c], off, p, n, g);
    if (v == nullptr) continue;
    const T m = g * f.set.center[c], g2 = g * g;
    if (!any) {
      for (std::size_t j = 0; j < n; ++j) {
        dot[j] = v[j] * m;
        nn[j] = g2 * v[j] * v[j];
      }
      any = true;
    } else {
      for (std::size_t j = 0; j < n; ++j) {
        dot[j] += v[j] * m;
        nn[j] += g2 * v[j] * v[j];
      }
    }
  }
  if (!any) return;
  for (std::size_t j = 0; j < n; ++j) out[j] += dot[j] + rho * std::sqrt(nn[j]);
}

// out += max_{s in S} |g . s| for the set S (all factors), g the row i of
// the set's columns: max(sum_F sigma_F(g_F), sum_F sigma_F(-g_F)), exact over
// the product.
template <class T>
void add_set_bound(const std::vector<FactorTermsT<T>>& set, int i, std::size_t off, std::size_t n,
                   T* __restrict out, const HamiltonianScratchT<T>& sc) {
  // the components whose column has a term in dimension i
  struct Entry {
    const FactorTermsT<T>* f;
    std::size_t comp;
    const CoefViewT<T>* g;
  };
  Entry e[kMaxBoundTerms];
  std::size_t m = 0;
  for (const FactorTermsT<T>& f : set)
    for (std::size_t c = 0; c < f.columns.size(); ++c)
      for (const CoefTermT<T>& t : f.columns[c])
        if (t.dim == i && m < kMaxBoundTerms) e[m++] = {&f, c, &t.c};  // the solver checks the count
  if (m == 0) return;
  if (m == 1 && e[0].f->set.kind == SetFactor::Kind::box) {  // the common case: |g| max(|lo|, |hi|)
    const T b = std::max(std::fabs(e[0].f->set.lo[e[0].comp]), std::fabs(e[0].f->set.hi[e[0].comp]));
    if (e[0].g->data != nullptr) {
      const T* __restrict a = e[0].g->data + off;
      for (std::size_t j = 0; j < n; ++j) out[j] += std::fabs(a[j]) * b;
    } else {
      const T v = std::fabs(e[0].g->value) * b;
      for (std::size_t j = 0; j < n; ++j) out[j] += v;
    }
    return;
  }
  T* __restrict sp = sc.sp;  // sum of sigma(g)
  T* __restrict sm = sc.sm;  // sum of sigma(-g)
  T* __restrict dot = sc.dot;
  T* __restrict nn = sc.nn;
  std::fill(sp, sp + n, 0.0);
  std::fill(sm, sm + n, 0.0);
  std::size_t k = 0;
  while (k < m) {
    const FactorTermsT<T>& f = *e[k].f;
    if (f.set.kind == SetFactor::Kind::box) {
      const T lo = f.set.lo[e[k].comp], hi = f.set.hi[e[k].comp];
      if (e[k].g->data != nullptr) {
        const T* __restrict a = e[k].g->data + off;
        for (std::size_t j = 0; j < n; ++j) {
          sp[j] += std::max(a[j] * lo, a[j] * hi);
          sm[j] -= std::min(a[j] * lo, a[j] * hi);
        }
      } else {
        const T v = e[k].g->value;
        const T up = std::max(v * lo, v * hi), dn = -std::min(v * lo, v * hi);
        for (std::size_t j = 0; j < n; ++j) {
          sp[j] += up;
          sm[j] += dn;
        }
      }
      ++k;
      continue;
    }
    // a ball factor: all its entries together
    std::fill(dot, dot + n, 0.0);
    std::fill(nn, nn + n, 0.0);
    for (; k < m && e[k].f == &f; ++k) {
      const T mc = f.set.center[e[k].comp];
      if (e[k].g->data != nullptr) {
        const T* __restrict a = e[k].g->data + off;
        for (std::size_t j = 0; j < n; ++j) {
          dot[j] += a[j] * mc;
          nn[j] += a[j] * a[j];
        }
      } else {
        const T v = e[k].g->value;
        for (std::size_t j = 0; j < n; ++j) {
          dot[j] += v * mc;
          nn[j] += v * v;
        }
      }
    }
    const T rho = f.set.radius;
    for (std::size_t j = 0; j < n; ++j) {
      const T r = rho * std::sqrt(nn[j]);
      sp[j] += dot[j] + r;
      sm[j] += r - dot[j];
    }
  }
  for (std::size_t j = 0; j < n; ++j) out[j] += std::max(sp[j], sm[j]);
}

}  // namespace

template <class T>
void hamiltonian_row(const RowHamiltonianT<T>& h, std::size_t off, std::size_t n, const T* const* p,
                     T* __restrict out, const HamiltonianScratchT<T>& scratch) {
  if (h.drift.empty() || !sum_terms_fused(out, h.drift, off, p, /*from_zero=*/true, n)) {
    std::fill(out, out + n, 0.0);
    for (const CoefTermT<T>& t : h.drift) add_mul(out, t.c, off, p[t.dim], n);
  }
  for (const FactorTermsT<T>& f : h.control) add_factor(f, /*maximize=*/true, off, n, p, out, scratch);
  for (const FactorTermsT<T>& f : h.disturbance) add_factor(f, /*maximize=*/false, off, n, p, out, scratch);
}

template <class T>
void alpha_row(const RowHamiltonianT<T>& h, int i, std::size_t off, std::size_t n, T* __restrict out,
               const HamiltonianScratchT<T>& scratch) {
  std::fill(out, out + n, 0.0);
  for (const CoefTermT<T>& t : h.drift) {
    if (t.dim != i) continue;
    if (t.c.data != nullptr) {
      const T* __restrict a = t.c.data + off;
      for (std::size_t j = 0; j < n; ++j) out[j] += std::fabs(a[j]);
    } else {
      const T v = std::fabs(t.c.value);
      for (std::size_t j = 0; j < n; ++j) out[j] += v;
    }
  }
  add_set_bound(h.control, i, off, n, out, scratch);
  add_set_bound(h.disturbance, i, off, n, out, scratch);
}

namespace {

template <class T>
RowHamiltonianT<T> build_hamiltonian(const Dynamics& d, int dims, std::span<const CoefViewT<T>> f0,
                                     std::span<const CoefViewT<T>> G, std::span<const CoefViewT<T>> D) {
  RowHamiltonianT<T> h;
  h.dims = dims;
  auto nonzero = [](const CoefViewT<T>& c) { return !(c.data == nullptr && c.value == 0.0); };
  for (std::size_t i = 0; i < d.n; ++i)
    if (nonzero(f0[i])) h.drift.push_back({static_cast<int>(i), f0[i]});
  auto factors = [&](const InputSet& set, std::span<const CoefViewT<T>> coef, std::size_t m,
                     std::vector<FactorTermsT<T>>& out) {
    for (const SetFactor& f : set.factors) {
      FactorTermsT<T> ft;
      ft.set = f;
      ft.columns.resize(f.dim());
      for (std::size_t c = 0; c < f.dim(); ++c)
        for (std::size_t i = 0; i < d.n; ++i) {
          const CoefViewT<T>& g = coef[i * m + f.offset + c];
          if (nonzero(g)) ft.columns[c].push_back({static_cast<int>(i), g});
        }
      out.push_back(std::move(ft));
    }
  };
  factors(d.U, G, d.nu, h.control);
  factors(d.Dset, D, d.nd, h.disturbance);
  // the dissipation bound gathers at most kMaxBoundTerms entries per state and set
  for (const auto* set : {&h.control, &h.disturbance})
    for (int i = 0; i < h.dims; ++i) {
      std::size_t m = 0;
      for (const FactorTermsT<T>& f : *set)
        for (const auto& col : f.columns)
          for (const CoefTermT<T>& t : col) m += t.dim == i ? 1 : 0;
      if (m > kMaxBoundTerms)
        throw std::invalid_argument(fmt::format(
            "state {} has {} nonzero input coefficients in one set; at most {} are supported", i, m, kMaxBoundTerms));
    }
  return h;
}

}  // namespace

RowHamiltonian build_row_hamiltonian(const Dynamics& d, int dims, std::span<const CoefView> f0,
                                     std::span<const CoefView> G, std::span<const CoefView> D) {
  return build_hamiltonian<double>(d, dims, f0, G, D);
}

RowHamiltonianT<float> build_row_hamiltonian(const Dynamics& d, int dims, std::span<const CoefViewT<float>> f0,
                                             std::span<const CoefViewT<float>> G,
                                             std::span<const CoefViewT<float>> D) {
  return build_hamiltonian<float>(d, dims, f0, G, D);
}

template void hamiltonian_row<double>(const RowHamiltonianT<double>&, std::size_t, std::size_t, const double* const*,
                                      double*, const HamiltonianScratchT<double>&);
template void hamiltonian_row<float>(const RowHamiltonianT<float>&, std::size_t, std::size_t, const float* const*,
                                     float*, const HamiltonianScratchT<float>&);
template void alpha_row<double>(const RowHamiltonianT<double>&, int, std::size_t, std::size_t, double*,
                                const HamiltonianScratchT<double>&);
template void alpha_row<float>(const RowHamiltonianT<float>&, int, std::size_t, std::size_t, float*,
                               const HamiltonianScratchT<float>&);

}  // namespace hjc::rt
