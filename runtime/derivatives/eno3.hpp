#pragma once
// Third-order ENO (Osher-Fedkiw, "Level Set Methods", sec. 3.3): the ENO2
// stencil choice, then a third divided difference chosen the same way and the
// correction c* (3 (i - k*)^2 - 6 (i - k*) + 2) dx^2. Reads rows 0..6.

#include "runtime/derivatives/stencil.hpp"

namespace hjc::rt {

template <class T>
void eno3_row(const StencilRowsT<T>& s, std::size_t n, std::type_identity_t<T> inv_dx, T* left, T* right);

}  // namespace hjc::rt
