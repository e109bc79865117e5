#pragma once
// First-order one-sided differences:
//   D- v_i = (v_i - v_{i-1}) / dx,   D+ v_i = (v_{i+1} - v_i) / dx.

#include "runtime/derivatives/stencil.hpp"

namespace hjc::rt {

/// Left/right first-order derivatives of n positions (reads rows 2..4).
template <class T>
void upwind1_row(const StencilRowsT<T>& s, std::size_t n, std::type_identity_t<T> inv_dx, T* left, T* right);

}  // namespace hjc::rt
