#pragma once
// A stage's Hamiltonian over one block of nodes (blocks.hpp), for the row
// kernels (hamiltonian.hpp), when some coefficient varies along one axis
// only (Source::axis_field).
//
// The stage's RowHamiltonian points each field view at a whole-grid array
// that the kernels read at the block's offset. An axis field holds only its
// axis's values, which no offset reads right, so each thread keeps a copy of
// the Hamiltonian whose views this class sets for the block at hand:
//   * a whole-grid field: its array at the block's offset;
//   * an axis field along an axis k > m (m: the block plan's axis; every
//     block spans axes m+1.. whole, from index 0): the values spread over
//     one block once, the same for every block;
//   * an axis field along k <= m: one value over the whole block, spread
//     again only when the block's index along k changes.
// The kernels then run at offset 0 and compute exactly what they compute
// over a whole-grid array of the same values: a stage's answer does not
// change, bit for bit, and a coefficient of one axis costs len values per
// thread instead of 8 bytes per node.

#include "runtime/aligned.hpp"
#include "runtime/blocks.hpp"
#include "runtime/grid.hpp"
#include "runtime/hamiltonian.hpp"

#include <cstddef>
#include <span>
#include <vector>

namespace hjc::rt {

/// One axis field as the Hamiltonian's views see it: its values (the view's
/// data pointer) and its axis.
template <class T>
struct AxisValues {
  const T* values = nullptr;
  int axis = -1;
};

template <class T>
class BlockCoefficients {
 public:
  /// `h`: the stage's Hamiltonian, its field views at their arrays' starts;
  /// `axis_fields`: the views among them that are axis fields.
  BlockCoefficients(const RowHamiltonianT<T>& h, std::span<const AxisValues<T>> axis_fields, const Grid& grid,
                    const BlockPlan& plan);
  // the views point into this object's own Hamiltonian
  BlockCoefficients(const BlockCoefficients&) = delete;
  BlockCoefficients& operator=(const BlockCoefficients&) = delete;
  BlockCoefficients(BlockCoefficients&&) = default;
  BlockCoefficients& operator=(BlockCoefficients&&) = default;

  /// The Hamiltonian over the block at flat offset `off`, for the kernels
  /// at offset 0.
  const RowHamiltonianT<T>& at(std::size_t off);

 private:
  struct Bind {
    CoefViewT<T>* view = nullptr;
    const T* base = nullptr;  // the whole-grid array, or the axis's values
    int axis = -1;            // -1: a whole-grid field
    std::size_t stride = 0, extent = 0;
    AlignedVector<T> spread;  // axis field: its values over one block
    std::size_t spread_index = static_cast<std::size_t>(-1);  // k <= m: the index spread now
  };
  RowHamiltonianT<T> h_;
  std::vector<Bind> binds_;
  int m_ = -1;
};

/// Whether any of the stage's coefficient views is an axis field (otherwise
/// the stage's own Hamiltonian serves every block).
template <class T>
bool reads_axis_fields(const RowHamiltonianT<T>& h, std::span<const AxisValues<T>> axis_fields);

}  // namespace hjc::rt
