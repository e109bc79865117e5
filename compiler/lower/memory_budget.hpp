#pragma once
// memory_budget: what a solve of a plan needs in memory, and the one wording
// of "that is more than there is" (solve() refuses with it, `hjc check` and
// `hjc plan` warn with it, `hjc compile` adds which flags change it).

#include "compiler/model/model.hpp"
#include "compiler/plan/plan.hpp"
#include "grammar/source.hpp"
#include "runtime/grid.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hjc {

struct ResolvedSettings;

/// Bytes a solve of `plan` at these settings needs at least (value arrays,
/// working buffers, snapshots kept for the file), computed without allocating.
/// `part_nodes`: the nodes of one rank's part of the grid, halos included,
/// in a distributed solve (the estimate is then per rank); 0: the whole grid.
/// `streamed`: the snapshots are written to the file as they are computed
/// (SolveOptions::output_file), so only each stage's V(., t0) is kept.
/// `model`: also the dynamics' coefficient fields of the unit that has the
/// most (in single precision with their float copies), from the lowered
/// plan: a 6-D model with state- or angle-dependent coefficients holds
/// several grid arrays of them.
std::uint64_t estimate_solve_bytes(const Plan& plan, const ResolvedSettings& settings, std::size_t part_nodes = 0,
                                   bool streamed = false, const Model* model = nullptr);

/// The limit a solve runs under: `max_memory_bytes`, else the machine's
/// physical memory (0: unknown, no limit).
std::uint64_t memory_limit(std::uint64_t max_memory_bytes);

/// "s needs about 4.00 TiB on a 1000 x 1000 grid (1 stage), more than this
/// machine's memory (15.6 GiB)" when the solve needs more than the limit;
/// nullopt when it fits.
std::optional<std::string> memory_shortfall(const Plan& plan, const ResolvedSettings& settings,
                                            std::size_t part_nodes = 0, bool streamed = false,
                                            const Model* model = nullptr);

/// memory_shortfall() of the spec's own settings (its `solve` blocks, the
/// declared grid) as a warning at the state block, for `hjc check` / `plan`.
std::optional<Diagnostic> memory_warning(const Model& model, const Plan& plan);

}  // namespace hjc
