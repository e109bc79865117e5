// lower: Plan -> LoweredPlan, and its printer (see lower.hpp).
#include "compiler/lower/lower.hpp"

#include "compiler/lower/field.hpp"
#include "runtime/sub_field.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hjc {

namespace {

using Kind = LoweredSource::Kind;

/// An expression with no lockstep reference: constant, field at `at`, or
/// (depending on t) a time field.
LoweredSource plain(const Expr& e, double at) {
  LoweredSource s;
  s.expr = e;
  if (e.constant()) return s;
  s.kind = deps(e).time ? Kind::time_field : Kind::field;
  s.at = at;
  return s;
}

/// A tube (target or constraint) of a stage of the unit `unit`.
LoweredSource tube(const Expr& e, const std::vector<std::size_t>& unit, double t1) {
  auto slot_of = [&](std::size_t k) -> std::optional<std::size_t> {
    auto it = std::find(unit.begin(), unit.end(), k);
    if (it == unit.end()) return std::nullopt;
    return static_cast<std::size_t>(it - unit.begin());
  };
  LoweredSource s;
  s.expr = e;
  if (e->op == Op::stage_value && !e->at) {
    auto slot = slot_of(e->index);
    if (!slot) throw std::logic_error("lockstep reference outside its group");
    s.kind = Kind::stage_value;
    s.slot = *slot;
    return s;
  }
  if (!deps(e).stage_lockstep) return plain(e, t1);
  s.kind = Kind::stage_field;
  for (auto k : deps(e).stages)
    if (auto slot = slot_of(k)) {  // else a fixed-time reference, read from the solved units
      s.slots.push_back(*slot);
      s.ids.push_back(k);
    }
  return s;
}

/// The terminal l, evaluated at t1 (its t means t1).
LoweredSource terminal(const Expr& e, double t1) {
  LoweredSource s;
  s.expr = e;
  if (e.constant()) return s;
  s.kind = Kind::field;
  s.at = t1;
  return s;
}

}  // namespace

std::optional<std::size_t> coefficient_axis(const LoweredSource& s, std::size_t dims) {
  if (s.kind != Kind::field || dims < 2) return std::nullopt;
  const ExprDeps d = deps(s.expr);
  if (d.time || !d.stages.empty() || d.states.size() != 1) return std::nullopt;
  return d.states[0];
}

std::optional<std::vector<std::size_t>> tube_axes(const LoweredSource& s, std::size_t dims) {
  if (s.kind != Kind::field || dims < 2) return std::nullopt;
  ExprDeps d = deps(s.expr);
  if (d.time || !d.stages.empty() || d.states.size() >= dims) return std::nullopt;
  return std::move(d.states);
}

std::optional<TubeFold> tube_fold(const LoweredSource& s, std::size_t dims) {
  if (s.kind != Kind::field || dims < 2 || tube_axes(s, dims)) return std::nullopt;
  Expr e = s.expr;
  while (e->op == Op::named) e = e->args[0];
  if ((e->op != Op::min && e->op != Op::max) || e->args.size() < 2 || e->args.size() > rt::SubField::kMaxParts)
    return std::nullopt;
  TubeFold f;
  f.is_min = e->op == Op::min;
  for (const Expr& a : e->args) {
    LoweredSource o = s;
    o.expr = a;
    auto axes = tube_axes(o, dims);
    if (!axes || axes->empty()) return std::nullopt;  // reads every axis, or none (a constant, t)
    f.operands.push_back(a);
    f.axes.push_back(std::move(*axes));
  }
  return f;
}

namespace {

/// The units of a plan in solve order: each a list of stage ids.
std::vector<std::vector<std::size_t>> units_of(const Plan& plan) {
  std::vector<std::vector<std::size_t>> units;
  for (std::size_t i = 0; i < plan.stages.size();) {
    const PlanStage& s = plan.stages[i];
    if (s.group) {
      units.push_back(plan.groups[*s.group].stages);
      i = units.back().back() + 1;
    } else {
      units.push_back({i});
      ++i;
    }
  }
  return units;
}

LoweredUnit lower_unit(const Model& model, const Plan& plan, const std::vector<std::size_t>& ids,
                       const LowerSettings& settings) {
  LoweredUnit u;
  std::vector<std::pair<double, double>> slices;
  for (auto id : ids) {
    const PlanStage& s = plan.stages[id];
    LoweredStage ls;
    ls.id = id;
    ls.t0 = s.t0;
    ls.t1 = s.converge ? s.t0 + settings.converge.max_time : s.t1;  // how long it may take to converge
    if (s.converge) ls.converge = settings.converge;
    if (s.recur) {
      ls.recur = settings.converge;
      ls.clock_steps = s.clock_steps;
      ls.recur_horizon = s.recur_horizon;
    }
    auto it = std::find(slices.begin(), slices.end(), std::pair{ls.t0, ls.t1});
    ls.dynamics = static_cast<std::size_t>(it - slices.begin());
    if (it == slices.end()) {
      slices.emplace_back(ls.t0, ls.t1);
      u.dynamics.push_back(lower_dynamics(model.system, slices.back()));
    }
    ls.target = tube(s.target, ids, ls.t1);
    ls.constraint = tube(s.constraint, ids, ls.t1);
    ls.terminal = terminal(s.terminal, ls.t1);
    if (ls.terminal.kind == Kind::field && s.terminal->op == Op::stage_value && s.terminal->at)
      ls.terminal_from = s.terminal->index;
    if (s.recur)  // V on the clock's nodes
      ls.output_times = clock_times(s.t0, s.t1, s.clock_steps);
    else if (!s.converge)  // a converge stage keeps V at t0 only: the limit, for every t >= t0
      ls.output_times = snapshot_times(s.t0, s.t1, s.solve_once, settings.output_times, settings.output_every);
    u.stages.push_back(std::move(ls));
  }
  return u;
}

}  // namespace

std::vector<double> clock_times(double t0, double t1, std::size_t steps) {
  std::vector<double> ts;
  const std::size_t k = std::max<std::size_t>(steps, 1);
  for (std::size_t j = 1; j <= k; ++j) ts.push_back(t0 + (t1 - t0) * static_cast<double>(j) / static_cast<double>(k));
  return ts;
}

std::vector<double> snapshot_times(double t0, double t1, bool solve_once, const std::vector<double>& times,
                                   std::optional<double> every) {
  constexpr double tol = 1e-9;
  std::vector<double> out;
  if (every) {
    const double dt = *every;
    if (!(dt > 0) || !std::isfinite(dt)) throw std::invalid_argument(fmt::format("every {}: not a step > 0", dt));
    const double count = std::floor(t1 / dt) - std::ceil(t0 / dt);
    if (count > 1e6)
      throw std::invalid_argument(
          fmt::format("every {:g} gives the stage on [{:g}, {:g}] {:g} snapshots; the limit is a million", dt, t0, t1,
                      count));
    out.push_back(t0);
    out.push_back(t1);
    for (auto k = static_cast<long long>(std::ceil(t0 / dt - tol)); static_cast<double>(k) * dt <= t1 + tol; ++k) {
      double t = static_cast<double>(k) * dt;
      // 3 * 0.1 is 0.30000000000000004: store the time as written (0.3) when it is that within rounding
      const double nice = std::round(t * 1e9) / 1e9;
      if (std::abs(nice - t) <= 1e-12 * std::max(1.0, std::abs(t))) t = nice;
      if (t > t0 + tol && t < t1 - tol) out.push_back(t);
    }
  }
  // a listed time within 1e-9 of one of those is that one (no step of 1e-12 between them)
  const std::size_t ruled = out.size();
  if (!solve_once)
    for (double t : times)
      if (t >= t0 && t <= t1 &&
          std::none_of(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(ruled),
                       [&](double o) { return std::abs(o - t) <= tol; }))
        out.push_back(t);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

LoweredDynamics lower_dynamics(const System& system, std::optional<std::pair<double, double>> slice) {
  LoweredDynamics d;
  d.slice = slice;
  auto source = [&](const Expr& e) { return plain(slice ? restrict_to_slice(e, slice->first, slice->second) : e, 0.0); };
  for (std::size_t i = 0; i < system.dims(); ++i) {
    d.f0.push_back(source(system.f0[i]));
    for (std::size_t j = 0; j < system.nu; ++j) d.G.push_back(source(system.g(i, j)));
    for (std::size_t k = 0; k < system.nd; ++k) d.D.push_back(source(system.dcoef(i, k)));
  }
  return d;
}

LoweredPlan lower(const Model& model, const Plan& plan, const LowerSettings& settings) {
  LoweredPlan lp;
  lp.spec = plan.spec;
  lp.axes = settings.axes ? *settings.axes : grid_axes(model.system);
  lp.stages = plan.stages.size();
  for (const auto& ids : units_of(plan)) lp.units.push_back(lower_unit(model, plan, ids, settings));
  lp.answer = terminal(plan.answer, 0.0);
  return lp;
}

// ---- the printer -----------------------------------------------------------

namespace {

std::string stage_list(const std::vector<std::size_t>& ids) {
  std::vector<std::string> out;
  for (auto k : ids) out.push_back(fmt::format("{}", k + 1));
  return fmt::format("{}", fmt::join(out, ", "));
}

std::string to_text(const LoweredSource& s) {
  switch (s.kind) {
    case Kind::constant: return fmt::format("constant {}", to_string(s.expr));
    case Kind::field: return fmt::format("field {} (at t = {})", to_string(s.expr), s.at);
    case Kind::time_field: return fmt::format("time field {} (at every t)", to_string(s.expr));
    case Kind::stage_value: return fmt::format("stage value {} (unit slot {})", to_string(s.expr), s.slot + 1);
    case Kind::stage_field:
      return fmt::format("stage field {} (at every step, from stage {} in lockstep)", to_string(s.expr),
                         stage_list(s.ids));
  }
  return "";
}

void print_dynamics(std::string& out, const LoweredDynamics& d, const std::vector<rt::Axis>& axes) {
  if (d.slice)
    out += fmt::format("    dynamics on [{}, {}]\n", d.slice->first, d.slice->second);
  else
    out += "    dynamics\n";
  const std::size_t n = d.f0.size(), nu = n ? d.G.size() / n : 0, nd = n ? d.D.size() / n : 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string x = i < axes.size() ? axes[i].name : fmt::format("x{}", i);
    out += fmt::format("      f0[{}]  {}\n", x, to_text(d.f0[i]));
    for (std::size_t j = 0; j < nu; ++j) out += fmt::format("      G[{}, u{}]  {}\n", x, j, to_text(d.G[i * nu + j]));
    for (std::size_t k = 0; k < nd; ++k) out += fmt::format("      D[{}, d{}]  {}\n", x, k, to_text(d.D[i * nd + k]));
  }
}

void print_stage(std::string& out, const LoweredStage& s) {
  out += fmt::format("    stage {}  t in [{}, {}]\n", s.id + 1, s.t0, s.t1);
  out += fmt::format("      r  {}\n", to_text(s.target));
  out += fmt::format("      q  {}\n", to_text(s.constraint));
  out += fmt::format("      l  {}\n", to_text(s.terminal));
  if (s.terminal_from)
    out += fmt::format("      l carries stage {}'s edge ghosts and step bounds\n", *s.terminal_from + 1);
  const auto& ts = s.output_times;
  if (ts.size() > 8)  // a rule's many times (`every`): the first ones, the last and how many
    out += fmt::format("      snapshots at t = {}, {}, {}, ..., {} ({} times)\n", ts[0], ts[1], ts[2], ts.back(), ts.size());
  else if (!ts.empty())
    out += fmt::format("      snapshots at t = {}\n", fmt::join(ts, ", "));
}

}  // namespace

std::string to_text(const LoweredPlan& lp) {
  std::vector<std::string> grid;
  for (const auto& a : lp.axes) grid.push_back(fmt::format("{} in [{}, {}] nodes {}{}", a.name, a.lo, a.hi, a.nodes,
                                                             a.periodic ? " periodic" : ""));
  std::string out = fmt::format("lowered plan for spec `{}` on the grid {}\n", lp.spec, fmt::join(grid, ", "));
  out += fmt::format("{} stage{} in {} unit{}, in solve order:\n", lp.stages, lp.stages == 1 ? "" : "s",
                     lp.units.size(), lp.units.size() == 1 ? "" : "s");
  for (std::size_t u = 0; u < lp.units.size(); ++u) {
    const LoweredUnit& unit = lp.units[u];
    std::vector<std::size_t> ids;
    for (const auto& s : unit.stages) ids.push_back(s.id);
    out += fmt::format("  unit {}: {} {}\n", u + 1, ids.size() == 1 ? "stage" : "lockstep group of stages",
                       stage_list(ids));
    for (const auto& d : unit.dynamics) print_dynamics(out, d, lp.axes);
    for (const auto& s : unit.stages) print_stage(out, s);
  }
  out += fmt::format("answer: {}\n", to_text(lp.answer));
  return out;
}

}  // namespace hjc
