#include "compiler/api.hpp"

#include "compiler/lower/solve_plan.hpp"
#include "compiler/version.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>

namespace hjc {

ResolvedSettings resolve_settings(const Model& model, const std::string& spec, const SolveOptions& options) {
  ResolvedSettings r;
  // Blocks for this spec win over unnamed ones (later blocks over earlier).
  std::vector<const SolveBlock*> blocks;
  for (const auto& b : model.solve_blocks)
    if (b.spec.empty()) blocks.push_back(&b);
  for (const auto& b : model.solve_blocks)
    if (!b.spec.empty() && b.spec == spec) blocks.push_back(&b);
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::optional<std::vector<double>> times;
  std::optional<double> every;
  std::string rule;
  std::optional<bool> store;  // an explicit store precision; none: the compute precision's
  for (const SolveBlock* b : blocks) {
    if (b->scheme) r.solver.scheme = *b->scheme;
    if (b->rk_order) r.solver.rk_order = *b->rk_order;
    if (b->cfl) r.solver.cfl = *b->cfl;
    if (b->dissipation) r.solver.dissipation = *b->dissipation;
    if (b->threads) threads = *b->threads;
    if (!b->output_path.empty()) r.output_path = b->output_path;
    if (b->output_times) {
      times.emplace();
      for (const auto& o : *b->output_times) times->push_back(o.t);
      every.reset();
      rule = "at the times of the spec's `output ... at`";
    }
    if (b->output_every) {
      every = b->output_every->t;
      times.reset();
      rule = fmt::format("every {:g} (the spec's `output ... every`)", *every);
    }
    if (b->single_precision) store = *b->single_precision;
    if (b->precision) r.solver.precision = *b->precision;
  }

  if (options.threads < 0) throw std::invalid_argument("threads must be positive");
  r.solver.threads = options.threads > 0 ? options.threads : threads;
  if (options.scheme) r.solver.scheme = *options.scheme;
  if (options.rk_order) {
    if (*options.rk_order < 1 || *options.rk_order > 3)
      throw std::invalid_argument(fmt::format("rk order must be 1, 2 or 3, not {}", *options.rk_order));
    r.solver.rk_order = *options.rk_order;
  }
  if (options.cfl) {
    if (!(*options.cfl > 0 && *options.cfl <= 1))
      throw std::invalid_argument(fmt::format("cfl {} is outside (0, 1]", *options.cfl));
    r.solver.cfl = *options.cfl;
  }
  r.solver.max_memory_bytes = options.max_memory_bytes;
  if (options.single_precision) store = *options.single_precision;
  if (options.precision) r.solver.precision = *options.precision;
  // float32 values stored as float64 would double the file and add no digits
  r.single_precision = store.value_or(r.solver.precision == rt::Precision::float32);
  if (options.output_times || options.output_every) {
    times = options.output_times;
    every = options.output_every;
    if (every && !(std::isfinite(*every) && *every > 0))
      throw std::invalid_argument(fmt::format("every {}: the time between snapshots must be a finite number > 0", *every));
    rule = every && times ? fmt::format("every {:g} and at the listed times", *every)
           : every        ? fmt::format("every {:g}", *every)
                          : std::string("at the listed times");
  }
  if (!times && !every) {
    // The default: what a simulator interpolating V(., t) over the horizon needs.
    const SpecIR* s = model.find_spec(spec);
    const double h = s ? horizon(s->formula) : 0.0;
    if (h > 0 && std::isfinite(h)) {
      every = h / default_snapshots_per_horizon;
      rule = fmt::format("every {:g} (the default: horizon {:g} / {})", *every, h, default_snapshots_per_horizon);
    }
  }
  r.output_every = every;
  r.output_rule = rule;

  for (const auto& s : model.system.states) r.axes.push_back({s.name, s.lo, s.hi, s.nodes, s.periodic});
  for (auto& a : r.axes) {
    if (options.nodes) a.nodes = *options.nodes;
    if (auto it = options.axis_nodes.find(a.name); it != options.axis_nodes.end()) a.nodes = it->second;
  }
  for (const auto& [name, n] : options.axis_nodes) {
    if (std::none_of(r.axes.begin(), r.axes.end(), [&](const rt::Axis& a) { return a.name == name; })) {
      std::vector<std::string> names;
      for (const auto& a : r.axes) names.push_back(a.name);
      throw std::invalid_argument(fmt::format("--nodes: unknown state '{}'; the states are {}", name, fmt::join(names, ", ")));
    }
    (void)n;
  }
  for (const auto& a : r.axes) {
    const std::size_t least = a.periodic ? 4 : 2;
    if (a.nodes < least)
      throw std::invalid_argument(fmt::format("axis {} needs at least {} nodes, not {}", a.name, least, a.nodes));
  }
  if (times) {
    std::sort(times->begin(), times->end());
    times->erase(std::unique(times->begin(), times->end()), times->end());
    for (double t : *times)
      if (t < 0) throw std::invalid_argument(fmt::format("output time {} is negative", t));
    r.output_times = *times;
  }
  return r;
}

std::string settings_json(const ResolvedSettings& s) {
  nlohmann::json j;
  j["scheme"] = rt::to_string(s.solver.scheme);
  j["rk"] = s.solver.rk_order;
  j["cfl"] = s.solver.cfl;
  j["dissipation"] = s.solver.dissipation == rt::Dissipation::local_lf ? "local_lf" : "global_lf";
  j["threads"] = s.solver.threads;
  j["nodes"] = nlohmann::json::object();
  for (const auto& a : s.axes) j["nodes"][a.name] = a.nodes;
  j["output_times"] = s.output_times;
  j["output_every"] = s.output_every ? nlohmann::json(*s.output_every) : nlohmann::json(nullptr);
  j["precision"] = rt::to_string(s.solver.precision);
  j["store_precision"] = s.single_precision ? "single" : "double";
  if (s.solver.max_memory_bytes) j["max_memory_bytes"] = s.solver.max_memory_bytes;
  return j.dump();
}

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
  return SolveFailure(k < plan.stages.size() ? fmt::format("stage {} (t in [{:g}, {:g}], {}): {}", k + 1,
                                                          plan.stages[k].t0, plan.stages[k].t1,
                                                          plan.stages[k].formula, what)
                                            : what);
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

/// What the file holds: the grid, V(., 0), every stage's snapshots at the
/// requested output times, and the spec, plan and settings they came from.
rt::ValueFile value_file(const Model& model, const Plan& plan, const ResolvedSettings& settings, PlanSolution& ps) {
  rt::ValueFile vf;
  vf.axes = ps.grid.axes();
  vf.answer = {0.0, std::move(ps.answer)};
  for (double v : vf.answer.values)
    if (std::isnan(v)) throw SolveFailure("the value V(., 0) has NaN entries (a predicate is undefined on part of the grid?)");
  const auto chain = answer_chain(plan);
  for (const auto& st : plan.stages) {
    rt::ValueStage vs;
    vs.name = fmt::format("stage {}", st.id + 1);
    vs.description = fmt::format("{} on [{:g}, {:g}]: {} ({}){}", st.rule, st.t0, st.t1, st.formula, st.result,
                                 st.solve_once ? "; times relative to its start (solved once)" : "");
    vs.t0 = st.t0;
    vs.t1 = st.t1;
    vs.bound = st.bound;
    vs.answer_chain = chain[st.id];
    if (st.memory_of) vs.memory = memory_label(plan.memories[*st.memory_of], st.memory);
    auto& res = ps.stages.at(st.id);
    vs.snapshots.push_back({st.t0, std::move(res.value_t0)});
    // the outputs are the stage's snapshot_times() (lower.hpp), t0 among them with an `every` rule
    for (auto& out : res.outputs)
      if (std::abs(out.t - st.t0) > 1e-9) vs.snapshots.push_back({out.t, std::move(out.values)});
    std::sort(vs.snapshots.begin(), vs.snapshots.end(),
              [](const rt::ValueSnapshot& a, const rt::ValueSnapshot& b) { return a.time < b.time; });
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

}  // namespace

Solution solve(const Model& model, const Plan& plan, const ResolvedSettings& settings, const SolveOptions& options) {
  if (auto why = memory_shortfall(plan, settings)) {
    SolveFailure f(*why);
    f.memory = true;
    throw f;
  }

  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  std::size_t nodes = 1;
  for (const auto& a : settings.axes) nodes *= a.nodes;

  SolveStats stats;
  stats.stages = plan.stages.size();
  // Progress by simulated time: every stage weighs its slice length.
  double total_span = 0, done_span = 0;
  for (const auto& st : plan.stages) total_span += st.t1 - st.t0;
  auto fraction = [&](double extra) { return total_span > 0 ? std::min(1.0, (done_span + extra) / total_span) : 1.0; };
  std::size_t steps_before_unit = 0;
  DriverOptions po;
  po.solver = settings.solver;
  po.output_times = settings.output_times;
  po.output_every = settings.output_every;
  po.progress = [&](std::size_t id, double t, std::size_t steps) {
    if (options.stop_requested && options.stop_requested()) throw StopRequested{};
    if (!options.progress) return;
    SolveProgress p;
    p.stage = id;
    p.stages = plan.stages.size();
    p.group_size = 1;
    if (plan.stages[id].group) p.group_size = plan.groups[*plan.stages[id].group].stages.size();
    p.t = t;
    p.t0 = plan.stages[id].t0;
    p.t1 = plan.stages[id].t1;
    p.steps = steps;
    p.total_steps = steps_before_unit + steps;
    p.elapsed_seconds = elapsed();
    p.nodes = nodes;
    p.fraction_done = fraction((p.t1 - t) * static_cast<double>(p.group_size));
    options.progress(p);
  };
  po.unit_done = [&](const std::vector<std::size_t>& ids, const rt::GroupResult& gr) {
    steps_before_unit += gr.steps;
    stats.steps += gr.steps;
    for (auto id : ids) done_span += plan.stages[id].t1 - plan.stages[id].t0;
    stats.node_updates += static_cast<std::uint64_t>(nodes) * gr.steps * gr.rk_stages * ids.size();
    stats.wall_seconds += gr.wall_seconds;
    stats.peak_memory_bytes = std::max(stats.peak_memory_bytes, gr.memory_bytes);
    if (options.stop_requested && options.stop_requested()) throw StopRequested{};
    if (!options.progress) return;
    SolveProgress p;
    p.stage = ids.front();
    p.stages = plan.stages.size();
    p.group_size = ids.size();
    p.t = p.t0 = plan.stages[ids.front()].t0;
    p.t1 = plan.stages[ids.front()].t1;
    p.steps = gr.steps;
    p.total_steps = steps_before_unit;
    p.elapsed_seconds = elapsed();
    p.nodes = nodes;
    p.stage_done = true;
    p.fraction_done = fraction(0);
    p.stage_seconds = gr.wall_seconds;
    options.progress(p);
  };

  PlanSolution ps = run_plan(model, plan, po, settings);

  rt::ValueFile vf = value_file(model, plan, settings, ps);

  Solution sol(std::move(vf));
  sol.stats = stats;
  sol.set_model(std::make_shared<const Model>(model));
  return sol;
}

}  // namespace hjc
