#pragma once
// The Hamiltonian of control- and disturbance-affine dynamics, evaluated a
// row at a time (a row: consecutive nodes along the last axis).
//
//   H(x, t, p) = max_{u in U} min_{d in D} p . (f0 + G u + D d)
//              = p . f0 + sigma_U(G^T p) + sum over D's factors of min_{d_F} (D_F^T p) . d_F
//   alpha_i(x, t) = |f0_i| + max_{u in U} |(G u)_i| + max_{d in D} |(D d)_i|  >= max |dH/dp_i|
//
// The control maximizes, the disturbance minimizes, V > 0 is good.
// Coefficients arrive constant-folded: a term exists only for a nonzero
// coefficient; a coefficient is a scalar or a field (read at the row's
// offset). Nothing here allocates or dispatches per node; each pass is one
// plain loop over the row.

#include "runtime/input_set.hpp"
#include "runtime/problem.hpp"

#include <cstddef>
#include <span>
#include <vector>

namespace hjc::rt {

// Everything below exists for T = double and T = float (the solver's
// precision): a float Hamiltonian reads float coefficient fields and
// computes in float; the sets' bounds are rounded to float once.

/// A coefficient as a row kernel sees it: field values (data[off + j]) or a scalar.
template <class T>
struct CoefViewT {
  const T* data = nullptr;  ///< nullptr: the scalar `value`
  T value = 0;
};
using CoefView = CoefViewT<double>;

/// Most nonzero entries of one state's row of G (or D) within one input set.
inline constexpr std::size_t kMaxBoundTerms = 64;

/// Whether the row kernels were compiled with a fused multiply-add (a
/// running sum's `s += a * b` is then one rounding, std::fma): tests that
/// spell the kernels' operations out need to know.
extern const bool kRowKernelsFuseMultiplyAdd;

/// One nonzero coefficient multiplying p_dim.
template <class T>
struct CoefTermT {
  int dim = 0;
  CoefViewT<T> c;
};
using CoefTerm = CoefTermT<double>;

/// One factor of U or D, with the nonzero entries of its columns of G (or D).
template <class T>
struct FactorTermsT {
  SetFactor set;                                   ///< offset, box lo/hi or ball center/radius
  std::vector<std::vector<CoefTermT<T>>> columns;  ///< per component of the factor: nonzero (i, G_i,offset+c)
};
using FactorTerms = FactorTermsT<double>;

/// The constant-folded Hamiltonian of one stage (built by the stage solver).
template <class T>
struct RowHamiltonianT {
  int dims = 0;
  std::vector<CoefTermT<T>> drift;            ///< nonzero f0_i
  std::vector<FactorTermsT<T>> control;       ///< factors of U (maximized)
  std::vector<FactorTermsT<T>> disturbance;   ///< factors of D (minimized)
};
using RowHamiltonian = RowHamiltonianT<double>;

/// Scratch rows for the kernels below (each of length >= the row length).
template <class T>
struct HamiltonianScratchT {
  T* s = nullptr;
  T* dot = nullptr;
  T* nn = nullptr;
  T* sp = nullptr;
  T* sm = nullptr;
};
using HamiltonianScratch = HamiltonianScratchT<double>;

/// The Hamiltonian of affine dynamics d on a grid of `dims` axes, over views
/// of its coefficients (f0: n, G: n x nu, D: n x nd, row-major): constant
/// zeros dropped, one term list per factor of each input set. Throws
/// std::invalid_argument when a state has more than kMaxBoundTerms nonzero
/// coefficients within one set.
RowHamiltonian build_row_hamiltonian(const Dynamics& d, int dims, std::span<const CoefView> f0,
                                     std::span<const CoefView> G, std::span<const CoefView> D);
RowHamiltonianT<float> build_row_hamiltonian(const Dynamics& d, int dims, std::span<const CoefViewT<float>> f0,
                                             std::span<const CoefViewT<float>> G,
                                             std::span<const CoefViewT<float>> D);

/// out[j] = H(x_j, t, p_j) for the n nodes of the row at flat offset `off`,
/// p_j = (p[0][j], ..., p[dims-1][j]).
template <class T>
void hamiltonian_row(const RowHamiltonianT<T>& h, std::size_t off, std::size_t n, const T* const* p, T* out,
                     const HamiltonianScratchT<T>& scratch);

/// out[j] = alpha_i(x_j, t) for the row at offset `off` (dimension i).
template <class T>
void alpha_row(const RowHamiltonianT<T>& h, int i, std::size_t off, std::size_t n, T* out,
               const HamiltonianScratchT<T>& scratch);

}  // namespace hjc::rt
