#pragma once
// Byte sizes as users write them ("512M", "8G", "1.5GiB") and as hjc prints
// them, the memory this machine has, what a solve will need, and the one
// message that refuses a solve over the limit.

#include "runtime/grid.hpp"
#include "runtime/problem.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace hjc::rt {

/// Parses "123", "512K", "512M", "8G", "1T" (also "KB"/"KiB"/"MiB"/..., any
/// case; fractions allowed: "1.5G"). Binary multiples (1K = 1024). Returns
/// nullopt for anything else, negative numbers and overflow.
std::optional<std::uint64_t> parse_byte_size(std::string_view text);

/// "1.50 GiB", "512.00 MiB", "900 B".
std::string format_bytes(std::uint64_t bytes);

/// Physical memory of this machine in bytes (0 when unknown).
std::uint64_t physical_memory_bytes();

/// Bytes the solver will hold for this group: value arrays and Runge-Kutta
/// buffers, fields it is given and buffers for time-dependent sources,
/// snapshots, per-thread scratch.
std::uint64_t estimate_memory_bytes(const Grid& grid, std::span<const Stage> group,
                                    const SolverSettings& settings);

/// The same from counts alone, before any field is built (the compiler can
/// refuse a plan before evaluating expressions over a huge grid).
struct MemoryCounts {
  std::size_t stages = 1;       ///< stages solved together (a lockstep group)
  std::size_t fields = 0;       ///< field and time_field sources (coefficients, tubes, terminal), all stages
  std::size_t coefficient_fields = 0;  ///< of those, the coefficients (a float solver keeps a float copy of each)
  /// Tubes that are fields of some axes (sub_field): the doubles they hold,
  /// all stages; with any, each thread also spreads two blocks of them.
  std::size_t sub_field_values = 0;
  std::size_t sub_fields = 0;
  std::size_t snapshots = 0;    ///< distinct output times, summed over the stages
  /// Of the stages, those whose target or constraint changes in time (their
  /// edge bounds keep the tubes' running maxima: edge_bounds_doubles); at most `stages`.
  std::size_t changing_tubes = static_cast<std::size_t>(-1);  ///< default: all of them
  /// Of the others, those whose terminal is a constant: their edge bounds
  /// recompute the ceilings per block and keep no face arrays.
  std::size_t lazy_edges = 0;
  /// Of the others, those whose terminal comes with traced ghosts (a lazy
  /// stage's value, edge_bounds.hpp) where they pay: their ceilings are
  /// stored on every axis but the blocks' axis m, whose terminal face layers
  /// they keep instead (traced_stored_axes).
  std::size_t traced_edges = 0;
  /// Of the fields, the stages' terminals; `terminals_released`: the solver
  /// frees them before it allocates the RK buffers (it owns the stages), so
  /// the two are never held at once.
  std::size_t terminal_fields = 0;
  bool terminals_released = false;
};
std::uint64_t estimate_memory_bytes(const Grid& grid, const MemoryCounts& counts, const SolverSettings& settings);

/// Where the bytes of a solve go (estimate_memory_bytes is their sum): V and
/// its Runge-Kutta buffers, the fields its sources hold (tubes, terminal,
/// coefficients; in single precision also the coefficients' float copies),
/// the local bounds' masks, the edge bounds, the snapshots handed back, and
/// the threads' block scratch.
struct MemoryBreakdown {
  std::uint64_t values = 0, fields = 0, masks = 0, edges = 0, snapshots = 0, scratch = 0;
  /// Bytes of the fields (the terminals) freed before the RK buffers are
  /// allocated, up to the buffers' size: never held together with them.
  std::uint64_t released = 0;
  std::uint64_t total() const { return values + fields + masks + edges + snapshots + scratch - released; }
  /// "V and RK buffers 24 B, fields 16 B, masks 2 B, edges 0.6 B, snapshots 8 B, scratch 0.4 B per node".
  std::string per_node(std::size_t nodes) const;
};
MemoryBreakdown memory_breakdown(const Grid& grid, const MemoryCounts& counts, const SolverSettings& settings);
/// `terminals_released`: the solver owns the stages (solve_group of a
/// std::vector&&) and frees their terminals before the RK buffers.
MemoryBreakdown memory_breakdown(const Grid& grid, std::span<const Stage> group, const SolverSettings& settings,
                                 bool terminals_released = false);

/// The limit a solve is held to: `max_memory_bytes`, or physical memory when
/// that is 0 (0: unknown, no limit).
std::uint64_t memory_limit(std::uint64_t max_memory_bytes);

/// The refusal of a solve that needs `need` bytes over `limit` on `nodes`
/// grid nodes (one wording for the library, the CLI and the runtime).
std::string memory_refusal(std::uint64_t need, std::uint64_t limit, std::size_t nodes);

}  // namespace hjc::rt
