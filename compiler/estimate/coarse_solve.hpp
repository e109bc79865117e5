#pragma once
// coarse_solve: the error estimate's second solve. The plan is solved once
// more on the coarser grid (coarse_grid.hpp), before the main solve, and
// kept in memory (2^-d of the main grid's nodes, half its time steps); each
// value array the main solve stores (every stage's snapshots, V(., 0)) then
// gets its error estimate from the coarse array at the same stage and time
// (error_estimate.hpp), as the main solve hands it over.

#include "compiler/model/model.hpp"
#include "compiler/plan/plan.hpp"
#include "compiler/settings.hpp"
#include "compiler/solution.hpp"

#include <span>
#include <vector>

namespace hjc::estimate {

class CoarseReference {
 public:
  /// Solves `plan` on the coarser grid of `settings` with the same scheme,
  /// snapshot times and precision; of `options` only the stop request and
  /// the progress (each report marked `coarse`) are used. Throws
  /// std::invalid_argument when an axis is too small for a coarser grid,
  /// SolveFailure as solve() does.
  CoarseReference(const Model& model, const Plan& plan, const ResolvedSettings& settings, const SolveOptions& options);

  /// e of stage `stage`'s value array at time t (`fine`, on the main grid).
  std::vector<double> stage_errors(std::size_t stage, double t, std::span<const double> fine) const;
  /// e of the answer V(., 0).
  std::vector<double> answer_errors(std::span<const double> fine) const;

  /// What the file records: the estimator and the coarse grid, in words, and its order.
  rt::ErrorEstimateInfo info() const;
  /// The coarser grid's axes.
  const std::vector<rt::Axis>& axes() const { return coarse_.axes(); }
  /// Wall seconds of the coarse solve.
  double solve_seconds() const { return coarse_.stats.wall_seconds; }

 private:
  std::vector<double> errors(std::span<const double> coarse, std::span<const double> fine) const;

  Solution coarse_;
  std::vector<rt::Axis> fine_;
  rt::Precision precision_;
};

/// The settings of the coarse solve: `settings` on coarse_axes(), without
/// an error estimate of its own.
ResolvedSettings coarse_settings(const ResolvedSettings& settings);

}  // namespace hjc::estimate
