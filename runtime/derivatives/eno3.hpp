#pragma once
// Third-order ENO (Osher-Fedkiw, "Level Set Methods", sec. 3.3): the ENO2
// stencil choice, then a third divided difference chosen the same way and the
// correction c* (3 (i - k*)^2 - 6 (i - k*) + 2) dx^2. Reads rows 0..6.

#include "runtime/derivatives/stencil.hpp"

namespace hjc::rt {

void eno3_row(const StencilRows& s, std::size_t n, double inv_dx, double* left, double* right);

}  // namespace hjc::rt
