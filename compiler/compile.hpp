#pragma once
// compile: what `hjc compile` does, as one library call, and the rules it
// follows (which spec, where the file goes, what to warn about, how to sum
// up the answer), each a function a library user can call alone.
//
//   hjc::CompileRequest request{.spec_file = "reach.stl"};
//   hjc::Compiled c = hjc::compile(request);     // writes reach.h5
//   c.summary.v_min, c.summary.v_max, c.summary.positive_share
//
// Errors: DiagnosticError (the spec text; render() shows carets),
// std::invalid_argument (the request: options, spec choice, output path),
// SolveFailure (memory, NaN, interrupted), rt::ValueFileError (writing).

#include "compiler/solve.hpp"
#include "compiler/model/model.hpp"
#include "compiler/plan/plan.hpp"
#include "compiler/plan/planner.hpp"
#include "compiler/solution.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace hjc {

struct CompileRequest {
  std::string spec_file{};   // the .stl file
  std::string spec{};        // "": the file's only spec (default_spec)
  std::string output{};      // "": output_path's rule
  /// false: solve only, write no file (Compiled::output_path is then where
  /// the file would have gone; summary.file_bytes is 0). For callers that
  /// keep the Solution in memory and save() it themselves, or not at all.
  bool write_file = true;
  /// Replace a read-only file at the output path (rt::output_target: a
  /// device or a folder is never replaced; a link is written through).
  bool force = false;
  PlanOptions plan{};
  SolveOptions solve{};      // settings over the spec's `solve` blocks, progress, stop
  /// Called once, before solving, with all but the solution and the summary
  /// (a CLI prints the warnings then, and notes where the file will go).
  std::function<void(const struct Compiled&)> before_solve{};
};

/// The error estimate of V(., 0) in figures (a compile with an error estimate).
struct ErrorSummary {
  double max = 0, median = 0;   // of e over the grid's nodes
  double uncertain_share = 0;   // of the nodes, |V| <= e: the sign is not settled at this resolution
  std::vector<std::size_t> coarse_nodes;  // the coarser grid it compared with
  std::vector<std::size_t> coarser_nodes; // the one coarser again, for the observed order (empty: none, order 1)
  double coarse_seconds = 0;    // wall time of the coarse solves (that grid and, for the observed order, the one coarser again)
};

/// The answer V(., 0) in figures.
struct Summary {
  double v_min = 0, v_max = 0;
  double positive_share = 0;  // of the grid nodes, V > 0
  std::size_t nodes = 0;
  bool bound = false;         // a sound under-approximation (--bound under)
  std::size_t snapshots = 0;  // value arrays in the file: V(., 0) and every stage's snapshots
  std::uint64_t data_bytes = 0;  // those arrays as uncompressed float64
  std::uint64_t file_bytes = 0;  // the file written
  std::optional<ErrorSummary> error;  // with an error estimate
};

struct Compiled {
  Model model;
  Plan plan;
  ResolvedSettings settings;
  /// With a file written, the snapshots went to it as they were computed:
  /// the solution holds V(., 0) and the layout (Solution::streamed_to();
  /// Solution::load(output_path) has them all).
  Solution solution;
  std::string output_path;            // the file written
  Summary summary;
  std::vector<Diagnostic> warnings;   // the spec's, the plan's and the settings'
};

/// Parses, builds, plans, solves `request.spec_file` and writes the value
/// file (unless `request.write_file` is false).
Compiled compile(const CompileRequest& request);

/// The spec to compile when none is named: the file's only one (throws
/// std::invalid_argument naming the choices when there are none or several).
std::string default_spec(const Model& model);

/// Where the value file goes: `requested` when given, else the solve block's
/// `output` (relative to the spec file's folder), else the spec file with .h5.
std::string output_path(const std::string& spec_file, const std::string& block_output, const std::string& requested);

/// Throws std::invalid_argument when `path` cannot be written (no such
/// folder, no permission, a folder, the spec file itself).
void check_writable(const std::string& path, const std::string& spec_file);

/// A warning at the `output ... at` clause for every output time after the
/// end of the plan (nothing is stored there).
std::vector<Diagnostic> output_time_warnings(const Model& model, const Plan& plan, const ResolvedSettings& settings);

/// V's range and the share of the grid where V > 0.
Summary summarize(const Solution& solution);

/// The verdict of a value: "satisfiable" (V > 0), "unsatisfiable" (V < 0),
/// "boundary" (V = 0), or "unknown" (V <= 0 of an under-approximation).
std::string verdict(double value, bool bound);

/// The verdict of a value with its error estimate e: "satisfiable" (V > e),
/// "unsatisfiable" (V < -e), "uncertain" (|V| <= e: the sign is not settled
/// at this resolution), or "unknown" (V <= e of an under-approximation).
std::string verdict(double value, double error, bool bound);

/// How much finer per axis a grid should settle an uncertain sign, from
/// e ~ h^p: (e / |V|)^(1/p) (at least 1); +inf when V = 0.
double refinement_factor(double value, double error, double order);

}  // namespace hjc
