#pragma once
// The stencil every derivative kernel reads: seven rows of values at node
// offsets -3..+3 along the differentiated axis, each row indexed by the
// position j along the row (unit stride). Kernels are pure: they read the
// rows and write the left (D-) and right (D+) one-sided derivative at each j.
//
// Two uses, one kernel:
//   * the last (unit-stride) axis: one ghosted line buffer b of n + 6 values
//     (b[k + 3] = v[k], ghosts at both ends), rows r = b + r  (r = 0..6);
//   * any other axis k: rows r = pointers to the rows of the field at
//     i_k + r - 3 (ghost rows, made by the boundary handling, where i_k + r - 3
//     falls outside [0, n_k)), j running along the last axis.

// Every kernel exists for T = double and T = float (the solver's precision,
// SolverSettings::precision); a float kernel computes in float throughout.

#include <cstddef>
#include <type_traits>

namespace hjc::rt {

template <class T>
struct StencilRowsT {
  const T* row[7];  ///< row[r][j] = v at offset r - 3 along the axis, position j
};
using StencilRows = StencilRowsT<double>;

/// Signature shared by the derivative kernels of derivatives/*.hpp.
template <class T>
using DerivativeRowKernelT = void (*)(const StencilRowsT<T>& s, std::size_t n, std::type_identity_t<T> inv_dx,
                                      T* left, T* right);
using DerivativeRowKernel = DerivativeRowKernelT<double>;

}  // namespace hjc::rt
