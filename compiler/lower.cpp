// lower: Plan stages -> runtime stage problems; solve_plan (see lower.hpp).
#include "compiler/lower.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

namespace hjc {

double polygon_signed_distance(const std::vector<std::vector<double>>& v, double px, double py);  // model.cpp

std::vector<rt::Axis> grid_axes(const System& system) {
  std::vector<rt::Axis> axes;
  for (auto& s : system.states) axes.push_back({s.name, s.lo, s.hi, s.nodes, s.periodic});
  return axes;
}

namespace {

/// A field during evaluation: one number for every node, or an array.
struct Field {
  bool uniform = true;
  double v = 0;
  std::vector<double> a;
  double at(std::size_t i) const { return uniform ? v : a[i]; }
};

using Lockstep = std::function<std::span<const double>(std::size_t, double)>;

struct Evaluator {
  const rt::Grid& grid;
  double t;
  const StageValues& values;
  const Lockstep* lockstep;
  std::size_t n = grid.size();

  Field uniform(double v) const { return Field{true, v, {}}; }
  Field array(std::vector<double> a) const { return Field{false, 0, std::move(a)}; }

  std::vector<double> coords(std::size_t axis) const {
    std::vector<double> out(n);
    const int ax = static_cast<int>(axis);
    const std::size_t stride = grid.stride(ax), extent = grid.extent(ax);
    const auto& A = grid.axis(ax);
    for (std::size_t f = 0; f < n; ++f) out[f] = A.coord((f / stride) % extent);
    return out;
  }

  template <class F>
  Field map1(const Field& x, F f) const {
    if (x.uniform) return uniform(f(x.v));
    std::vector<double> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = f(x.a[i]);
    return array(std::move(out));
  }
  template <class F>
  Field map2(const Field& x, const Field& y, F f) const {
    if (x.uniform && y.uniform) return uniform(f(x.v, y.v));
    std::vector<double> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = f(x.at(i), y.at(i));
    return array(std::move(out));
  }

  Field eval(const Expr& e) const {
    const auto& a = e->args;
    switch (e->op) {
      case Op::constant: return uniform(e->value);
      case Op::state: return array(coords(e->index));
      case Op::time: return uniform(t);
      case Op::control:
      case Op::disturbance: throw std::logic_error("evaluate_field: an input in a field");
      case Op::stage_value: {
        if (e->at) {
          if (e->index >= values.results.size() || values.results[e->index].value_t0.empty())
            throw std::logic_error(fmt::format("evaluate_field: stage {} is not solved yet", e->index + 1));
          return array(values.results[e->index].value_t0);
        }
        if (!lockstep) throw std::logic_error("evaluate_field: a lockstep value outside its group");
        auto v = (*lockstep)(e->index, t);
        return array(std::vector<double>(v.begin(), v.end()));
      }
      case Op::named: return eval(a[0]);
      case Op::neg: return map1(eval(a[0]), [](double x) { return -x; });
      case Op::abs: return map1(eval(a[0]), [](double x) { return std::fabs(x); });
      case Op::sqrt: return map1(eval(a[0]), [](double x) { return std::sqrt(x); });
      case Op::exp: return map1(eval(a[0]), [](double x) { return std::exp(x); });
      case Op::log: return map1(eval(a[0]), [](double x) { return std::log(x); });
      case Op::sin: return map1(eval(a[0]), [](double x) { return std::sin(x); });
      case Op::cos: return map1(eval(a[0]), [](double x) { return std::cos(x); });
      case Op::tan: return map1(eval(a[0]), [](double x) { return std::tan(x); });
      case Op::add: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return x + y; });
      case Op::sub: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return x - y; });
      case Op::mul: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return x * y; });
      case Op::div: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return x / y; });
      case Op::pow: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return std::pow(x, y); });
      case Op::atan2: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return std::atan2(x, y); });
      case Op::min:
      case Op::max: {
        Field acc = eval(a[0]);
        for (std::size_t k = 1; k < a.size(); ++k)
          acc = e->op == Op::min ? map2(acc, eval(a[k]), [](double x, double y) { return std::min(x, y); })
                                 : map2(acc, eval(a[k]), [](double x, double y) { return std::max(x, y); });
        return acc;
      }
      case Op::norm: {
        Field acc = uniform(0);
        for (auto& s : a) acc = map2(acc, eval(s), [](double x, double y) { return x + y * y; });
        return map1(acc, [](double x) { return std::sqrt(x); });
      }
      case Op::piecewise: {
        Field var = eval(a[0]);
        if (var.uniform) return eval(e->pieces[piece_at(e->pieces, var.v)].value);
        std::vector<Field> vals;
        for (auto& p : e->pieces) vals.push_back(eval(p.value));
        std::vector<double> out(n);
        for (std::size_t i = 0; i < n; ++i) out[i] = vals[piece_at(e->pieces, var.a[i])].at(i);
        return array(std::move(out));
      }
      case Op::polygon_sdf: {
        auto xs = coords(e->axes[0]), ys = coords(e->axes[1]);
        std::vector<double> out(n);
        for (std::size_t i = 0; i < n; ++i) out[i] = polygon_signed_distance(e->vertices, xs[i], ys[i]);
        return array(std::move(out));
      }
    }
    throw std::logic_error("evaluate_field: unknown op");
  }
};

}  // namespace

void evaluate_field(const Expr& e, const rt::Grid& grid, double t, const StageValues& values, std::span<double> out,
                    const Lockstep* lockstep) {
  Evaluator ev{grid, t, values, lockstep};
  Field f = ev.eval(e);
  if (out.size() != grid.size()) throw std::invalid_argument("evaluate_field: output size != grid size");
  if (f.uniform)
    std::fill(out.begin(), out.end(), f.v);
  else
    std::copy(f.a.begin(), f.a.end(), out.begin());
}

namespace {

/// A source for an expression of (x, t) with no stage reference, or with
/// fixed-time ones (read now, from `values`).
rt::Source plain_source(const Expr& e, const std::shared_ptr<const rt::Grid>& grid, const StageValues& values,
                        double t_fixed) {
  if (auto c = e.constant()) return rt::Source::constant(*c);
  auto d = deps(e);
  if (!d.time) {
    std::vector<double> out(grid->size());
    evaluate_field(e, *grid, t_fixed, values, out);
    return rt::Source::field(std::move(out));
  }
  // time-dependent: fixed-time stage fields are captured now (copies of the
  // arrays it reads), the rest evaluated at each time the runtime asks
  auto snapshot = std::make_shared<StageValues>();
  snapshot->results.resize(values.results.size());
  for (auto k : d.stages)
    if (k < values.results.size()) snapshot->results[k].value_t0 = values.results[k].value_t0;
  return rt::Source::time_field([e, grid, snapshot](double t, std::span<double> out) {
    evaluate_field(e, *grid, t, *snapshot, out);
  });
}

rt::InputSet input_set(const std::vector<InputIR>& ins) {
  rt::InputSet s;
  for (auto& i : ins) {
    if (i.set == InputIR::SetKind::box)
      s.factors.push_back(rt::SetFactor::box(i.offset, i.lo, i.hi));
    else
      s.factors.push_back(rt::SetFactor::ball(i.offset, i.center, i.radius));
  }
  return s;
}

}  // namespace

std::shared_ptr<const rt::Dynamics> lower_dynamics(const System& system, const rt::Grid& grid_in,
                                                   std::optional<std::pair<double, double>> slice) {
  auto grid = std::make_shared<const rt::Grid>(grid_in);
  const std::size_t n = system.dims();
  auto dyn = std::make_shared<rt::Dynamics>(rt::Dynamics::zeros(n, system.nu, system.nd));
  StageValues none;
  for (std::size_t i = 0; i < n; ++i) {
    auto source = [&](const Expr& e) {
      return plain_source(slice ? restrict_to_slice(e, slice->first, slice->second) : e, grid, none, 0.0);
    };
    dyn->f0[i] = source(system.f0[i]);
    for (std::size_t j = 0; j < system.nu; ++j) dyn->G[i * system.nu + j] = source(system.g(i, j));
    for (std::size_t k = 0; k < system.nd; ++k) dyn->D[i * system.nd + k] = source(system.dcoef(i, k));
  }
  dyn->U = input_set(system.controls);
  dyn->Dset = input_set(system.disturbances);
  return dyn;
}

std::vector<std::vector<std::size_t>> solve_units(const Plan& plan) {
  std::vector<std::vector<std::size_t>> units;
  for (std::size_t i = 0; i < plan.stages.size();) {
    const Stage& s = plan.stages[i];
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

std::vector<double> answer_field(const Plan& plan, const rt::Grid& grid, const StageValues& values) {
  (void)plan;
  std::vector<double> out(grid.size());
  evaluate_field(plan.answer, grid, 0.0, values, out);
  return out;
}

PlanSolution solve_plan(const Model& model, const Plan& plan, const SolvePlanOptions& options,
                        std::optional<std::vector<rt::Axis>> axes) {
  auto t_start = std::chrono::steady_clock::now();
  PlanSolution sol;
  sol.grid = rt::Grid(axes ? *axes : grid_axes(model.system));
  auto grid = std::make_shared<const rt::Grid>(sol.grid);
  StageValues values;
  values.results.resize(plan.stages.size());

  for (const auto& unit : solve_units(plan)) {
    // the dynamics restricted to the unit's time slice (the stages of a
    // lockstep group share it); released with the unit
    std::map<std::pair<double, double>, std::shared_ptr<const rt::Dynamics>> dynamics;
    auto dynamics_on = [&](double t0, double t1) {
      auto& d = dynamics[{t0, t1}];
      if (!d) d = lower_dynamics(model.system, sol.grid, std::pair{t0, t1});
      return d;
    };
    auto lower_stage = [&](std::size_t id, const std::vector<std::size_t>& group) {
      const Stage& s = plan.stages[id];
      rt::Stage st;
      st.name = fmt::format("stage {}", id + 1);
      st.t0 = s.t0;
      st.t1 = s.t1;
      st.dynamics = dynamics_on(s.t0, s.t1);
      auto tube = [&](const Expr& e) -> rt::Source {
        if (e->op == Op::stage_value && !e->at) {
          auto it = std::find(group.begin(), group.end(), e->index);
          if (it == group.end()) throw std::logic_error("lockstep reference outside its group");
          return rt::Source::stage_value(static_cast<std::size_t>(it - group.begin()));
        }
        if (deps(e).stage_lockstep) {
          // a composite lockstep tube (e.g. min(S2, V_W(x, t))): evaluated by
          // the runtime at every step from the group's values at that same t
          std::vector<std::size_t> reads;
          std::vector<std::size_t> ids;
          for (auto k : deps(e).stages) {
            auto it = std::find(group.begin(), group.end(), k);
            if (it == group.end()) continue;  // a fixed-time reference, read from `values`
            reads.push_back(static_cast<std::size_t>(it - group.begin()));
            ids.push_back(k);
          }
          auto snapshot = std::make_shared<StageValues>();
          snapshot->results.resize(values.results.size());
          for (auto k : deps(e).stages)
            if (k < values.results.size()) snapshot->results[k].value_t0 = values.results[k].value_t0;
          return rt::Source::stage_field(
              reads, [e, grid, snapshot, ids](double t, std::span<const std::span<const double>> stage_values,
                                             std::span<double> out) {
                Lockstep read = [&](std::size_t k, double) -> std::span<const double> {
                  auto it = std::find(ids.begin(), ids.end(), k);
                  if (it == ids.end()) throw std::logic_error("lockstep reference outside its group");
                  return stage_values[static_cast<std::size_t>(it - ids.begin())];
                };
                evaluate_field(e, *grid, t, *snapshot, out, &read);
              });
        }
        return plain_source(e, grid, values, s.t1);
      };
      st.target = tube(s.target);
      st.constraint = tube(s.constraint);
      {
        std::vector<double> l(grid->size());
        if (auto c = s.terminal.constant())
          st.terminal = rt::Source::constant(*c);
        else {
          evaluate_field(s.terminal, *grid, s.t1, values, l);
          st.terminal = rt::Source::field(std::move(l));
          // a downstream stage's value is extended beyond the edges as
          // that stage extended it (runtime/edge_bounds.hpp), and its step
          // bounds carry over
          if (s.terminal->op == Op::stage_value && s.terminal->at && s.terminal->index < values.results.size()) {
            const rt::StageResult& down = values.results[s.terminal->index];
            st.terminal_ghosts = std::make_shared<const rt::EdgeGhosts>(down.edge_ghosts);
            st.terminal_bounds = down.step_bounds;
          }
        }
      }
      if (!s.solve_once)
        for (double t : options.output_times)
          if (t >= s.t0 && t <= s.t1) st.output_times.push_back(t);
      return st;
    };
    auto run = [&](const std::vector<std::size_t>& ids, std::vector<rt::Stage> stages) {
      rt::SolverSettings settings = options.solver;
      if (options.progress) {
        auto cb = options.progress;
        settings.progress = [cb, ids](std::size_t k, double t, std::size_t steps) { cb(ids[k], t, steps); };
      }
      rt::GroupResult gr;
      try {
        gr = rt::solve_group(sol.grid, stages, settings);
      } catch (const rt::SolveError& e) {
        throw rt::SolveError(ids.at(std::min(e.stage(), ids.size() - 1)), e.what());
      }
      sol.steps += gr.steps;
      for (std::size_t k = 0; k < ids.size(); ++k) values.results[ids[k]] = gr.stages[k];
      if (options.unit_done) options.unit_done(ids, gr);
    };
    std::vector<rt::Stage> stages;
    for (auto id : unit) stages.push_back(lower_stage(id, unit));
    run(unit, std::move(stages));
  }
  sol.answer = answer_field(plan, sol.grid, values);
  sol.stages = std::move(values.results);
  sol.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return sol;
}

}  // namespace hjc
