#pragma once
// A tube that depends on some of the grid's axes only, stored on the grid
// those axes span (Source::sub_field), and read at the grid's nodes; or the
// node-wise min or max of several such (Source::min_of / max_of of sub
// fields), stored as its operands.
//
// The quadrotor's walls, min(4 - |x|, 3.5 - y, y), depend on x and y only:
// 121 values instead of one per node of the 6-D grid (882,090 at the
// gallery's grid, 4.75 G at 41 per axis). The values are stored row-major
// over the spanned axes, in axis order; node f of the grid reads the value
// at its indices along those axes. A SubField is that layout: it spreads
// the values over a contiguous run of flat indices (the solver's block) or
// reads one node; sub_stride() is what the lazy edge ceilings walk a face
// with (edge_bounds.cpp).
//
// The warehouse's second target, max(rA, rB), reads all four axes, but each
// operand reads two: as a fold it is 2 x 41 x 21 values instead of 741,321.
// A fold has several parts, each such a layout, combined in their order by
// std::min or std::max (as the compiler's field evaluator and the solver's
// min_of fold them), so every value read is the same double as the whole-
// grid field's at that node.
// Every value read is one of the stored doubles (or their min or max), so
// whatever reads a tube computes the same bits as it would from the
// whole-grid field.

#include "runtime/grid.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace hjc::rt {

class SubField {
 public:
  /// The most parts a fold has (a min or max of more sub fields is kept as
  /// an array of the grid instead: sources.cpp).
  static constexpr std::size_t kMaxParts = 16;

  SubField() = default;
  /// The layout of `values` over `axes` (increasing, each < grid.dims())
  /// of `grid`: values.size() must be the product of their extents. The
  /// values must stay alive (the SubField keeps a pointer).
  SubField(const Grid& grid, std::span<const int> axes, std::span<const double> values);
  /// The node-wise min (`is_min`) or max of `parts` (one part each, of the
  /// same grid), folded in their order: std::min(std::min(p0, p1), p2)...
  static SubField fold(bool is_min, std::span<const SubField> parts);

  /// The value at node `flat` of the grid.
  double at(std::size_t flat) const {
    double v = part_at(parts_[0], flat);
    for (std::size_t p = 1; p < parts_.size(); ++p)
      v = is_min_ ? std::min(v, part_at(parts_[p], flat)) : std::max(v, part_at(parts_[p], flat));
    return v;
  }
  /// out[j] = the value at node off + j, j < len.
  void spread(std::size_t off, std::size_t len, double* out) const;

  /// The values stored (the product of the spanned axes' extents; a fold:
  /// the sum over its parts).
  std::size_t size() const;
  /// How many layouts it folds (1: a field of some axes).
  std::size_t parts() const { return parts_.size(); }
  bool is_min() const { return is_min_; }
  /// Part p's values, and the distance in them between neighbours along
  /// grid axis k (0: not spanned).
  const double* data(std::size_t p = 0) const { return parts_[p].data; }
  std::size_t sub_stride(int k, std::size_t p = 0) const { return parts_[p].sub_stride[static_cast<std::size_t>(k)]; }

 private:
  struct Part {
    const double* data = nullptr;
    std::size_t size = 0;
    std::array<std::size_t, kMaxDims> sub_stride{};  // 0: not spanned
  };
  double part_at(const Part& p, std::size_t flat) const {
    std::size_t s = 0;
    for (int k = 0; k < dims_; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      if (p.sub_stride[ku] != 0) s += ((flat / stride_[ku]) % extent_[ku]) * p.sub_stride[ku];
    }
    return p.data[s];
  }
  /// Part p over [off, off + len): copied into out, or folded into it by min or max.
  enum class Fold { copy, min, max };
  template <Fold F>
  void spread_part(const Part& p, std::size_t off, std::size_t len, double* out) const;

  std::vector<Part> parts_{Part{}};
  bool is_min_ = true;
  int dims_ = 0;
  std::array<std::size_t, kMaxDims> extent_{}, stride_{};
};

/// The values of the axes `axes` of `grid` at index 0 along every other
/// axis, from a whole-grid field (for tests, and for users of a whole array).
std::vector<double> sub_values(const Grid& grid, std::span<const int> axes, std::span<const double> whole);

/// The whole-grid field a sub field stands for.
std::vector<double> spread_whole(const SubField& f, std::size_t nodes);

}  // namespace hjc::rt
