#pragma once
// Second-order ENO (Osher-Fedkiw, "Level Set Methods", sec. 3.3), written with
// undivided differences  D2_j = v_{j+1} - 2 v_j + v_{j-1}:
//   D- v_i = (v_i - v_{i-1} + m(D2_{i-1}, D2_i) / 2) / dx
//   D+ v_i = (v_{i+1} - v_i - m(D2_i, D2_{i+1}) / 2) / dx
// where m(a, b) is whichever of a, b has the smaller magnitude (a on ties).

#include "runtime/derivatives/stencil.hpp"

namespace hjc::rt {

/// Left/right ENO2 derivatives of n positions (reads rows 1..5).
template <class T>
void eno2_row(const StencilRowsT<T>& s, std::size_t n, std::type_identity_t<T> inv_dx, T* left, T* right);

}  // namespace hjc::rt
