#pragma once
// coarse_solve: the error estimate's second and third solves. The plan is
// solved once more on the coarser grid (coarse_grid.hpp) and, where every
// axis can be coarsened again, a third time on the grid coarser again,
// before the main solve, and both are kept in memory (2^-d and 4^-d of the
// main grid's nodes, a half and a quarter of its time steps); each value
// array the main solve stores (every stage's snapshots, V(., 0)) then gets
// its error estimate from the coarse arrays at the same stage and time
// (error_estimate.hpp: the third grid gives the order observed at each
// node), as the main solve hands it over, by slabs on as many threads as
// the solve has (slab_estimate.hpp).

#include "compiler/model/model.hpp"
#include "compiler/plan/plan.hpp"
#include "compiler/settings.hpp"
#include "compiler/solution.hpp"

#include "runtime/parallel.hpp"

#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace hjc::estimate {

class CoarseReference {
 public:
  /// Solves `plan` on the coarser grid of `settings` with the same scheme,
  /// snapshot times and precision, and on the grid coarser again unless an
  /// axis is too small for it or that solve fails (then the estimate has
  /// order 1 everywhere);
  /// of `options` only the stop request and the progress (each report
  /// marked `coarse`) are used. Throws std::invalid_argument when an axis is
  /// too small for a coarser grid, SolveFailure as solve() does.
  CoarseReference(const Model& model, const Plan& plan, const ResolvedSettings& settings, const SolveOptions& options);

  /// e of stage `stage`'s value array at time t (`fine`, on the main grid).
  std::vector<double> stage_errors(std::size_t stage, double t, std::span<const double> fine) const;
  /// e of the answer V(., 0).
  std::vector<double> answer_errors(std::span<const double> fine) const;

  /// What the file records: the estimator and the coarse grid, in words, and its order.
  rt::ErrorEstimateInfo info() const;
  /// The coarser grid's axes.
  const std::vector<rt::Axis>& axes() const { return coarse_.axes(); }
  /// The third grid's axes; empty when the coarser grid cannot be coarsened again.
  std::vector<rt::Axis> coarser_axes() const { return coarser_ ? coarser_->axes() : std::vector<rt::Axis>{}; }
  /// Wall seconds of the coarse solves.
  double solve_seconds() const {
    return coarse_.stats.wall_seconds + (coarser_ ? coarser_->stats.wall_seconds : 0.0);
  }

 private:
  /// `coarse` and `coarser` the arrays of the same stage and time (`coarser` empty without a third grid).
  std::vector<double> errors(std::span<const double> coarse, std::span<const double> coarser,
                             std::span<const double> fine) const;

  Solution coarse_;
  std::optional<Solution> coarser_;
  // the estimate of each array runs on threads of its own, as many as the solve's, in one batch by slabs
  // (slab_estimate.hpp): it comes between the solve's steps, while the solve's threads wait
  std::unique_ptr<rt::ThreadPool> pool_;
  std::vector<rt::Axis> fine_;
  rt::Precision precision_;
};

/// A coarser grid of fewer nodes than this solves on one thread: the
/// drone's 61 x 61 (3,721 nodes) took 0.026 s with its 31 x 31 on one
/// thread, against 0.036 s on two (medians of 15 compiles); Air3D's
/// 26 x 20 x 25 (13,000) is faster on two (compiled alone: 0.107 s
/// against 0.129 s on one).
inline constexpr std::size_t kOneThreadNodes = 8192;

/// The settings of the coarse solve: `settings` on coarse_axes(), without
/// an error estimate of its own, on one thread below kOneThreadNodes nodes.
ResolvedSettings coarse_settings(const ResolvedSettings& settings);
/// The settings of the third solve, coarse_settings() of coarse_settings();
/// nullopt when an axis of the coarser grid is too small to coarsen again,
/// or when an axis of the third grid has fewer nodes than the scheme's
/// stencil reads (rt::stencil_reach: 7 for weno5).
std::optional<ResolvedSettings> coarser_settings(const ResolvedSettings& settings);

}  // namespace hjc::estimate
