// coarse_solve: the error estimate's solve on the coarser grid (see coarse_solve.hpp).
#include "compiler/estimate/coarse_solve.hpp"

#include "compiler/estimate/coarse_grid.hpp"
#include "compiler/estimate/error_estimate.hpp"
#include "compiler/solve.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hjc::estimate {

ResolvedSettings coarse_settings(const ResolvedSettings& settings) {
  ResolvedSettings c = settings;
  c.axes = coarse_axes(settings.axes);
  c.error_estimate = false;
  c.output_path.clear();
  return c;
}

CoarseReference::CoarseReference(const Model& model, const Plan& plan, const ResolvedSettings& settings,
                                 const SolveOptions& options)
    : fine_(settings.axes), precision_(settings.solver.precision) {
  SolveOptions o;
  o.stop_requested = options.stop_requested;
  if (options.progress)
    o.progress = [report = options.progress](const SolveProgress& p) {
      SolveProgress q = p;
      q.coarse = true;
      report(q);
    };
  coarse_ = solve(model, plan, coarse_settings(settings), o);
}

std::vector<double> CoarseReference::errors(std::span<const double> coarse, std::span<const double> fine) const {
  const auto carried = prolong(coarse_.axes(), coarse, fine_);
  return estimate_error(fine_, fine, carried, precision_);
}

std::vector<double> CoarseReference::stage_errors(std::size_t stage, double t, std::span<const double> fine) const {
  const auto& stages = coarse_.data().stages;
  if (stage >= stages.size()) throw std::logic_error(fmt::format("error estimate: no stage {} on the coarser grid", stage));
  for (const auto& sn : stages[stage].snapshots)
    if (std::abs(sn.time - t) <= 1e-9 * std::max(1.0, std::abs(t))) return errors(sn.values, fine);
  throw std::logic_error(fmt::format("error estimate: stage {} has no snapshot at t = {} on the coarser grid", stage, t));
}

std::vector<double> CoarseReference::answer_errors(std::span<const double> fine) const {
  return errors(coarse_.data().answer.values, fine);
}

rt::ErrorEstimateInfo CoarseReference::info() const {
  std::vector<std::string> nodes;
  for (const auto& a : coarse_.axes()) nodes.push_back(fmt::to_string(a.nodes));
  rt::ErrorEstimateInfo i;
  i.order = kOrder;
  i.method = fmt::format(
      "Richardson (order {:g}) against the same plan solved on a {} grid: e = max({:g} x closing over 3^d nodes of "
      "|V - V_coarse|, {:g} x the rise of V toward a non-periodic edge within {:g} nodes of it); docs/accuracy.md",
      kOrder, fmt::join(nodes, " x "), kSafety, kEdgeRise, kEdgeNodes);
  return i;
}

}  // namespace hjc::estimate
