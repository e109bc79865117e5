#include "runtime/sources.hpp"

#include <fmt/core.h>

#include <cmath>

namespace hjc::rt {

std::string where(const Grid& grid, std::size_t node) {
  std::vector<double> x(static_cast<std::size_t>(grid.dims()));
  grid.point(node, x);
  std::string s = "(";
  for (int k = 0; k < grid.dims(); ++k) {
    if (k > 0) s += ", ";
    s += fmt::format("{}={:.6g}", grid.axis(k).name.empty() ? fmt::format("x{}", k) : grid.axis(k).name,
                     x[static_cast<std::size_t>(k)]);
  }
  return s + ")";
}

Compiled compile_source(const Source& src, const Grid& grid, std::size_t stage, std::string name, bool coefficient) {
  Compiled c;
  c.kind = src.kind;
  c.value = src.value;
  c.stage = src.stage;
  c.name = std::move(name);
  c.coefficient = coefficient;
  const std::size_t n = grid.size();
  switch (src.kind) {
    case Source::Kind::constant:
      if (std::isnan(src.value) || (coefficient && !std::isfinite(src.value)))
        throw SolveError(stage, fmt::format("stage {}: {} is the constant {}", stage, c.name, src.value));
      break;
    case Source::Kind::field: {
      if (!src.data || src.data->size() != n)
        throw SolveError(stage, fmt::format("stage {}: {} has {} values, the grid {} nodes", stage, c.name,
                                            src.data ? src.data->size() : 0, n));
      c.data = src.data->data();
      for (std::size_t i = 0; i < n; ++i) {
        const double x = c.data[i];
        if (std::isnan(x) || (coefficient && !std::isfinite(x)))
          throw SolveError(stage, fmt::format("stage {}: {} is {} at node {} {}", stage, c.name, x, grid.whole_flat(i), where(grid, i)));
      }
      break;
    }
    case Source::Kind::axis_field: {
      if (!coefficient) throw SolveError(stage, fmt::format("stage {}: {} cannot vary along one axis only", stage, c.name));
      if (src.axis < 0 || src.axis >= grid.dims())
        throw SolveError(stage, fmt::format("stage {}: {} varies along axis {}, the grid has {}", stage, c.name,
                                            src.axis, grid.dims()));
      const std::size_t m = grid.extent(src.axis);
      if (!src.data || src.data->size() != m)
        throw SolveError(stage, fmt::format("stage {}: {} has {} values, axis {} {} nodes", stage, c.name,
                                            src.data ? src.data->size() : 0, src.axis, m));
      c.axis = src.axis;
      c.data = src.data->data();
      for (std::size_t i = 0; i < m; ++i)
        if (!std::isfinite(c.data[i])) {  // the same at every node with this index: name the index
          const Axis& a = grid.axis(src.axis);
          const std::string axis_name = a.name.empty() ? fmt::format("x{}", src.axis) : a.name;
          throw SolveError(stage, fmt::format("stage {}: {} is {} at {}={:.6g} (node {} of {} along {})", stage,
                                              c.name, std::isnan(c.data[i]) ? "nan" : fmt::format("{}", c.data[i]),
                                              axis_name, grid.coord(src.axis, i), grid.global_index(src.axis, i),
                                              a.nodes, axis_name));
        }
      break;
    }
    case Source::Kind::sub_field: {
      if (coefficient)
        throw SolveError(stage, fmt::format("stage {}: {} cannot be a field of some axes", stage, c.name));
      std::size_t m = 1;
      for (std::size_t j = 0; j < src.axes.size(); ++j) {
        const int k = src.axes[j];
        if (k < 0 || k >= grid.dims() || (j > 0 && src.axes[j - 1] >= k))
          throw SolveError(stage, fmt::format("stage {}: {} varies along axes that are not increasing axes of the "
                                              "grid's {}", stage, c.name, grid.dims()));
        m *= grid.extent(k);
      }
      if (!src.data || src.data->size() != m)
        throw SolveError(stage, fmt::format("stage {}: {} has {} values, its axes {} nodes", stage, c.name,
                                            src.data ? src.data->size() : 0, m));
      c.data = src.data->data();
      c.sub = std::make_shared<const SubField>(grid, src.axes, *src.data);
      for (std::size_t i = 0; i < m; ++i)
        if (std::isnan(c.data[i])) {  // the same at every node with these indices: name the first such node
          std::size_t flat = 0, rest = i;
          for (std::size_t j = src.axes.size(); j-- > 0;) {
            const std::size_t nk = grid.extent(src.axes[j]);
            flat += (rest % nk) * grid.stride(src.axes[j]);
            rest /= nk;
          }
          throw SolveError(stage, fmt::format("stage {}: {} is nan at node {} {}", stage, c.name, grid.whole_flat(flat),
                                              where(grid, flat)));
        }
      break;
    }
    case Source::Kind::time_field:
      if (!src.callback) throw SolveError(stage, fmt::format("stage {}: {} has no callback", stage, c.name));
      c.callback = src.callback;
      c.buffer.assign(n, 0.0);
      c.data = c.buffer.data();
      break;
    case Source::Kind::stage_value:
      if (coefficient) throw SolveError(stage, fmt::format("stage {}: {} cannot be a stage value", stage, c.name));
      break;
    case Source::Kind::min_of:
    case Source::Kind::max_of:
      if (coefficient) throw SolveError(stage, fmt::format("stage {}: {} cannot be a min/max of sources", stage, c.name));
      if (!src.args || src.args->empty())
        throw SolveError(stage, fmt::format("stage {}: {} is a min/max of nothing", stage, c.name));
      for (std::size_t k = 0; k < src.args->size(); ++k)
        c.args.push_back(compile_source((*src.args)[k], grid, stage, fmt::format("{} operand {}", c.name, k), false));
      if (is_sub_fold(src)) {  // kept as its operands, folded a block at a time: a sub field of several parts
        std::vector<SubField> parts;
        for (const Compiled& a : c.args) parts.push_back(*a.sub);
        c.sub = std::make_shared<const SubField>(SubField::fold(src.kind == Source::Kind::min_of, parts));
        c.kind = Source::Kind::sub_field;
        c.args.clear();  // the operands' views live on in c.sub (their values are the Source's)
        break;
      }
      c.buffer.assign(n, 0.0);
      c.data = c.buffer.data();
      break;
    case Source::Kind::stage_field:
      if (coefficient) throw SolveError(stage, fmt::format("stage {}: {} cannot read stage values", stage, c.name));
      if (!src.stage_callback) throw SolveError(stage, fmt::format("stage {}: {} has no callback", stage, c.name));
      c.reads = src.reads;
      c.stage_callback = src.stage_callback;
      c.buffer.assign(n, 0.0);
      c.data = c.buffer.data();
      break;
  }
  return c;
}

void evaluate_source(Compiled& c, const Grid& grid, double t, std::size_t stage) {
  if (c.kind != Source::Kind::time_field || c.evaluated_at == t) return;
  c.callback(t, std::span<double>(c.buffer));
  c.evaluated_at = t;
  const std::size_t n = c.buffer.size();
  const double* x = c.buffer.data();
  int bad = 0;
  if (c.coefficient) {
    for (std::size_t i = 0; i < n; ++i) bad |= static_cast<int>(!(std::fabs(x[i]) <= std::numeric_limits<double>::max()));
  } else {
    for (std::size_t i = 0; i < n; ++i) bad |= static_cast<int>(x[i] != x[i]);
  }
  if (bad) {
    for (std::size_t i = 0; i < n; ++i)
      if (std::isnan(x[i]) || (c.coefficient && !std::isfinite(x[i])))
        throw SolveError(stage, fmt::format("stage {}: {} is {} at t={} at node {} {}", stage, c.name, x[i], t,
                                            grid.whole_flat(i), where(grid, i)));
  }
}

std::optional<std::size_t> latest_stage_read(const Source& s) {
  if (s.kind == Source::Kind::stage_value) return s.stage;
  std::optional<std::size_t> m;
  if (s.kind == Source::Kind::stage_field)
    for (std::size_t r : s.reads)
      if (!m || r > *m) m = r;
  if ((s.kind == Source::Kind::min_of || s.kind == Source::Kind::max_of) && s.args)
    for (const Source& a : *s.args)
      if (const auto r = latest_stage_read(a); r && (!m || *r > *m)) m = r;
  return m;
}

void validate_group(const Grid& grid, std::span<const Stage> group, const SolverSettings& settings) {
  if (group.empty()) throw SolveError(0, "empty stage group");
  if (!(settings.cfl > 0.0 && std::isfinite(settings.cfl)))
    throw SolveError(0, fmt::format("CFL number must be positive, got {}", settings.cfl));
  if (settings.rk_order < 1 || settings.rk_order > 3)
    throw SolveError(0, fmt::format("Runge-Kutta order must be 1, 2 or 3, got {}", settings.rk_order));
  if (settings.threads < 0) throw SolveError(0, fmt::format("threads must be >= 0, got {}", settings.threads));
  const double t0 = group[0].t0, t1 = group[0].t1;
  for (std::size_t k = 0; k < group.size(); ++k) {
    const Stage& st = group[k];
    const std::string who = fmt::format("stage {} ('{}')", k, st.name);
    if (!(std::isfinite(st.t0) && std::isfinite(st.t1) && st.t0 < st.t1))
      throw SolveError(k, fmt::format("{}: time slice [{}, {}] needs finite t0 < t1", who, st.t0, st.t1));
    if (st.t0 != t0 || st.t1 != t1)
      throw SolveError(k, fmt::format("{}: lockstep stages share one time slice; [{}, {}] differs from [{}, {}]", who,
                                      st.t0, st.t1, t0, t1));
    if (!st.dynamics) throw SolveError(k, who + ": no dynamics");
    const Dynamics& d = *st.dynamics;
    if (d.n != static_cast<std::size_t>(grid.dims()))
      throw SolveError(k, fmt::format("{}: dynamics have {} states but the grid has {} axes", who, d.n, grid.dims()));
    if (d.f0.size() != d.n || d.G.size() != d.n * d.nu || d.D.size() != d.n * d.nd)
      throw SolveError(k, fmt::format("{}: dynamics need {} f0, {} G and {} D sources, got {}, {}, {}", who, d.n,
                                      d.n * d.nu, d.n * d.nd, d.f0.size(), d.G.size(), d.D.size()));
    if (d.U.dim() != d.nu)
      throw SolveError(k, fmt::format("{}: control set has dimension {}, the dynamics {} controls", who, d.U.dim(), d.nu));
    if (d.Dset.dim() != d.nd)
      throw SolveError(k, fmt::format("{}: disturbance set has dimension {}, the dynamics {} disturbances", who,
                                      d.Dset.dim(), d.nd));
    if (auto e = d.U.validate(); !e.empty()) throw SolveError(k, who + ": control set: " + e);
    if (auto e = d.Dset.validate(); !e.empty()) throw SolveError(k, who + ": disturbance set: " + e);
    for (double to : st.output_times)
      if (!(to >= st.t0 && to <= st.t1))
        throw SolveError(k, fmt::format("{}: output time {} is outside [{}, {}]", who, to, st.t0, st.t1));
    if (st.converge.has_value() != group[0].converge.has_value() ||
        (st.converge && (st.converge->tolerance != group[0].converge->tolerance ||
                         st.converge->window != group[0].converge->window)))
      throw SolveError(k, who + ": the stages of a lockstep group converge together, with one tolerance and window");
    if (st.converge) {
      const auto& c = *st.converge;
      if (!(c.tolerance > 0.0 && std::isfinite(c.tolerance)))
        throw SolveError(k, fmt::format("{}: the convergence tolerance must be positive, got {}", who, c.tolerance));
      if (!(c.window > 0.0 && c.window <= st.t1 - st.t0))
        throw SolveError(k, fmt::format("{}: the convergence window must be in (0, {}], got {}", who, st.t1 - st.t0,
                                        c.window));
      for (double to : st.output_times)
        if (to != st.t1)
          throw SolveError(k, fmt::format("{}: a stage solved to convergence keeps no snapshot (at t = {}): its value "
                                          "does not depend on t",
                                          who, to));
      auto timed = [](const Source& src, auto&& self) -> bool {
        if (src.kind == Source::Kind::time_field) return true;
        if (src.args)
          for (const Source& a : *src.args)
            if (self(a, self)) return true;
        return false;
      };
      for (const auto& [what, src] : {std::pair<const char*, const Source*>{"target r", &st.target},
                                      std::pair<const char*, const Source*>{"constraint q", &st.constraint}})
        if (timed(*src, timed))
          throw SolveError(k, fmt::format("{}: cannot be solved to convergence: its {} depends on t", who, what));
      if (st.dynamics)
        for (const auto* v : {&st.dynamics->f0, &st.dynamics->G, &st.dynamics->D})
          for (const Source& c2 : *v)
            if (c2.kind == Source::Kind::time_field)
              throw SolveError(k, who + ": cannot be solved to convergence: its dynamics depend on t");
    }
    for (const Source* s : {&st.target, &st.constraint, &st.terminal})
      if (const auto bad = latest_stage_read(*s); bad && *bad >= k)
        throw SolveError(k, fmt::format("{}: a tube may read only an earlier stage of the group, not stage {}", who,
                                        *bad));
  }
}

}  // namespace hjc::rt
