#pragma once
// settings: what a caller asks a solve for (SolveOptions) merged over the
// spec's `solve` block into the settings the solve uses and the file records
// (ResolvedSettings), once per compile.

#include "compiler/lower/lower.hpp"
#include "compiler/model/model.hpp"
#include "runtime/communicator.hpp"
#include "runtime/grid.hpp"
#include "runtime/problem.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hjc {

/// What solve() reports while it runs (after every time step).
struct SolveProgress {
  std::size_t stage = 0;         // 0-based index of the running stage in the plan
  std::size_t stages = 0;        // stages in the plan
  std::size_t group_size = 1;    // stages integrated in lockstep with it
  double t = 0, t0 = 0, t1 = 0;  // current time and the slice (t runs from t1 down to t0)
  std::size_t steps = 0;         // steps of this stage (group) so far
  std::size_t total_steps = 0;   // steps of the whole solve so far
  double elapsed_seconds = 0;    // since solve() started
  std::size_t nodes = 0;         // grid nodes
  double fraction_done = 0;      // of the whole solve, by simulated time (slice lengths)
  bool stage_done = false;       // the stage (group) just finished (one call per stage)
  double stage_seconds = 0;      // wall time of the finished stage (group)
  bool coarse = false;           // the error estimate's solve on the coarser grid (it runs first)
};

/// Solver settings for solve(). Unset fields come from the spec's `solve`
/// block for this spec, then from the defaults (WENO5, TVD-RK3, CFL 0.75,
/// double precision). With neither `single_precision` nor the spec's `store`
/// set, the file stores V in the precision it was computed in.
/// Members all have defaults, so designated initializers such as
/// `SolveOptions{.threads = 2}` compile without -Wmissing-field-initializers.
struct SolveOptions {
  int threads = 0;                       // 0: the spec's `threads` setting, else every hardware thread
  std::optional<rt::Scheme> scheme{};
  std::optional<int> rk_order{};         // 1, 2, 3
  std::optional<double> cfl{};
  std::optional<std::size_t> nodes{};    // every axis
  std::map<std::string, std::size_t> axis_nodes{};  // per axis (wins over `nodes`)
  std::uint64_t max_memory_bytes = 0;    // 0: the machine's physical memory
  /// The snapshot rule. Either given replaces the spec's `output ... at` /
  /// `every` (both given: the union; an empty list alone: no snapshots but
  /// each stage's t0); none anywhere: the default rule, every H /
  /// default_snapshots_per_horizon (H: the spec's horizon).
  std::optional<std::vector<double>> output_times{};  // listed times (absolute)
  std::optional<double> output_every{};               // every stage: multiples of it in its slice, t0 and t1
  std::optional<bool> single_precision{};             // float32 value arrays in the file (else the spec's `store`)
  std::optional<rt::Precision> precision{};           // what V is computed in (else the spec's `precision`)
  /// Also solve the plan on a coarser grid (about half the nodes per axis)
  /// and estimate each node's error of every value array from the two
  /// (estimate/error_estimate.hpp; else the spec's `error estimate`). Not
  /// in a distributed solve.
  std::optional<bool> error_estimate{};
  /// How the stages of unbounded windows [a, inf) converge (else the spec's
  /// `converge`, `converge_window`, `converge_max_time`, else
  /// ConvergeSettings' defaults): the largest change of V over one window
  /// at which a stage has converged, the window (solve time), and the
  /// longest it may take.
  std::optional<double> converge_tolerance{};
  std::optional<double> converge_window{};
  std::optional<double> converge_max_time{};
  std::optional<double> converge_band{};  // the tolerance holds where |V| <= band (else every node)
  std::function<void(const SolveProgress&)> progress{};
  /// Asked between time steps; true stops the solve (SolveFailure "interrupted").
  /// In a distributed solve every rank stops at the same step when any asks.
  std::function<bool()> stop_requested{};
  /// A distributed solve: every rank of the communicator calls solve() (and
  /// save()) with the same arguments; each holds and writes its box of the
  /// grid, and the values are bitwise those of one process. From
  /// hjc::mpi::communicator() (<hjc/mpi.hpp>); null or one rank: one process.
  std::shared_ptr<const rt::Communicator> communicator{};
  /// How many ranks split each axis (one count per axis, product = ranks);
  /// empty: chosen to send the fewest halo nodes (rt::choose_ranks_per_axis).
  std::vector<int> ranks_per_axis{};
  /// The value file to write as the solve goes ("": none; save() writes one
  /// afterwards). Each snapshot is written when it is computed and is not
  /// kept in memory: the returned Solution then holds V(., 0) and the
  /// stages' layout, and Solution::load(output_file) reads the snapshots
  /// back. The file appears atomically when the solve is done; a failed or
  /// interrupted solve leaves none (and an older file of that name intact).
  /// In a distributed solve every rank writes its box, collectively.
  std::string output_file{};
};

/// The default snapshot rule when neither the spec nor the options say:
/// `every H / 40`, H the spec's horizon (docs/value-file.md: what it costs).
inline constexpr int default_snapshots_per_horizon = 40;

/// What a spec's `solve` block (and the CLI's defaults) say, after merging
/// with SolveOptions: the settings solve() uses and writes into the file.
struct ResolvedSettings {
  rt::SolverSettings solver;
  std::vector<double> output_times;        // absolute times, ascending
  std::optional<double> output_every;      // the `every` step (the default rule's too)
  std::string output_rule;                 // the snapshot rule in words (for the file and the summary)
  bool single_precision = false;           // float32 value arrays in the file (solver.precision: what V is computed in)
  std::vector<rt::Axis> axes;              // the grid, node overrides applied
  std::string output_path;                 // the solve block's `output "path"` ("" if none)
  bool error_estimate = false;             // also solve on the coarser grid and store e beside V
  ConvergeSettings converge;               // the stages of unbounded windows
};

/// Merges `options` over the spec's `solve` block for `spec` (throws
/// DiagnosticError for a bad setting in the block, std::invalid_argument for
/// a bad option, e.g. an unknown axis in axis_nodes).
ResolvedSettings resolve_settings(const Model& model, const std::string& spec, const SolveOptions& options);

/// The settings as JSON (what the file's settings_json attribute holds).
std::string settings_json(const ResolvedSettings& s);

}  // namespace hjc
