#pragma once
// The library's entry points: spec text -> SpecFile -> Model -> Plan ->
// Solution. The `hjc` CLI is a thin client of exactly these functions.
//
//   hjc::SpecFile ast   = hjc::parse_file("specs/drone.stl").take();  // throws DiagnosticError
//   hjc::Model    model = hjc::build_model(ast);
//   hjc::Plan     plan  = hjc::plan(model, "comm_or_land");
//   hjc::Solution sol   = hjc::solve(model, plan, hjc::SolveOptions{.threads = 2});
//   double v = sol.value({-5.0, 0.0}, /*t=*/0.0);
//
// parse_file / parse_string (grammar/parse.hpp) return a ParseResult;
// `.take()` gives the SpecFile or throws DiagnosticError. check and plan
// throw DiagnosticError (render() prints them with carets); solve throws
// SolveFailure for resource and numerical errors (memory over the limit,
// NaN in a field, interrupted).

#include "compiler/build/build_model.hpp"
#include "compiler/model/model.hpp"
#include "compiler/plan/plan.hpp"
#include "compiler/plan/planner.hpp"
#include "compiler/settings.hpp"
#include "compiler/solution.hpp"
#include "grammar/ast.hpp"
#include "grammar/parse.hpp"
#include "grammar/source.hpp"

#include <cstddef>
#include <stdexcept>

namespace hjc {

using SpecFile = ast::SpecFile;

/// A resource or numerical failure of solve(): the message names the stage
/// (1-based, as `hjc plan` prints it) and the figure where memory is concerned.
class SolveFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  bool interrupted = false;
  bool memory = false;  // refused before allocating: the message is memory_shortfall()'s
};

/// Solves every stage of `plan` in order (lockstep groups together) and
/// assembles the Solution: V(., 0), each stage's value at its t0 and at the
/// output times, metadata for the file (spec text, plan JSON, settings).
Solution solve(const Model& model, const Plan& plan, const SolveOptions& options = {});
/// The same with the settings resolved already (resolve_settings of these
/// options): `options` then gives only the callbacks.
Solution solve(const Model& model, const Plan& plan, const ResolvedSettings& settings, const SolveOptions& options);

}  // namespace hjc
