// preflight: the step estimate, the predicates' finiteness and the stencil
// warnings of a solve before it starts (see preflight.hpp).
#include "compiler/lower/preflight.hpp"

#include "compiler/estimate/coarse_grid.hpp"
#include "compiler/lower/field.hpp"
#include "compiler/lower/lower.hpp"
#include "compiler/settings.hpp"
#include "grammar/messages.hpp"
#include "runtime/sources.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <set>
#include <stdexcept>

namespace hjc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Nodes sampled for the CFL rate: about this many, spread evenly over
/// every axis, both ends included.
constexpr double kRateSamples = 4096;

/// Times sampled per slice when the dynamics depend on t.
constexpr int kTimeSamples = 9;

std::string file_of(const Model& model) { return model.source ? model.source->name() : std::string("<spec>"); }

/// max over the inputs' sets of |c + g . u| for one input factor group:
/// |c + g . center| + the factors' half widths along g (exact for boxes and balls).
struct SetSpread {
  double center = 0;  // g . center, summed over the factors
  double spread = 0;  // sum over the factors of max |g . (u - center)|
};

void add_factor(const InputIR& in, const std::function<double(std::size_t)>& g, SetSpread& s) {
  if (in.set == InputIR::SetKind::box) {
    for (std::size_t c = 0; c < in.size; ++c) {
      const double gc = g(in.offset + c);
      s.center += gc * 0.5 * (in.lo[c] + in.hi[c]);
      s.spread += std::fabs(gc) * 0.5 * (in.hi[c] - in.lo[c]);
    }
  } else {
    double norm2 = 0;
    for (std::size_t c = 0; c < in.size; ++c) {
      const double gc = g(in.offset + c);
      s.center += gc * in.center[c];
      norm2 += gc * gc;
    }
    s.spread += in.radius * std::sqrt(norm2);
  }
}

/// The CFL rate (1/s) at time t over the sampled nodes, no larger than the
/// runtime's: alpha_i = max over the sets of |f_i| exactly.
double rate_at(const System& sys, const std::vector<rt::Axis>& axes, rt::Dissipation dissipation, double t) {
  const std::size_t n = axes.size();
  if (n == 0 || sys.f0.size() != n) return 0.0;
  const double per_axis = std::max(2.0, std::floor(std::pow(kRateSamples, 1.0 / static_cast<double>(n))));
  std::vector<std::size_t> count(n);
  for (std::size_t k = 0; k < n; ++k) count[k] = std::min<std::size_t>(axes[k].nodes, static_cast<std::size_t>(per_axis));
  std::vector<std::size_t> at(n, 0);
  std::vector<double> x(n), alpha_max(n, 0.0);
  double local = 0.0;
  for (;;) {
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t last = axes[k].nodes - 1;
      const std::size_t node = count[k] < 2 ? 0 : (at[k] * last + (count[k] - 1) / 2) / (count[k] - 1);
      x[k] = axes[k].coord(std::min(node, last));
    }
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      SetSpread s;
      s.center = evaluate(sys.f0[i], x, t);
      for (const auto& in : sys.controls)
        add_factor(in, [&](std::size_t j) { return evaluate(sys.g(i, j), x, t); }, s);
      for (const auto& in : sys.disturbances)
        add_factor(in, [&](std::size_t j) { return evaluate(sys.dcoef(i, j), x, t); }, s);
      const double alpha = std::fabs(s.center) + s.spread;
      if (!std::isfinite(alpha)) continue;  // the solve refuses what is not finite, with its own message
      alpha_max[i] = std::max(alpha_max[i], alpha);
      sum += alpha / axes[i].spacing();
    }
    local = std::max(local, sum);
    std::size_t k = 0;
    while (k < n && ++at[k] == count[k]) at[k++] = 0;
    if (k == n) break;
  }
  if (dissipation == rt::Dissipation::local_lf) return local;
  double global = 0.0;
  for (std::size_t i = 0; i < n; ++i) global += alpha_max[i] / axes[i].spacing();
  return global;
}

/// The steps of one slice at a CFL step of at most `dt`: every snapshot
/// time is a step's end (the solver lands on each), so each stretch between
/// two takes ceil(length / dt) steps, at least one.
double slice_steps(const PlanStage& st, const ResolvedSettings& settings, double dt) {
  const auto steps = [dt](double length) {
    return std::isfinite(dt) ? std::max(1.0, std::ceil(length / (dt * (1.0 + 1e-9)))) : 1.0;
  };
  if (st.recur) {
    // a recurrence (docs/recurrence.md): blocks of one clock step dc, each at least one step; at least one
    // period and one window of them before it may stop (a finite window: exactly H + T)
    const double dc = (st.t1 - st.t0) / static_cast<double>(std::max<std::size_t>(st.clock_steps, 1));
    const double span = st.recur_horizon ? *st.recur_horizon + (st.t1 - st.t0)
                                         : (st.t1 - st.t0) + std::max(settings.converge.window, dc);
    return std::ceil(span / dc * (1 - 1e-12)) * steps(dc);
  }
  std::vector<double> marks;
  try {
    marks = snapshot_times(st.t0, st.t1, st.solve_once, settings.output_times, settings.output_every);
  } catch (const std::invalid_argument&) {  // too many to list (a tiny `every`): evenly spaced
    const double count = std::ceil((st.t1 - st.t0) / settings.output_every.value_or(st.t1 - st.t0));
    return count * steps((st.t1 - st.t0) / count);
  }
  marks.push_back(st.t0);
  marks.push_back(st.t1);
  std::sort(marks.begin(), marks.end());
  marks.erase(std::unique(marks.begin(), marks.end()), marks.end());
  double total = 0;
  for (std::size_t i = 0; i + 1 < marks.size(); ++i) total += steps(marks[i + 1] - marks[i]);
  return std::max(total, 1.0);
}

double grid_nodes(const std::vector<rt::Axis>& axes) {
  double n = 1;
  for (const auto& a : axes) n *= static_cast<double>(a.nodes);
  return n;
}

/// The interval of `f` that reaches furthest in time (its end, offsets of
/// enclosing operators added), or null when it has none.
const Interval* furthest_interval(const Formula& f) {
  const Interval* best = nullptr;
  double best_end = -kInf;
  std::function<void(const Formula&, double)> walk = [&](const Formula& g, double offset) {
    double here = offset;
    if (g->kind == FormulaKind::until || g->kind == FormulaKind::release || g->kind == FormulaKind::eventually ||
        g->kind == FormulaKind::always) {
      here = offset + g->interval.hi;
      if (here > best_end) {
        best_end = here;
        best = &g->interval;
      }
    }
    for (const auto& a : g->args) walk(a, here);
  };
  walk(f, 0.0);
  return best;
}

const char* not_finite_word(double v) { return std::isnan(v) ? "not a number" : v > 0 ? "+inf" : "-inf"; }

}  // namespace

StepEstimate estimate_steps(const Model& model, const Plan& plan, const ResolvedSettings& settings) {
  StepEstimate e;
  e.threads = std::max(1, settings.solver.threads);
  for (const auto& a : settings.axes) e.grid += (e.grid.empty() ? "" : " x ") + fmt::to_string(a.nodes);
  const double nodes = grid_nodes(settings.axes);
  const double cfl = settings.solver.cfl;
  const double time_invariant = model.system.time_varying ? kInf
                                                          : rate_at(model.system, settings.axes,
                                                                    settings.solver.dissipation, 0.0);
  double least_rate = kInf;
  // the units the runtime solves, each on its own time grid: a lockstep group, or a stage alone
  std::vector<std::pair<const PlanStage*, std::size_t>> units;  // (a stage of it, stages in it)
  for (const auto& g : plan.groups)
    if (!g.stages.empty()) units.emplace_back(&plan.stages.at(g.stages.front()), g.stages.size());
  for (const auto& st : plan.stages)
    if (!st.group) units.emplace_back(&st, 1);
  for (const auto& [st, size] : units) {
    const double t0 = st->t0, t1 = st->t1;
    double rate = time_invariant;
    if (model.system.time_varying) {
      rate = kInf;
      for (int k = 0; k < kTimeSamples; ++k) {
        const double t = t0 + (t1 - t0) * k / (kTimeSamples - 1);
        rate = std::min(rate, rate_at(model.system, settings.axes, settings.solver.dissipation, t));
      }
    }
    least_rate = std::min(least_rate, rate);
    const double steps = slice_steps(*st, settings, rate > 0 ? cfl / rate : kInf);
    e.steps += steps;
    const double rows = st->recur ? static_cast<double>(std::max<std::size_t>(st->clock_steps, 1)) : 1.0;
    e.node_updates += steps * nodes * settings.solver.rk_order * static_cast<double>(size) * rows;
  }
  e.max_dt = least_rate > 0 && std::isfinite(least_rate) ? cfl / least_rate : kInf;
  e.seconds = e.node_updates / (kNodeUpdatesPerThreadSecond * e.threads);
  return e;
}

std::string describe(const StepEstimate& e) {
  const auto count = [](double v) {
    if (v < 1e7) return fmt::format("{}", static_cast<long long>(v));
    return fmt::format("{:.3g}", v);
  };
  const auto seconds = [](double s) {
    if (!(s < 1e300)) return std::string("longer than any machine runs");
    if (s < 1) return std::string("under a second");
    if (s < 120) return fmt::format("about {:.0f} s", s);
    if (s < 7200) return fmt::format("about {:.0f} min", s / 60);
    if (s < 2 * 86400) return fmt::format("about {:.1f} h", s / 3600);
    if (s < 2 * 365.25 * 86400) return fmt::format("about {:.0f} days", s / 86400);
    return fmt::format("about {:.3g} years", s / (365.25 * 86400));
  };
  const std::string dt = std::isfinite(e.max_dt) ? fmt::format("a CFL step of at most {:.3g} s", e.max_dt)
                                                 : std::string("the dynamics do not move V: one step per snapshot");
  return fmt::format("at least {} time step{} on the {} grid ({}), {} of solving on {} thread{}",
                     count(e.steps), e.steps == 1 ? "" : "s", e.grid, dt, seconds(e.seconds), e.threads,
                     e.threads == 1 ? "" : "s");
}

std::optional<Diagnostic> step_refusal(const Model& model, const Plan& plan, const ResolvedSettings& settings) {
  const StepEstimate e = estimate_steps(model, plan, settings);
  if (!(e.steps > kMaxSolveSteps)) return std::nullopt;
  const SpecIR* spec = model.find_spec(plan.spec);
  const Interval* iv = spec ? furthest_interval(spec->formula) : nullptr;
  Diagnostic d;
  d.file = file_of(model);
  d.span = iv ? iv->span : plan.span;
  for (const auto& st : plan.stages)  // a recurrence's clock alone over the limit: say so, at the spec
    if (st.recur) {
      const double steps = slice_steps(st, settings, e.max_dt);
      if (steps > kMaxSolveSteps) {
        d.span = st.span.valid() ? st.span : d.span;
        d.message = say<msg::steps_over_limit_clock>((st.t1 - st.t0) / static_cast<double>(st.clock_steps),
                                                     st.t1 - st.t0, st.clock_steps, steps, kMaxSolveSteps);
        return d;
      }
    }
  d.message = say<msg::steps_over_limit>(iv ? iv->lo : 0.0, iv ? iv->hi : 0.0, e.steps, e.max_dt, kMaxSolveSteps);
  return d;
}

std::optional<Diagnostic> predicate_refusal(const Model& model, const Plan& plan, const ResolvedSettings& settings) {
  const SpecIR* spec = model.find_spec(plan.spec);
  if (!spec || settings.axes.empty()) return std::nullopt;
  // the predicates the spec reads: the named wrappers of their bodies in its atoms
  std::set<std::string> used;
  std::set<std::string> preds;
  for (const auto& p : model.preds) preds.insert(p.name);
  std::function<void(const Expr&)> names = [&](const Expr& e) {
    if (e->op == Op::named && preds.count(e->name)) used.insert(e->name);
    for (const auto& a : e->args) names(a);
    for (const auto& p : e->pieces) names(p.value);
  };
  std::function<void(const Formula&)> atoms = [&](const Formula& f) {
    if (f->kind == FormulaKind::pred) names(f->pred);
    for (const auto& a : f->args) atoms(a);
  };
  atoms(spec->formula);
  if (used.empty()) return std::nullopt;
  const rt::Grid grid(settings.axes);
  std::set<double> times{0.0};  // a predicate of t: wherever a stage starts or ends
  for (const auto& st : plan.stages)
    if (!st.solve_once && times.size() < 64) {
      times.insert(st.t0);
      times.insert(st.t1);
    }
  for (const auto& p : model.preds) {
    if (!used.count(p.name)) continue;
    const bool of_time = deps(p.body).time;
    for (double t : times) {
      if (!of_time && t != 0.0) break;
      const auto bad = find_non_finite(p.body, grid, t);
      if (!bad) continue;
      Diagnostic d;
      d.file = file_of(model);
      d.span = p.body.span().valid() ? p.body.span() : p.span;
      const std::string when = of_time ? fmt::format(" at t = {:g}", t) : std::string();
      d.message = bad->count == grid.size()
                      ? say<msg::predicate_not_finite_everywhere>(p.name, not_finite_word(bad->value), when)
                      : say<msg::predicate_not_finite_at>(p.name, not_finite_word(bad->value),
                                                          rt::where(grid, bad->node), when, bad->count, grid.size());
      return d;
    }
  }
  return std::nullopt;
}

std::vector<Diagnostic> stencil_warnings(const Model& model, const ResolvedSettings& settings) {
  const rt::Scheme scheme = settings.solver.scheme;
  const std::size_t width = rt::stencil_reach(scheme), need = 2 * width + 1;
  std::vector<Diagnostic> out;
  for (std::size_t k = 0; k < settings.axes.size(); ++k) {
    const auto& a = settings.axes[k];
    if (a.nodes >= need) continue;
    std::vector<std::string> fits;  // the schemes that read fewer nodes than there are
    for (const auto& [name, s] : rt::scheme_names())
      if (2 * rt::stencil_reach(s) + 1 <= a.nodes)
        fits.push_back(fmt::format("{} ({} nodes)", name, 2 * rt::stencil_reach(s) + 1));
    Diagnostic d;
    d.severity = Severity::warning;
    d.file = file_of(model);
    if (k < model.system.states.size()) {
      const auto& st = model.system.states[k];
      d.span = st.nodes == a.nodes && st.nodes_span.valid() ? st.nodes_span : st.span;
    }
    d.message = say<msg::stencil_needs_nodes>(
        a.name, a.nodes, need, rt::to_string(scheme), width, need,
        fits.empty() ? std::string() : say<msg::stencil_narrower_schemes>(fmt::format("{}", fmt::join(fits, ", "))));
    out.push_back(std::move(d));
  }
  if (!settings.error_estimate) return out;
  std::vector<rt::Axis> coarse;
  try {
    coarse = estimate::coarse_axes(settings.axes);
  } catch (const std::invalid_argument&) {
    return out;  // too few nodes for a coarser grid at all: the solve refuses it by name
  }
  for (std::size_t k = 0; k < coarse.size(); ++k) {
    if (coarse[k].nodes >= need || settings.axes[k].nodes < need) continue;  // fine, or warned of above
    Diagnostic d;
    d.severity = Severity::warning;
    d.file = file_of(model);
    if (k < model.system.states.size()) {
      const auto& st = model.system.states[k];
      d.span = st.nodes == settings.axes[k].nodes && st.nodes_span.valid() ? st.nodes_span : st.span;
    }
    d.message = say<msg::estimate_stencil_needs_nodes>(coarse[k].name, coarse[k].nodes, settings.axes[k].nodes, need,
                                                       rt::to_string(scheme), 2 * need - 1);
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace hjc
