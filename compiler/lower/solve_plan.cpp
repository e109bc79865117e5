// solve_plan: materialize each lowered unit and solve it (see solve_plan.hpp).
#include "compiler/lower/solve_plan.hpp"

#include "compiler/lower/recurrence_clock.hpp"
#include "runtime/aligned.hpp"
#include "runtime/communicator.hpp"
#include "runtime/sub_field.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace hjc {

namespace {

using Kind = LoweredSource::Kind;
using Lockstep = std::function<std::span<const double>(std::size_t, double)>;

/// Copies of the solved values `e` reads at fixed times (for sources the
/// runtime evaluates later).
std::shared_ptr<StageValues> snapshot_of(const Expr& e, const StageValues& values) {
  auto snapshot = std::make_shared<StageValues>();
  snapshot->results.resize(values.results.size());
  for (auto k : deps(e).stages)
    if (k < values.results.size()) snapshot->results[k].value_t0 = values.results[k].value_t0;
  return snapshot;
}

rt::Source materialize(const LoweredSource& s, const std::shared_ptr<const rt::Grid>& grid,
                       const StageValues& values) {
  switch (s.kind) {
    case Kind::constant: return rt::Source::constant(*s.expr.constant());
    case Kind::field: {
      std::vector<double> out;
      out.reserve(grid->size());
      rt::prepare_for_writing(out.data(), grid->size() * sizeof(double));  // one call, not a fault per page
      out.resize(grid->size());
      evaluate_field(s.expr, *grid, s.at, values, out);
      return rt::Source::field(std::move(out));
    }
    case Kind::time_field:
      return rt::Source::time_field([e = s.expr, grid, snapshot = snapshot_of(s.expr, values)](
                                        double t, std::span<double> out) { evaluate_field(e, *grid, t, *snapshot, out); });
    case Kind::stage_value: return rt::Source::stage_value(s.slot);
    case Kind::stage_field:
      return rt::Source::stage_field(
          s.slots, [e = s.expr, grid, snapshot = snapshot_of(s.expr, values), ids = s.ids](
                       double t, std::span<const std::span<const double>> stage_values, std::span<double> out) {
            Lockstep read = [&](std::size_t k, double) -> std::span<const double> {
              auto it = std::find(ids.begin(), ids.end(), k);
              if (it == ids.end()) throw std::logic_error("lockstep reference outside its group");
              return stage_values[static_cast<std::size_t>(it - ids.begin())];
            };
            evaluate_field(e, *grid, t, *snapshot, out, &read);
          });
  }
  throw std::logic_error("materialize: unknown source kind");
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

/// For each plan stage: the last unit whose sources read its V(., t0) or
/// its edge ghosts (units.size(): the answer reads it; its own unit at least).
std::vector<std::size_t> last_readers(const LoweredPlan& lowered) {
  std::vector<std::size_t> last(lowered.stages, 0);
  auto note = [&](const LoweredSource& s, std::size_t u) {
    if (s.kind == Kind::constant || s.kind == Kind::stage_value) return;
    for (auto k : deps(s.expr).stages)
      if (k < last.size()) last[k] = std::max(last[k], u);
  };
  for (std::size_t u = 0; u < lowered.units.size(); ++u) {
    const LoweredUnit& unit = lowered.units[u];
    for (const auto& d : unit.dynamics)
      for (const auto* v : {&d.f0, &d.G, &d.D})
        for (const auto& c : *v) note(c, u);
    for (const auto& st : unit.stages) {
      if (st.id < last.size()) last[st.id] = std::max(last[st.id], u);
      for (const auto* c : {&st.target, &st.constraint, &st.terminal}) note(*c, u);
      if (st.terminal_from && *st.terminal_from < last.size())
        last[*st.terminal_from] = std::max(last[*st.terminal_from], u);
    }
  }
  note(lowered.answer, lowered.units.size());
  return last;
}

/// A coefficient of one axis (coefficient_axis): its values along that
/// axis, evaluated on the grid's line through it (two nodes on every other
/// axis, the least a grid has), so each is the value of the whole grid's
/// nodes at that index, bit for bit.
rt::Source axis_source(const LoweredSource& s, const rt::Grid& grid, std::size_t axis) {
  const int ax = static_cast<int>(axis);
  rt::GridPart line = grid.part();
  for (int k = 0; k < grid.dims(); ++k)
    if (k != ax) {
      const auto ku = static_cast<std::size_t>(k);
      line.origin[ku] = 0;
      line.extent[ku] = 2;
      line.halo_lo[ku] = line.halo_hi[ku] = false;
    }
  const rt::Grid g(grid.axes(), line);
  std::vector<double> all(g.size());
  evaluate_field(s.expr, g, s.at, StageValues{}, all);
  std::vector<double> values(grid.extent(ax));
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = all[i * g.stride(ax)];
  return rt::Source::axis_field(ax, std::move(values));
}

/// A dynamics coefficient: an axis field where it reads one axis only.
rt::Source coefficient(const LoweredSource& s, const std::shared_ptr<const rt::Grid>& grid, const StageValues& none) {
  if (const auto axis = coefficient_axis(s, static_cast<std::size_t>(grid->dims()))) return axis_source(s, *grid, *axis);
  return materialize(s, grid, none);
}

/// A field of the axes `spanned` (rt::Source::sub_field: its values on the
/// grid those axes span, not one per node), evaluated, as axis_source does,
/// on the grid with two nodes on every other axis, so that each is the whole
/// grid's value at those indices, bit for bit.
rt::Source sub_source(const LoweredSource& s, const std::vector<std::size_t>& spanned,
                      const std::shared_ptr<const rt::Grid>& grid, const StageValues& values) {
  std::vector<int> axes;
  for (std::size_t k : spanned) axes.push_back(static_cast<int>(k));
  rt::GridPart part = grid->part();
  for (int k = 0; k < grid->dims(); ++k)
    if (std::find(axes.begin(), axes.end(), k) == axes.end()) {
      const auto ku = static_cast<std::size_t>(k);
      part.origin[ku] = 0;
      part.extent[ku] = 2;
      part.halo_lo[ku] = part.halo_hi[ku] = false;
    }
  const rt::Grid g(grid->axes(), part);
  std::vector<double> all(g.size());
  evaluate_field(s.expr, g, s.at, values, all);
  return rt::Source::sub_field(axes, rt::sub_values(g, axes, all));
}

/// The arrays of the grid that targets and constraints evaluate to, so that
/// stages that read the same one share it: the same expression (the same
/// node of the model) at the same time, or at any time where it reads no t,
/// and no stage value. The warehouse's collision constraint q is one array
/// for both of its stages: the first one's traced ghosts (edge_bounds.hpp)
/// still hold it when the second is materialized, and the second's lazy
/// ceilings then read both stages' tubes without a copy.
class FieldCache {
 public:
  std::shared_ptr<const std::vector<double>> find(const LoweredSource& s) const {
    if (!shareable(s)) return nullptr;
    for (const Entry& e : entries_)
      if (e.node == s.expr.ref().get() && (e.timeless || e.at == s.at))
        if (auto d = e.data.lock()) return d;
    return nullptr;
  }
  void add(const LoweredSource& s, const std::shared_ptr<const std::vector<double>>& data) {
    if (!shareable(s) || !data) return;
    std::erase_if(entries_, [](const Entry& e) { return e.data.expired(); });
    entries_.push_back(Entry{s.expr.ref().get(), s.at, !deps(s.expr).time, data});
  }

 private:
  struct Entry {
    const ExprNode* node;
    double at;
    bool timeless;
    std::weak_ptr<const std::vector<double>> data;
  };
  static bool shareable(const LoweredSource& s) { return s.kind == Kind::field && deps(s.expr).stages.empty(); }
  std::vector<Entry> entries_;
};

/// A target or constraint: a field of the axes it reads where it reads
/// fewer than all (tube_axes), a min or max of such fields where its
/// operands do (tube_fold: the solver folds them a block at a time), else
/// an array of the grid (one per expression, with a cache).
rt::Source tube(const LoweredSource& s, const std::shared_ptr<const rt::Grid>& grid, const StageValues& values,
                FieldCache* cache = nullptr) {
  const auto dims = static_cast<std::size_t>(grid->dims());
  if (const auto spanned = tube_axes(s, dims)) return sub_source(s, *spanned, grid, values);
  if (const auto fold = tube_fold(s, dims)) {
    std::vector<rt::Source> parts;
    for (std::size_t k = 0; k < fold->operands.size(); ++k) {
      LoweredSource o = s;
      o.expr = fold->operands[k];
      parts.push_back(sub_source(o, fold->axes[k], grid, values));
    }
    return fold->is_min ? rt::Source::min_of(std::move(parts)) : rt::Source::max_of(std::move(parts));
  }
  if (cache)
    if (auto shared = cache->find(s)) return rt::Source::field(std::move(shared));
  rt::Source out = materialize(s, grid, values);
  if (cache && out.kind == rt::Source::Kind::field) cache->add(s, out.data);
  return out;
}

/// Whether a stage may keep the traced ghosts of its terminal: every field
/// of the grid they hold is one of its own tubes. Otherwise they would keep
/// the traced stage's fields alive beside the stage's own.
bool shares_fields(const rt::Stage& st, const rt::EdgeGhosts& g) {
  return std::all_of(g.fields.begin(), g.fields.end(), [&](const auto& f) {
    return (st.target.kind == rt::Source::Kind::field && st.target.data == f) ||
           (st.constraint.kind == rt::Source::Kind::field && st.constraint.data == f);
  });
}

rt::Stage materialize_stage(const LoweredStage& s, std::shared_ptr<const rt::Dynamics> dynamics,
                            const std::shared_ptr<const rt::Grid>& grid, const StageValues& values,
                            FieldCache* cache);

}  // namespace

std::shared_ptr<const rt::Dynamics> materialize(const LoweredDynamics& lowered, const System& system,
                                                const rt::Grid& grid_in) {
  auto grid = std::make_shared<const rt::Grid>(grid_in);
  auto dyn = std::make_shared<rt::Dynamics>(rt::Dynamics::zeros(system.dims(), system.nu, system.nd));
  const StageValues none;
  for (std::size_t i = 0; i < lowered.f0.size(); ++i) dyn->f0[i] = coefficient(lowered.f0[i], grid, none);
  for (std::size_t i = 0; i < lowered.G.size(); ++i) dyn->G[i] = coefficient(lowered.G[i], grid, none);
  for (std::size_t i = 0; i < lowered.D.size(); ++i) dyn->D[i] = coefficient(lowered.D[i], grid, none);
  dyn->U = input_set(system.controls);
  dyn->Dset = input_set(system.disturbances);
  return dyn;
}

std::shared_ptr<const rt::Dynamics> runtime_dynamics(const System& system, const rt::Grid& grid) {
  return materialize(lower_dynamics(system), system, grid);
}

rt::Stage materialize(const LoweredStage& s, std::shared_ptr<const rt::Dynamics> dynamics,
                      const std::shared_ptr<const rt::Grid>& grid, const StageValues& values) {
  return materialize_stage(s, std::move(dynamics), grid, values, nullptr);
}

namespace {

rt::Stage materialize_stage(const LoweredStage& s, std::shared_ptr<const rt::Dynamics> dynamics,
                            const std::shared_ptr<const rt::Grid>& grid, const StageValues& values,
                            FieldCache* cache) {
  rt::Stage st;
  st.name = fmt::format("stage {}", s.id + 1);
  st.t0 = s.t0;
  st.t1 = s.t1;
  st.dynamics = std::move(dynamics);
  st.target = tube(s.target, grid, values, cache);
  st.constraint = tube(s.constraint, grid, values, cache);
  st.terminal = materialize(s.terminal, grid, values);
  // a downstream stage's value is extended beyond the edges as that stage
  // extended it (runtime/edge_bounds.hpp), and its step bounds carry over
  if (s.terminal_from && *s.terminal_from < values.results.size()) {
    const rt::StageResult& down = values.results[*s.terminal_from];
    st.terminal_ghosts = down.edge_ghosts;
    st.terminal_bounds = down.step_bounds;
    // traced ghosts that would keep the downstream stage's fields alive
    // beside this stage's own: stored ones instead
    if (st.terminal_ghosts && st.terminal_ghosts->traced() && !shares_fields(st, *st.terminal_ghosts))
      st.terminal_ghosts = std::make_shared<const rt::EdgeGhosts>(rt::stored_ghosts(*grid, *st.terminal_ghosts));
  }
  st.output_times = s.output_times;
  if (s.converge) st.converge = rt::Stage::Convergence{s.converge->tolerance, s.converge->window, s.converge->band};
  return st;
}

/// A result's traced ghosts as stored ones (once no stage keeps them
/// traced: they would keep that stage's fields alive).
void store_ghosts(rt::StageResult& r, const rt::Grid& grid) {
  if (r.edge_ghosts && r.edge_ghosts->traced())
    r.edge_ghosts = std::make_shared<const rt::EdgeGhosts>(rt::stored_ghosts(grid, *r.edge_ghosts));
}

}  // namespace

std::vector<double> answer_field(const Plan& plan, const rt::Grid& grid, const StageValues& values) {
  std::vector<double> out(grid.size());
  evaluate_field(plan.answer, grid, 0.0, values, out);
  return out;
}

PlanSolution solve_plan(const Model& model, const Plan& plan, const DriverOptions& options,
                        std::optional<std::vector<rt::Axis>> axes) {
  auto t_start = std::chrono::steady_clock::now();
  const LoweredPlan lowered = lower(model, plan, {std::move(axes), options.output_times, options.output_every, options.converge});
  PlanSolution sol;
  // a distributed solve runs on this rank's part of the grid (halos included)
  sol.grid = options.solver.domain ? options.solver.domain->part : rt::Grid(lowered.axes);
  auto grid = std::make_shared<const rt::Grid>(sol.grid);
  StageValues values;
  values.results.resize(plan.stages.size());
  const std::vector<std::size_t> last = last_readers(lowered);
  // the stages whose value some stage reads as its terminal l: only theirs need edge ghosts
  std::vector<bool> read_as_terminal(plan.stages.size(), false);
  for (const auto& unit : lowered.units)
    for (const auto& s : unit.stages)
      if (s.terminal_from && *s.terminal_from < read_as_terminal.size()) read_as_terminal[*s.terminal_from] = true;

  FieldCache cache;
  for (std::size_t u = 0; u < lowered.units.size(); ++u) {
    const LoweredUnit& unit = lowered.units[u];
    // the dynamics restricted to the unit's slices; released with the unit
    std::vector<std::shared_ptr<const rt::Dynamics>> dynamics;
    for (const auto& d : unit.dynamics) dynamics.push_back(materialize(d, model.system, sol.grid));
    std::vector<std::size_t> ids;
    std::vector<rt::Stage> stages;
    for (const auto& s : unit.stages) {
      ids.push_back(s.id);
      if (s.recur) continue;  // materialized per block of its clock (below)
      stages.push_back(materialize_stage(s, dynamics[s.dynamics], grid, values, &cache));
      stages.back().keep_edge_ghosts = read_as_terminal[s.id];
    }
    // traced ghosts that no stage of this unit keeps traced are stored from here on
    for (auto& r : values.results)
      if (r.edge_ghosts && r.edge_ghosts->traced() &&
          std::none_of(stages.begin(), stages.end(), [&](const rt::Stage& st) { return st.terminal_ghosts == r.edge_ghosts; }))
        store_ghosts(r, sol.grid);
    // the values no later unit reads, once this unit's sources have them
    // (the stages hold what they read; the caller had each at its unit's end)
    if (!options.keep_stage_values) {
      bool freed = false;
      for (std::size_t k = 0; k < last.size(); ++k)
        if (last[k] <= u && (!values.results[k].value_t0.empty() || values.results[k].edge_ghosts)) {
          std::vector<double>().swap(values.results[k].value_t0);
          values.results[k].edge_ghosts.reset();
          freed = true;
        }
      if (freed) rt::release_free_memory();
    }
    rt::SolverSettings settings = options.solver;
    if (options.progress)
      settings.progress = [cb = options.progress, ids](std::size_t k, double t, std::size_t steps) {
        cb(ids[k], t, steps);
      };
    if (options.snapshot)
      settings.snapshot_sink = [cb = options.snapshot, ids](std::size_t k, double t, std::span<const double> v) {
        cb(ids[k], t, v);
      };
    rt::GroupResult gr;
    try {
      if (unit.stages.size() == 1 && unit.stages[0].recur) {
        // a recurrence: block by block on its clock, its target (the reset) reading its own V(., 0)
        const LoweredStage& s = unit.stages[0];
        const bool ghosts = read_as_terminal[s.id];
        auto make = [&] {
          rt::Stage st = materialize_stage(s, dynamics[s.dynamics], grid, values, &cache);
          st.keep_edge_ghosts = ghosts;
          return st;
        };
        auto target = [&] { return tube(s.target, grid, values); };
        gr = solve_recurrence(sol.grid, make, target, values.results[s.id].value_t0, s.clock_steps, s.recur_horizon,
                              *s.recur, settings);
      } else {
        gr = rt::solve_group(sol.grid, std::move(stages), settings);  // it releases each terminal once read
      }
    } catch (const rt::SolveError& e) {
      throw rt::SolveError(ids.at(std::min(e.stage(), ids.size() - 1)), e.what());
    }
    sol.steps += gr.steps;
    if (options.stage_value)
      for (std::size_t k = 0; k < ids.size(); ++k) options.stage_value(ids[k], gr.stages[k].value_t0);
    if (options.unit_done) options.unit_done(ids, gr);  // before the results move on
    for (std::size_t k = 0; k < ids.size(); ++k) values.results[ids[k]] = std::move(gr.stages[k]);
    // the traced ghosts no later unit reads: stored, so that they release their stage's fields
    for (std::size_t k = 0; k < last.size(); ++k)
      if (last[k] <= u) store_ghosts(values.results[k], sol.grid);
  }
  sol.answer = answer_field(plan, sol.grid, values);
  sol.stages = std::move(values.results);
  sol.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return sol;
}

}  // namespace hjc
