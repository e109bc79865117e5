#pragma once
// Cartesian grids of 1 to 6 dimensions.
//
// Three distinct things, three types:
//   IndexBox     index space: node counts per axis, row-major strides
//                (axis 0 outermost, the LAST axis unit-stride), flat <-> multi.
//   PhysicalBox  physical space: lower bound and spacing per axis,
//                node index -> coordinate.
//   AxisBoundary boundary handling: how ghost nodes outside [0, n) are made
//                (linear extrapolation, or wrap-around on a periodic axis).
// A Grid is built from a list of Axis values and owns one of each.
//
// Node layout: a non-periodic axis [lo, hi] with n nodes includes both bounds
// (spacing (hi - lo) / (n - 1)); a periodic axis [lo, hi] with n nodes omits
// the duplicate node at hi (spacing (hi - lo) / n, node i at lo + i * spacing).

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace hjc::rt {

/// Most dimensions a grid may have.
inline constexpr int kMaxDims = 6;

/// One state axis as the user declares it.
struct Axis {
  std::string name;
  double lo = 0.0;
  double hi = 1.0;
  std::size_t nodes = 2;
  bool periodic = false;

  /// (hi - lo) / (nodes - 1), or (hi - lo) / nodes when periodic.
  double spacing() const;
  /// Coordinate of node i: lo + i * spacing().
  double coord(std::size_t i) const { return lo + static_cast<double>(i) * spacing(); }
  /// Every node's coordinate, computed in one place: the value files'
  /// /grid/points and the rows of a controller table (behaviour/) hold these
  /// same numbers, bit for bit (coord() inlined elsewhere may round its
  /// multiply-add differently).
  std::vector<double> points() const;
};

/// A multi-index (i_0, ..., i_{d-1}); entries past dims() are unused.
using MultiIndex = std::array<std::size_t, kMaxDims>;

/// Index space: node counts and row-major strides, last axis unit-stride.
class IndexBox {
 public:
  IndexBox() = default;
  explicit IndexBox(std::span<const std::size_t> shape);

  int dims() const { return dims_; }
  std::size_t extent(int axis) const { return shape_[static_cast<std::size_t>(axis)]; }
  /// Distance in the flat array between neighbours along `axis` (last axis: 1).
  std::size_t stride(int axis) const { return strides_[static_cast<std::size_t>(axis)]; }
  /// Number of nodes (product of extents).
  std::size_t size() const { return size_; }

  std::size_t flat(const MultiIndex& idx) const;
  MultiIndex multi(std::size_t flat) const;

 private:
  int dims_ = 0;
  std::array<std::size_t, kMaxDims> shape_{};
  std::array<std::size_t, kMaxDims> strides_{};
  std::size_t size_ = 0;
};

/// Physical space: lower bound and spacing per axis.
class PhysicalBox {
 public:
  PhysicalBox() = default;
  PhysicalBox(std::span<const double> lo, std::span<const double> spacing);

  double lo(int axis) const { return lo_[static_cast<std::size_t>(axis)]; }
  double spacing(int axis) const { return dx_[static_cast<std::size_t>(axis)]; }
  double coord(int axis, std::size_t i) const { return lo(axis) + static_cast<double>(i) * spacing(axis); }

 private:
  std::array<double, kMaxDims> lo_{};
  std::array<double, kMaxDims> dx_{};
};

/// How ghost nodes beyond an axis end are filled.
enum class AxisBoundary {
  extrapolate,  ///< linear extrapolation: v[-k] = v[0] + k (v[0] - v[1]), alike at the upper end
  periodic,     ///< wrap-around: v[-k] = v[n - k], v[n - 1 + k] = v[k - 1]
};

/// Width of the ghost layer every scheme may read (WENO5 needs 3).
inline constexpr std::size_t kGhostWidth = 3;

/// The box of a grid that one rank of a split solve holds (decomposition.hpp):
/// per axis, the whole grid's index of its first node (below 0 only on a split
/// periodic axis, where indices wrap), its node count, and whether each end is
/// a halo (filled from a neighbouring rank) rather than the grid's edge.
struct GridPart {
  std::array<long long, kMaxDims> origin{};
  std::array<std::size_t, kMaxDims> extent{};
  std::array<bool, kMaxDims> halo_lo{}, halo_hi{};
};

/// A Cartesian grid: axes, index space, physical space, boundary handling.
/// Throws std::invalid_argument for 0 or more than kMaxDims axes, fewer than
/// 2 nodes (4 on a periodic axis), or hi <= lo.
///
/// A part of a grid (Grid(axes, part)) is the box one rank holds: its
/// extents are the box's, axes() stay the whole grid's, and a node's
/// coordinates are those of the same node of the whole grid, bit for bit
/// (lo + i * spacing with i its index in the whole grid). An axis split
/// across ranks is not periodic within the part (its ends are halos).
class Grid {
 public:
  Grid() = default;
  explicit Grid(std::vector<Axis> axes);
  Grid(std::vector<Axis> axes, const GridPart& part);

  int dims() const { return index_.dims(); }
  const std::vector<Axis>& axes() const { return axes_; }
  const Axis& axis(int i) const { return axes_[static_cast<std::size_t>(i)]; }
  const IndexBox& index() const { return index_; }
  const PhysicalBox& physical() const { return physical_; }
  AxisBoundary boundary(int i) const { return boundary_[static_cast<std::size_t>(i)]; }

  std::size_t size() const { return index_.size(); }
  std::size_t extent(int i) const { return index_.extent(i); }
  std::size_t stride(int i) const { return index_.stride(i); }
  double spacing(int i) const { return physical_.spacing(i); }

  /// Node coordinates along axis i (extent(i) values).
  std::vector<double> coords(int i) const;
  /// Coordinates of the node with this flat index (dims() values written).
  void point(std::size_t flat, std::span<double> x) const;

  std::size_t flat(const MultiIndex& idx) const { return index_.flat(idx); }
  MultiIndex multi(std::size_t flat) const { return index_.multi(flat); }

  /// Whether this is a part of a larger grid (a rank's box).
  bool is_part() const { return is_part_; }
  /// The whole grid's index of node i along axis k (wrapped on a periodic axis).
  std::size_t global_index(int k, std::size_t i) const {
    if (!is_part_) return i;
    const auto n = static_cast<long long>(axes_[static_cast<std::size_t>(k)].nodes);
    const long long g = part_.origin[static_cast<std::size_t>(k)] + static_cast<long long>(i);
    return static_cast<std::size_t>(((g % n) + n) % n);
  }
  /// The whole grid's flat index of node `flat` of this grid (itself for a whole grid).
  std::size_t whole_flat(std::size_t flat) const;
  /// Coordinate of node i along axis k (the whole grid's node's).
  double coord(int k, std::size_t i) const { return physical_.coord(k, global_index(k, i)); }
  /// End `side` (0: low, 1: high) of axis k is a halo, not an edge of the grid.
  bool halo(int k, int side) const {
    const auto ku = static_cast<std::size_t>(k);
    return is_part_ && (side == 0 ? part_.halo_lo[ku] : part_.halo_hi[ku]);
  }
  /// The box within the whole grid (all zero origins and the extents for a whole grid).
  const GridPart& part() const { return part_; }

 private:
  std::vector<Axis> axes_;
  IndexBox index_;
  PhysicalBox physical_;
  std::array<AxisBoundary, kMaxDims> boundary_{};
  bool is_part_ = false;
  GridPart part_{};
};

}  // namespace hjc::rt
