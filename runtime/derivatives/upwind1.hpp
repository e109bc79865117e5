#pragma once
// First-order one-sided differences:
//   D- v_i = (v_i - v_{i-1}) / dx,   D+ v_i = (v_{i+1} - v_i) / dx.

#include "runtime/derivatives/stencil.hpp"

namespace hjc::rt {

/// Left/right first-order derivatives of n positions (reads rows 2..4).
void upwind1_row(const StencilRows& s, std::size_t n, double inv_dx, double* left, double* right);

}  // namespace hjc::rt
