// coarse_solve: the error estimate's solve on the coarser grid (see coarse_solve.hpp).
#include "compiler/estimate/coarse_solve.hpp"

#include "compiler/estimate/coarse_grid.hpp"
#include "compiler/estimate/error_estimate.hpp"
#include "compiler/estimate/morphology.hpp"
#include "compiler/estimate/observed_order.hpp"
#include "compiler/estimate/slab_estimate.hpp"
#include "compiler/solve.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hjc::estimate {

namespace {

std::string grid_text(const std::vector<rt::Axis>& axes) {
  std::vector<std::string> nodes;
  for (const auto& a : axes) nodes.push_back(fmt::to_string(a.nodes));
  return fmt::format("{}", fmt::join(nodes, " x "));
}

}  // namespace

ResolvedSettings coarse_settings(const ResolvedSettings& settings) {
  ResolvedSettings c = settings;
  c.axes = coarse_axes(settings.axes);
  c.error_estimate = false;
  c.output_path.clear();
  // an unbounded window converges to the tolerance at the grid's own precision: a grid of twice the spacing has
  // about twice the error (first order, the least of its schemes), and its V may keep moving by more than the finer
  // grid's tolerance where that one has settled (Air3D forever: 0.0014 on 26 x 20 x 25 after 60 s, against 0.001)
  c.converge.tolerance *= 2;
  // a grid this small solves faster on one thread than on several that meet at every step (the same values: the
  // solver's are bitwise the same for any count)
  if (rt::node_count(c.axes) < kOneThreadNodes) c.solver.threads = 1;
  return c;
}

std::optional<ResolvedSettings> coarser_settings(const ResolvedSettings& settings) {
  const ResolvedSettings c = coarse_settings(settings);
  try {
    ResolvedSettings third = coarse_settings(c);
    // a third grid narrower than the scheme's stencil reads values extrapolated past both ends at every node
    // (what the stencil warning calls not meaningful): its ratio would say nothing of the order, so order 1
    const std::size_t need = 2 * rt::stencil_reach(settings.solver.scheme) + 1;
    for (const auto& a : third.axes)
      if (a.nodes < need) return std::nullopt;
    // 4^-d of the nodes: one thread is faster than several that meet at every step (as above)
    third.solver.threads = 1;
    return third;
  } catch (const std::invalid_argument&) {
    return std::nullopt;  // an axis too small for a third grid: order 1
  }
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
  if (const auto third = coarser_settings(settings)) {
    try {
      coarser_ = solve(model, plan, *third, o);
    } catch (const SolveFailure& f) {
      if (f.interrupted) throw;
      coarser_.reset();  // a grid too coarse to solve on (NaN): the estimate has order 1, as without one
    }
  }
  const ResolvedSettings coarse = coarse_settings(settings);
  try {
    coarse_ = solve(model, plan, coarse, o);
  } catch (const SolveFailure& f) {
    if (f.interrupted) throw;
    // the same failure, said of the grid it happened on: the main grid may well solve
    SolveFailure named(fmt::format("the error estimate's coarser grid ({}) failed, before the main grid's solve: "
                                   "{}; compile without --error-estimate for V alone",
                                   grid_text(coarse.axes), f.what()));
    named.memory = f.memory;
    throw named;
  }
  if (settings.solver.threads > 1)
    pool_ = std::make_unique<rt::ThreadPool>(static_cast<std::size_t>(settings.solver.threads));
}

std::vector<double> CoarseReference::errors(std::span<const double> coarse, std::span<const double> coarser,
                                            std::span<const double> fine) const {
  // the solver's own pool where it lends it (a snapshot handed over mid-solve), else this one
  rt::ThreadPool* pool = rt::lent_pool() ? rt::lent_pool() : pool_.get();
  if (coarser.empty()) return estimate_error_on_slabs(pool, fine_, fine, coarse_.axes(), coarse, {}, precision_);
  // D2 = |V_2h - I V_4h| on the coarser grid, closed there (2^-d of the work on the fine grid), then carried
  auto d2 = prolong(coarser_->axes(), coarser, coarse_.axes());
  for (std::size_t i = 0; i < d2.size(); ++i) d2[i] = std::abs(coarse[i] - d2[i]);
  close(coarse_.axes(), d2, kCloseRadius);
  return estimate_error_on_slabs(pool, fine_, fine, coarse_.axes(), coarse, d2, precision_);
}

namespace {

/// The values of stage `stage`'s snapshot at time t in `s`.
std::span<const double> snapshot_at(const Solution& s, std::size_t stage, double t, const char* which) {
  const auto& stages = s.data().stages;
  if (stage >= stages.size())
    throw std::logic_error(fmt::format("error estimate: no stage {} on the {} grid", stage, which));
  for (const auto& sn : stages[stage].snapshots)
    if (std::abs(sn.time - t) <= 1e-9 * std::max(1.0, std::abs(t))) return sn.values;
  throw std::logic_error(fmt::format("error estimate: stage {} has no snapshot at t = {} on the {} grid", stage, t, which));
}

/// The same on the third grid, or nothing where it has none (then that
/// array's estimate has order 1, as without a third grid).
std::span<const double> third_snapshot_at(const std::optional<Solution>& s, std::size_t stage, double t) {
  if (!s) return {};
  const auto& stages = s->data().stages;
  if (stage >= stages.size()) return {};
  for (const auto& sn : stages[stage].snapshots)
    if (std::abs(sn.time - t) <= 1e-9 * std::max(1.0, std::abs(t))) return sn.values;
  return {};
}

}  // namespace

std::vector<double> CoarseReference::stage_errors(std::size_t stage, double t, std::span<const double> fine) const {
  return errors(snapshot_at(coarse_, stage, t, "coarser"), third_snapshot_at(coarser_, stage, t), fine);
}

std::vector<double> CoarseReference::answer_errors(std::span<const double> fine) const {
  return errors(coarse_.data().answer.values,
                coarser_ ? std::span<const double>(coarser_->data().answer.values) : std::span<const double>{}, fine);
}

rt::ErrorEstimateInfo CoarseReference::info() const {
  rt::ErrorEstimateInfo i;
  i.order = kOrder;
  const std::string edge = fmt::format("{:g} x the rise of V toward a non-periodic edge within {:g} nodes of it",
                                       kEdgeRise, kEdgeNodes);
  const std::size_t box = 2 * kCloseRadius + 1;
  if (coarser_)
    i.method = fmt::format(
        "Richardson with the order p observed per node against the same plan solved on a {} and a {} grid: e = "
        "max({:g} x D / (2^p - 1), {}), D the closing over {}^d nodes of |V - V_coarse|, 2^p the same of "
        "|V_coarse - V_coarser| over D, clamped to [{:g}, {:g}], {:g} where D is above V's rise over a node / {:g}; "
        "the refinement advice assumes order {:g}; docs/accuracy.md",
        grid_text(coarse_.axes()), grid_text(coarser_->axes()), kSafety, edge, box, std::exp2(kLowestOrder),
        std::exp2(kHighestOrder), std::exp2(kLowestOrder), kFlatness, kOrder);
  else
    i.method = fmt::format(
        "Richardson (order {:g}) against the same plan solved on a {} grid (none coarser: an axis too small for a "
        "third grid, or for the scheme's stencil there): e = max({:g} x closing over {}^d nodes of |V - V_coarse|, "
        "{}); docs/accuracy.md",
        kOrder, grid_text(coarse_.axes()), kSafety, box, edge);
  return i;
}

}  // namespace hjc::estimate
