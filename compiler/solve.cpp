#include "compiler/solve.hpp"

#include "compiler/lower/memory_budget.hpp"

#include "compiler/estimate/coarse_solve.hpp"
#include "compiler/lower/lower.hpp"
#include "compiler/lower/solve_plan.hpp"
#include "compiler/version.hpp"
#include "runtime/communicator.hpp"
#include "runtime/decomposition.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>
#include <thread>

namespace hjc {

namespace {

/// Thrown from the progress callback to stop the solver between steps.
struct StopRequested {};

/// The stages whose V(., t) is the answer's on their slice: the answer stage
/// (when the answer is exactly V_k(x, 0)) and the stages its terminal port
/// reads, transitively.
std::vector<bool> answer_chain(const Plan& plan) {
  std::vector<bool> chain(plan.stages.size(), false);
  if (!plan.answer_stage) return chain;
  const auto& a = *plan.answer.ref();
  if (a.op != Op::stage_value || a.index != *plan.answer_stage) return chain;
  std::optional<std::size_t> k = plan.answer_stage;
  while (k && *k < chain.size() && !chain[*k] && !plan.stages[*k].solve_once) {
    chain[*k] = true;
    k = plan.stages[*k].downstream;
  }
  return chain;
}

}  // namespace

Solution solve(const Model& model, const Plan& plan, const SolveOptions& options) {
  return solve(model, plan, resolve_settings(model, plan.spec, options), options);
}

namespace {

/// A runtime error as a SolveFailure that names the stage by its plan number.
SolveFailure solve_failure(const Plan& plan, const rt::SolveError& e) {
  const std::size_t k = e.stage();
  // The runtime names the stage by its index in the group ("stage 0: ..."); we name it by the plan's.
  std::string what = e.what();
  if (what.rfind("stage ", 0) == 0)
    if (auto colon = what.find(": "); colon != std::string::npos && colon < 12) what = what.substr(colon + 2);
  if (k >= plan.stages.size()) return SolveFailure(what);
  const PlanStage& st = plan.stages[k];
  const std::string slice = st.converge ? fmt::format("[{:g}, inf)", st.t0) : fmt::format("[{:g}, {:g}]", st.t0, st.t1);
  return SolveFailure(fmt::format("stage {} (t in {}, {}): {}", k + 1, slice, st.formula, what));
}

/// solve_plan(), its failures as SolveFailures (interrupted, a stage's error, out of memory).
PlanSolution run_plan(const Model& model, const Plan& plan, const DriverOptions& po, const ResolvedSettings& settings) {
  try {
    return solve_plan(model, plan, po, settings.axes);
  } catch (const StopRequested&) {
    SolveFailure f("interrupted");
    f.interrupted = true;
    throw f;
  } catch (const rt::SolveError& e) {
    throw solve_failure(plan, e);
  } catch (const std::bad_alloc&) {
    throw SolveFailure("out of memory while solving (try --nodes for a coarser grid or --max-memory)");
  }
}

/// A stage's snapshot times as the file lists them, ascending: its t0 (the
/// value V(., t0) the solve hands back) and the output times in its slice
/// (lower.hpp's snapshot_times: the times its solve stops at).
std::vector<double> file_times(const PlanStage& st, const ResolvedSettings& settings) {
  std::vector<double> ts{st.t0};
  if (st.converge) return ts;  // the limit: V at every t >= t0
  if (st.recur) {  // V on the clock's nodes
    for (double t : clock_times(st.t0, st.t1, st.clock_steps)) ts.push_back(t);
    return ts;
  }
  for (double t : snapshot_times(st.t0, st.t1, st.solve_once, settings.output_times, settings.output_every))
    if (std::abs(t - st.t0) > 1e-9) ts.push_back(t);
  std::sort(ts.begin(), ts.end());
  return ts;
}

/// What the file holds but the values: the grid, the stages with their
/// snapshot times, and the spec, plan and settings they came from. A
/// distributed solve's file is this rank's piece; `streamed`: the arrays
/// handed to the stream are the rank's part (halos included).
rt::ValueFile file_layout(const Model& model, const Plan& plan, const ResolvedSettings& settings,
                          const rt::Subdomain* domain, bool streamed) {
  rt::ValueFile vf;
  vf.axes = settings.axes;
  if (domain) {
    rt::ValuePiece piece;
    for (int k = 0; k < domain->whole.dims(); ++k) {
      const auto ku = static_cast<std::size_t>(k);
      piece.start.push_back(domain->layout.begin[ku]);
      piece.count.push_back(domain->layout.count[ku]);
      if (streamed) {
        piece.memory_dims.push_back(domain->part.extent(k));
        piece.memory_start.push_back(domain->layout.halo_lo[ku]);
      }
    }
    piece.comm = domain->comm;
    vf.piece = std::move(piece);
  }
  vf.answer.time = 0.0;
  const auto chain = answer_chain(plan);
  for (const auto& st : plan.stages) {
    rt::ValueStage vs;
    vs.name = fmt::format("stage {}", st.id + 1);
    const std::string slice =
        st.converge ? fmt::format("[{:g}, inf) (solved to convergence)", st.t0) : fmt::format("[{:g}, {:g}]", st.t0, st.t1);
    vs.description = fmt::format(
        "{} on {}: {} ({}){}", st.rule, slice, st.formula, st.result,
        st.recur        ? "; times are the clock c, the time since the last visit (docs/recurrence.md)"
        : st.solve_once ? "; times relative to its start (solved once)"
                        : "");
    vs.t0 = st.t0;
    vs.t1 = st.converge ? rt::kInf : st.t1;
    vs.converges = st.converge || (st.recur && !st.recur_horizon);  // both store how they converged, and the residual
    vs.bound = st.bound;
    vs.answer_chain = chain[st.id];
    if (st.memory_of) vs.memory = memory_label(plan.memories[*st.memory_of], st.memory);
    for (double t : file_times(st, settings)) vs.snapshots.push_back({t, {}, {}});
    vf.stages.push_back(std::move(vs));
  }
  vf.output_times = settings.output_times;
  vf.output_every = settings.output_every.value_or(0.0);
  vf.output_rule = settings.output_rule;
  vf.single_precision = settings.single_precision;
  vf.precision = settings.solver.precision;
  vf.write_threads = static_cast<unsigned>(std::max(1, settings.solver.threads));
  vf.spec_name = plan.spec;
  vf.spec_source = model.source ? model.source->name() : "";
  vf.spec_text = model.source ? model.source->text() : "";
  vf.plan_json = to_json(plan).dump();
  vf.settings_json = settings_json(settings);
  vf.hjc_version = version_string();
  vf.any_bound = plan.bound;
  {
    std::string note;
    for (const auto& n : plan.notes) note += (note.empty() ? "" : "; ") + n;
    vf.bound_note = plan.bound ? note : "";
  }
  return vf;
}

/// A distributed solve keeps this rank's owned box of every array (the file's piece).
std::vector<double> kept(const rt::Subdomain* domain, std::vector<double>&& v) {
  return domain ? rt::owned_values(domain->layout, domain->part, v) : std::move(v);
}

/// Throws SolveFailure when V(., 0) has NaN entries (on any rank).
void check_answer(std::span<const double> answer, const rt::Subdomain* domain) {
  bool nan = std::any_of(answer.begin(), answer.end(), [](double v) { return std::isnan(v); });
  if (domain) nan = domain->comm->any(nan);
  if (nan) throw SolveFailure("the value V(., 0) has NaN entries (a predicate is undefined on part of the grid?)");
}

/// The layout filled with the solve's values: V(., 0), and every stage's
/// V(., t0) and snapshots at the requested output times; with `reference`
/// (an error estimate), each one's errors too.
void fill_values(rt::ValueFile& vf, PlanSolution& ps, const rt::Subdomain* domain,
                 const estimate::CoarseReference* reference) {
  check_answer(ps.answer, domain);
  vf.answer.values = kept(domain, std::move(ps.answer));
  if (reference) vf.answer.errors = reference->answer_errors(vf.answer.values);
  for (std::size_t i = 0; i < vf.stages.size(); ++i) {
    auto& vs = vf.stages[i];
    auto& res = ps.stages.at(i);
    for (auto& sn : vs.snapshots) {
      if (std::abs(sn.time - vs.t0) <= 1e-9) {
        sn.values = kept(domain, std::move(res.value_t0));
        continue;
      }
      auto out = std::find_if(res.outputs.begin(), res.outputs.end(),
                              [&](const rt::Snapshot& o) { return std::abs(o.t - sn.time) <= 1e-9; });
      if (out == res.outputs.end())
        throw std::logic_error(fmt::format("{}: no snapshot was computed at t = {}", vs.name, sn.time));
      sn.values = kept(domain, std::move(out->values));
    }
    if (reference)
      for (auto& sn : vs.snapshots) sn.errors = reference->stage_errors(i, sn.time, sn.values);
  }
}

/// The file a solve writes as it goes (SolveOptions::output_file): each
/// snapshot when it is computed, each stage's V(., t0) when its unit is
/// done, V(., 0) at the end; with `reference` (an error estimate), each
/// one's errors beside it.
class StreamedFile {
 public:
  StreamedFile(const std::string& path, const rt::ValueFile& layout, const Plan& plan,
               const estimate::CoarseReference* reference)
      : stream_(path, layout), plan_(plan), reference_(reference) {}

  void snapshot(std::size_t stage, double t, std::span<const double> values) {
    // V(., t0) comes with the unit's end (stage_value), the same values
    if (std::abs(t - plan_.stages[stage].t0) <= 1e-9) return;
    write(stage, t, values);
  }
  void stage_value(std::size_t stage, std::span<const double> value_t0) {
    write(stage, plan_.stages[stage].t0, value_t0);
  }
  void finish(std::span<const double> answer, std::span<const double> errors,
              const std::function<bool()>& stop_requested) {
    if (reference_) stream_.write_answer(answer.data(), errors.data());
    else stream_.write_answer(answer.data());
    stream_.commit(stop_requested);
  }
  void convergence(std::size_t stage, const rt::StageConvergence& c) { stream_.write_convergence(stage, c); }
  void residual(std::size_t stage, const std::vector<double>& r) { stream_.write_residual(stage, r.data()); }

 private:
  /// The snapshot and, with an estimate, its e: computed first, then both chunks compressed in one batch
  void write(std::size_t stage, double t, std::span<const double> values) {
    if (!reference_) return stream_.write_snapshot(stage, t, values.data());
    const auto errors = reference_->stage_errors(stage, t, values);
    stream_.write_snapshot(stage, t, values.data(), errors.data());
  }

  rt::ValueFileStream stream_;
  const Plan& plan_;
  const estimate::CoarseReference* reference_;
};

}  // namespace

namespace {

/// The driver's per-step and per-unit callbacks as SolveProgress reports,
/// the stop request, and the statistics of the whole solve.
class ProgressRelay {
 public:
  ProgressRelay(const Plan& plan, const ResolvedSettings& settings, const SolveOptions& options)
      : plan_(plan), options_(options), start_(std::chrono::steady_clock::now()),
        converge_max_time_(settings.converge.max_time) {
    for (const auto& a : settings.axes) nodes_ *= a.nodes;
    stats.stages = plan.stages.size();
    // progress by simulated time: every stage weighs its slice length (a
    // stage of an unbounded window the longest it may take to converge)
    for (const auto& st : plan.stages) total_span_ += t1_of(st) - st.t0;
  }

  void step(std::size_t id, double t, std::size_t steps) {
    if (options_.stop_requested && options_.stop_requested()) throw StopRequested{};
    if (!options_.progress) return;
    const PlanStage& st = plan_.stages[id];
    SolveProgress p = report(id, st.group ? plan_.groups[*st.group].stages.size() : 1);
    p.t = t;
    p.steps = steps;
    p.total_steps = steps_before_unit_ + steps;
    p.fraction_done = fraction((p.t1 - t) * static_cast<double>(p.group_size));
    options_.progress(p);
  }

  void unit_done(const std::vector<std::size_t>& ids, const rt::GroupResult& gr) {
    steps_before_unit_ += gr.steps;
    stats.steps += gr.steps;
    for (auto id : ids) done_span_ += t1_of(plan_.stages[id]) - plan_.stages[id].t0;
    stats.node_updates += static_cast<std::uint64_t>(nodes_) * gr.steps * gr.rk_stages * ids.size();
    stats.wall_seconds += gr.wall_seconds;
    if (gr.memory_bytes >= stats.peak_memory_bytes) {
      stats.peak_memory_bytes = gr.memory_bytes;
      stats.memory = gr.memory;
    }
    if (options_.stop_requested && options_.stop_requested()) throw StopRequested{};
    if (!options_.progress) return;
    SolveProgress p = report(ids.front(), ids.size());
    p.t = p.t0;
    p.steps = gr.steps;
    p.total_steps = steps_before_unit_;
    p.stage_done = true;
    p.fraction_done = fraction(0);
    p.stage_seconds = gr.wall_seconds;
    options_.progress(p);
  }

  SolveStats stats;

 private:
  /// Where the stage's solve starts (lower.cpp: t0 + the longest time to converge).
  /// (A recurrence reports its solve time passed the same way.)
  double t1_of(const PlanStage& st) const {
    if (st.recur && st.recur_horizon) return st.t0 + *st.recur_horizon + st.t1;
    return st.converge || st.recur ? st.t0 + converge_max_time_ : st.t1;
  }

  SolveProgress report(std::size_t id, std::size_t group_size) const {
    SolveProgress p;
    p.stage = id;
    p.stages = plan_.stages.size();
    p.group_size = group_size;
    p.t0 = plan_.stages[id].t0;
    p.t1 = t1_of(plan_.stages[id]);
    p.elapsed_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    p.nodes = nodes_;
    return p;
  }
  double fraction(double extra) const {
    return total_span_ > 0 ? std::min(1.0, (done_span_ + extra) / total_span_) : 1.0;
  }

  const Plan& plan_;
  const SolveOptions& options_;
  std::chrono::steady_clock::time_point start_;
  double converge_max_time_;
  std::size_t nodes_ = 1;
  double total_span_ = 0, done_span_ = 0;
  std::size_t steps_before_unit_ = 0;
};

/// This rank's share of a distributed solve (none for one process): the
/// grid split over the communicator's ranks.
std::shared_ptr<const rt::Subdomain> subdomain(const ResolvedSettings& settings, const SolveOptions& options) {
  const rt::Grid whole(settings.axes);
  if (!options.communicator || options.communicator->size() == 1) {
    if (!options.ranks_per_axis.empty()) rt::check_ranks_per_axis(whole, options.ranks_per_axis, 1);
    return nullptr;
  }
  return rt::make_subdomain(options.communicator, whole, options.ranks_per_axis);
}

}  // namespace

namespace {

/// The error estimate's coarse solves (settings.error_estimate), after the
/// checks that it can run: one process, and the memory for all solves
/// (the coarse ones' snapshots are kept until the main solve is done).
std::optional<estimate::CoarseReference> coarse_reference(const Model& model, const Plan& plan,
                                                          const ResolvedSettings& settings,
                                                          const SolveOptions& options, const rt::Subdomain* domain,
                                                          bool streamed) {
  if (!settings.error_estimate) return std::nullopt;
  if (domain)
    throw SolveFailure(
        "the error estimate (--error-estimate, `error estimate`) is not available in a distributed solve (mpirun -n "
        "P): compile on one process for error bars, or without the estimate (docs/accuracy.md)");
  const ResolvedSettings coarse = estimate::coarse_settings(settings);  // throws std::invalid_argument: too few nodes
  const std::uint64_t limit = memory_limit(settings.solver.max_memory_bytes);
  const std::uint64_t need = estimate_solve_bytes(plan, settings, 0, streamed, &model);
  std::uint64_t more = estimate_solve_bytes(plan, coarse, 0, /*streamed=*/false, &model);
  if (const auto third = estimate::coarser_settings(settings))
    more += estimate_solve_bytes(plan, *third, 0, /*streamed=*/false, &model);
  if (limit && need <= limit && need + more > limit) {
    SolveFailure f(fmt::format("spec '{}' needs about {} with the error estimate (the solve {} and the coarser "
                               "grids' {} with every snapshot kept), more than {} ({})",
                               plan.spec, rt::format_bytes(need + more), rt::format_bytes(need),
                               rt::format_bytes(more),
                               settings.solver.max_memory_bytes ? "the memory limit" : "this machine's memory",
                               rt::format_bytes(limit)));
    f.memory = true;
    throw f;
  }
  return std::optional<estimate::CoarseReference>(std::in_place, model, plan, settings, options);
}

}  // namespace

Solution solve(const Model& model, const Plan& plan, const ResolvedSettings& settings, const SolveOptions& options) {
  const auto domain = subdomain(settings, options);
  // per rank: the largest part (halos included) decides, so that every rank refuses alike
  std::size_t part_nodes = 0;
  if (domain) {
    double most = static_cast<double>(domain->part.size());
    domain->comm->max(std::span<double>(&most, 1));
    part_nodes = static_cast<std::size_t>(most);
  }
  if (auto why = memory_shortfall(plan, settings, part_nodes, !options.output_file.empty(), &model)) {
    SolveFailure f(*why);
    f.memory = true;
    throw f;
  }
  // every rank stops at the same step when any was asked to
  SolveOptions collective = options;
  if (domain && options.stop_requested)
    collective.stop_requested = [ask = options.stop_requested, comm = domain->comm] { return comm->any(ask()); };
  // the error estimate's coarse solve first (its progress marked `coarse`), then the main one
  const bool streamed = !options.output_file.empty();
  const auto estimate_start = std::chrono::steady_clock::now();
  const auto reference = coarse_reference(model, plan, settings, collective, domain.get(), streamed);
  const double coarse_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - estimate_start).count();
  ProgressRelay relay(plan, settings, collective);
  DriverOptions po;
  po.solver = settings.solver;
  po.solver.domain = domain;
  po.output_times = settings.output_times;
  po.output_every = settings.output_every;
  po.converge = settings.converge;
  po.progress = [&](std::size_t id, double t, std::size_t steps) { relay.step(id, t, steps); };

  rt::ValueFile vf = file_layout(model, plan, settings, domain.get(), streamed);
  if (reference) vf.error = reference->info();
  const estimate::CoarseReference* ref = reference ? &*reference : nullptr;
  std::optional<StreamedFile> file;
  if (streamed) {
    file.emplace(options.output_file, vf, plan, ref);
    po.snapshot = [&](std::size_t id, double t, std::span<const double> v) { file->snapshot(id, t, v); };
    po.stage_value = [&](std::size_t id, std::span<const double> v) { file->stage_value(id, v); };
    po.keep_stage_values = false;  // each is in the file once its unit is done
  }
  // how each stage of an unbounded window converged: into the file and the Solution
  po.unit_done = [&](const std::vector<std::size_t>& ids, const rt::GroupResult& gr) {
    for (std::size_t k = 0; k < ids.size() && k < gr.stages.size(); ++k) {
      const auto& c = gr.stages[k].convergence;
      if (!c) continue;
      vf.stages[ids[k]].converged =
          rt::StageConvergence{.tolerance = settings.converge.tolerance,
                               .window = settings.converge.window,
                               .time = c->time,
                               .residual = c->residual,
                               .zero_set_time = c->zero_set_time,
                               .band = settings.converge.band,
                               .largest_change = c->largest_change};
      if (file) {
        file->convergence(ids[k], *vf.stages[ids[k]].converged);
        file->residual(ids[k], c->residual_field);
      } else {
        vf.stages[ids[k]].residual = kept(domain.get(), std::vector<double>(c->residual_field));
      }
    }
    relay.unit_done(ids, gr);
  };

  PlanSolution ps = run_plan(model, plan, po, settings);
  if (streamed) {
    check_answer(ps.answer, domain.get());
    if (ref) vf.answer.errors = ref->answer_errors(ps.answer);
    file->finish(ps.answer, vf.answer.errors, collective.stop_requested);
    vf.answer.values = kept(domain.get(), std::move(ps.answer));
  } else {
    fill_values(vf, ps, domain.get(), ref);
  }

  Solution sol(std::move(vf));
  if (streamed) sol.set_streamed_to(options.output_file);
  sol.stats = relay.stats;
  if (ref) {
    sol.stats.error_coarse_seconds = coarse_seconds;
    for (const auto& a : ref->axes()) sol.stats.error_coarse_nodes.push_back(a.nodes);
    for (const auto& a : ref->coarser_axes()) sol.stats.error_coarser_nodes.push_back(a.nodes);
  }
  sol.stats.memory_nodes = ps.grid.size();
  if (domain) {
    sol.stats.ranks = domain->comm->size();
    sol.stats.split = domain->layout.shape();
    sol.stats.halo_bytes = domain->halos->bytes_per_exchange();
    sol.stats.halo_seconds = domain->halos->seconds();
  }
  sol.set_model(std::make_shared<const Model>(model));
  sol.set_plan(std::make_shared<const Plan>(plan));
  return sol;
}

}  // namespace hjc
