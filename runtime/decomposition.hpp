#pragma once
// How a grid is split over the ranks of a distributed solve: a Cartesian
// array of ranks (ranks_per_axis, as MPI_Cart_create lays them out: rank r
// has row-major coordinates, the last axis fastest), each owning a box of
// nodes, plus the halo layers its stencils read from its neighbours.
//
// Owned boxes: axis k's n nodes are cut into p_k runs as evenly as possible
// (the first n mod p_k runs one node longer: 41 over 3 is 14, 14, 13). A
// rank holds its run and kGhostWidth halo layers on each side that meets
// another rank's run (both sides on a split periodic axis, where the runs
// wrap around). Every node a rank holds is a node of the whole grid, with
// the whole grid's coordinates (Grid::part).
//
// Pure: no MPI here (runtime/mpi/ talks to MPI; communicator.hpp is the
// interface the solver sees).

#include "runtime/grid.hpp"

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace hjc::rt {

struct Decomposition {
  int dims = 0;
  std::array<int, kMaxDims> ranks{};    ///< ranks per axis (1: not split)
  std::array<int, kMaxDims> coords{};   ///< this rank's position in the array of ranks
  std::array<std::size_t, kMaxDims> begin{}, count{};  ///< its owned nodes: [begin, begin + count) per axis
  std::array<std::size_t, kMaxDims> halo_lo{}, halo_hi{};  ///< halo layers it holds below and above them
  std::array<bool, kMaxDims> periodic{};  ///< the axis wraps (MPI_Cart_create's `periods`)

  int rank_count() const;
  bool split() const { return rank_count() > 1; }
  /// The nodes this rank owns.
  std::size_t owned_nodes() const;
  /// The rank's box with its halos, as a part of `whole` (Grid::part).
  GridPart part() const;
  /// "2 x 1 x 1" (ranks per axis).
  std::string shape() const;
};

/// The most ranks an axis of n nodes can be split into: every run must
/// hold at least the halo's width (kGhostWidth) so that a halo comes from
/// one neighbour.
std::size_t max_ranks_on_axis(std::size_t nodes);

/// The array of ranks for `ranks` ranks on `whole`: the factorization of
/// `ranks` into per-axis counts that minimizes the halo nodes (the most
/// exchanged per step), ties to splitting the outer axes (slabs along axis 0
/// first: contiguous in memory). Throws std::invalid_argument when no split
/// keeps kGhostWidth nodes per run.
std::array<int, kMaxDims> choose_ranks_per_axis(const Grid& whole, int ranks);

/// Checks a requested array of ranks (--ranks-per-axis): one entry per axis,
/// product `ranks`, every run at least kGhostWidth nodes. Throws
/// std::invalid_argument saying what is wrong.
void check_ranks_per_axis(const Grid& whole, std::span<const int> ranks_per_axis, int ranks);

/// Rank `rank`'s box in the array `ranks_per_axis` over `whole`.
Decomposition decompose(const Grid& whole, std::span<const int> ranks_per_axis, int rank);

/// The node run [begin, begin + count) of part p of n nodes cut into `parts`.
void axis_run(std::size_t n, int parts, int p, std::size_t& begin, std::size_t& count);

/// The owned values of a node array of the rank's part (the halos dropped),
/// row-major over the owned box.
std::vector<double> owned_values(const Decomposition& d, const Grid& part, std::span<const double> values);

}  // namespace hjc::rt
