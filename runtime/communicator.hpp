#pragma once
// What a distributed solve needs from the ranks it runs on, with no MPI type
// in sight: the solver, the compiler and the value-file writer see only this
// interface; runtime/mpi/ implements it over an MPI communicator.
//
// Every call is collective over the communicator's ranks (each rank calls it,
// in the same order, with the same sizes) and is made from the thread that
// called solve_group (MPI_THREAD_FUNNELED).

#include "runtime/decomposition.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace hjc::rt {

/// Fills the halo layers of node arrays of one rank's part of a grid from
/// the neighbouring ranks (Decomposition: what is owned, what is a halo).
class HaloExchange {
 public:
  virtual ~HaloExchange() = default;
  /// Overwrites every halo node of `values` (part.size() elements of
  /// `element_bytes` bytes: 8 double, 4 float, 1 byte) with its owner's value.
  /// Axes are exchanged in turn, each axis's messages spanning the halos
  /// of the axes before it, so corner halos arrive too. Non-blocking sends
  /// and receives to both neighbours of an axis at once.
  virtual void exchange(void* values, std::size_t element_bytes) = 0;
  /// exchange() in steps, so that work can go on in between: start() posts
  /// the messages of the first split axis (axes in increasing order);
  /// advance() waits for the axis in flight and posts the next one's (false,
  /// with nothing posted, after the last); finish() waits for the axis in
  /// flight and exchanges the rest. An axis's send layers must be final
  /// when its messages are posted, and its halo layers are not to be read
  /// or written while they travel.
  virtual void start(void* values, std::size_t element_bytes) = 0;
  virtual bool advance() = 0;
  virtual void finish() = 0;
  /// Lets the started messages progress (MPI tests them); cheap.
  virtual void poll() = 0;
  /// Bytes sent per exchange of a double array (both directions, all axes).
  virtual std::size_t bytes_per_exchange() const = 0;
  /// Seconds spent in exchange() so far.
  virtual double seconds() const = 0;
};

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Element-wise minimum / maximum over the ranks, in place.
  virtual void min(std::span<double> values) const = 0;
  virtual void max(std::span<double> values) const = 0;
  /// Sums over the ranks, in place.
  virtual void sum(std::span<std::uint64_t> values) const = 0;
  /// Whether any rank says true.
  bool any(bool mine) const {
    double v = mine ? 1.0 : 0.0;
    max(std::span<double>(&v, 1));
    return v != 0.0;
  }
  /// `text` as rank `root` has it, on every rank.
  virtual void broadcast(std::string& text, int root) const = 0;
  /// The halo exchange of `d` (a Cartesian topology of d.ranks over this
  /// communicator, periodic axes wrapping).
  virtual std::unique_ptr<HaloExchange> halos(const Grid& part, const Decomposition& d) const = 0;
  /// The MPI_Comm (as a pointer to it), for parallel HDF5; nullptr when none.
  virtual const void* native() const = 0;
};

/// A rank's share of a distributed solve, as SolverSettings carries it: the
/// communicator, how the grid is split, and the halo exchange of this
/// rank's part.
struct Subdomain {
  std::shared_ptr<const Communicator> comm;
  Decomposition layout;
  Grid whole;  ///< the whole grid (messages name its nodes)
  Grid part;   ///< this rank's box with its halos (what the solver runs on)
  std::shared_ptr<HaloExchange> halos;
  /// The whole grid's flat index of node i of the part, or npos for a halo node.
  std::size_t owned_global_index(std::size_t i) const;
};

/// The subdomain of this rank when `ranks_per_axis` (empty: chosen,
/// choose_ranks_per_axis) splits `whole` over `comm`'s ranks.
std::shared_ptr<const Subdomain> make_subdomain(std::shared_ptr<const Communicator> comm, const Grid& whole,
                                                std::span<const int> ranks_per_axis = {});

}  // namespace hjc::rt
