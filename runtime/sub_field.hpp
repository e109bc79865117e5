#pragma once
// A tube that depends on some of the grid's axes only, stored on the grid
// those axes span (Source::sub_field), and read at the grid's nodes.
//
// The quadrotor's walls, min(4 - |x|, 3.5 - y, y), depend on x and y only:
// 121 values instead of one per node of the 6-D grid (882,090 at the
// gallery's grid, 4.75 G at 41 per axis). The values are stored row-major
// over the spanned axes, in axis order; node f of the grid reads the value
// at its indices along those axes. A SubField is that layout: it spreads
// the values over a contiguous run of flat indices (the solver's block) or
// reads one node; sub_stride() is what the lazy edge ceilings walk a face
// with (edge_bounds.cpp).
// Every value read is one of the stored doubles, so whatever reads a tube
// computes the same bits as it would from the whole-grid field.

#include "runtime/grid.hpp"

#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace hjc::rt {

class SubField {
 public:
  SubField() = default;
  /// The layout of `values` over `axes` (increasing, each < grid.dims())
  /// of `grid`: values.size() must be the product of their extents. The
  /// values must stay alive (the SubField keeps a pointer).
  SubField(const Grid& grid, std::span<const int> axes, std::span<const double> values);

  /// The value at node `flat` of the grid.
  double at(std::size_t flat) const {
    std::size_t s = 0;
    for (int k = 0; k < dims_; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      if (sub_stride_[ku] != 0) s += ((flat / stride_[ku]) % extent_[ku]) * sub_stride_[ku];
    }
    return data_[s];
  }
  /// out[j] = the value at node off + j, j < len.
  void spread(std::size_t off, std::size_t len, double* out) const;

  /// The values stored (the product of the spanned axes' extents).
  std::size_t size() const { return size_; }
  const double* data() const { return data_; }
  /// The distance in data() between neighbours along grid axis k (0: not spanned).
  std::size_t sub_stride(int k) const { return sub_stride_[static_cast<std::size_t>(k)]; }

 private:
  const double* data_ = nullptr;
  std::size_t size_ = 0;
  int dims_ = 0;
  std::array<std::size_t, kMaxDims> extent_{}, stride_{}, sub_stride_{};  // sub_stride 0: not spanned
};

/// The values of the axes `axes` of `grid` at index 0 along every other
/// axis, from a whole-grid field (for tests, and for users of a whole array).
std::vector<double> sub_values(const Grid& grid, std::span<const int> axes, std::span<const double> whole);

/// The whole-grid field a sub field stands for.
std::vector<double> spread_whole(const SubField& f, std::size_t nodes);

}  // namespace hjc::rt
