#pragma once
// solve_block: a spec file's `solve` blocks as settings, and their vocabulary.
//
// The names a `solve` block may use (schemes, from the runtime's one table
// rt::scheme_names(); integrators, dissipations, thread counts) are read
// here and nowhere else: validate() reports a name
// these functions do not know (its one wording per mistake), the model
// builder turns each validated block into a SolveBlock, and resolve_settings
// (api.hpp) merges the blocks with the caller's SolveOptions. Nothing reads
// the syntax tree of a solve block again after the model is built.

#include "compiler/model/constant.hpp"
#include "grammar/ast.hpp"
#include "grammar/source.hpp"
#include "runtime/problem.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hjc {

/// A name of rt::scheme_names() (`upwind1`, `eno2`, `eno3`, `weno5`).
std::optional<rt::Scheme> scheme_named(std::string_view name);
/// `rk1` (or `euler`), `rk2`, `rk3` -> 1, 2, 3.
std::optional<int> integrator_named(std::string_view name);
/// `global` / `global_lf`, `local` / `local_lf`.
std::optional<rt::Dissipation> dissipation_named(std::string_view name);
/// A positive integer thread count.
std::optional<int> threads_from(std::string_view text);
/// `single` -> true (float32 value arrays), `double` -> false.
std::optional<bool> store_single_named(std::string_view name);
/// `single` -> float32, `double` -> float64: what V is computed in.
std::optional<rt::Precision> precision_named(std::string_view name);
/// `error estimate` -> true (solve on a coarser grid too and store e beside V), `error none` -> false.
std::optional<bool> error_estimate_named(std::string_view name);
/// A finite number > 0 (`converge 1e-4`, `converge_window 0.5`).
std::optional<double> positive_number_from(std::string_view text);
/// The free-form settings a block may hold (`threads 4`): the known keys.
const std::vector<std::string_view>& solve_setting_keys();

/// An output time of a block, with where it is written (for diagnostics).
struct OutputTime {
  double t = 0;
  SourceSpan span;
};

/// One validated `solve` block: what it sets (unset: it says nothing).
struct SolveBlock {
  std::string spec;  // "" : every spec
  std::optional<rt::Scheme> scheme;
  std::optional<int> rk_order;
  std::optional<double> cfl;
  std::optional<rt::Dissipation> dissipation;
  std::optional<int> threads;
  std::string output_path;                         // the last `output "path"` ("" none)
  std::optional<std::vector<OutputTime>> output_times;  // set by an `output ... at` clause
  std::optional<OutputTime> output_every;               // set by an `output ... every dt` clause (t = dt)
  std::optional<bool> single_precision;                 // `store single` / `store double`
  std::optional<rt::Precision> precision;               // `precision single` / `precision double`
  std::optional<bool> error_estimate;                   // `error estimate` / `error none`
  std::optional<double> converge_tolerance;             // `converge 1e-4`
  std::optional<double> converge_window;                // `converge_window 1`
  std::optional<double> converge_max_time;              // `converge_max_time 100`
  std::optional<double> converge_band;                  // `converge_band 1`
  SourceSpan span;
};

/// The block as settings; `block` has passed validate() (a name it does not
/// know is an internal error, std::logic_error). Output times are folded
/// with `constants` (the file's params and lets).
SolveBlock build_solve_block(const ast::Solve& block, const ConstantLookup& constants);

}  // namespace hjc
