// settings: SolveOptions over the spec's `solve` blocks -> ResolvedSettings.
#include "compiler/settings.hpp"

#include "runtime/parallel.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <thread>

namespace hjc {

namespace {

/// The snapshot rule and the store precision while the sources are merged.
struct Pending {
  std::optional<std::vector<double>> times;
  std::optional<double> every;
  std::string rule;
  std::optional<bool> store;  // an explicit store precision; none: the compute precision's
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
};

/// The spec's `solve` blocks in the order they apply: unnamed ones, then
/// those for this spec (later blocks over earlier).
std::vector<const SolveBlock*> blocks_for(const Model& model, const std::string& spec) {
  std::vector<const SolveBlock*> blocks;
  for (const auto& b : model.solve_blocks)
    if (b.spec.empty()) blocks.push_back(&b);
  for (const auto& b : model.solve_blocks)
    if (!b.spec.empty() && b.spec == spec) blocks.push_back(&b);
  return blocks;
}

void apply_block(const SolveBlock& b, ResolvedSettings& r, Pending& p) {
  if (b.scheme) r.solver.scheme = *b.scheme;
  if (b.rk_order) r.solver.rk_order = *b.rk_order;
  if (b.cfl) r.solver.cfl = *b.cfl;
  if (b.dissipation) r.solver.dissipation = *b.dissipation;
  if (b.threads) p.threads = *b.threads;
  if (!b.output_path.empty()) r.output_path = b.output_path;
  if (b.output_times) {
    p.times.emplace();
    for (const auto& o : *b.output_times) p.times->push_back(o.t);
    p.every.reset();
    p.rule = "at the times of the spec's `output ... at`";
  }
  if (b.output_every) {
    p.every = b.output_every->t;
    p.times.reset();
    p.rule = fmt::format("every {:g} (the spec's `output ... every`)", *p.every);
  }
  if (b.single_precision) p.store = *b.single_precision;
  if (b.precision) r.solver.precision = *b.precision;
  if (b.error_estimate) r.error_estimate = *b.error_estimate;
  if (b.converge_tolerance) r.converge.tolerance = *b.converge_tolerance;
  if (b.converge_window) r.converge.window = *b.converge_window;
  if (b.converge_max_time) r.converge.max_time = *b.converge_max_time;
  if (b.converge_band) r.converge.band = *b.converge_band;
}

/// The options over the blocks: the solver's numbers, then the snapshot rule.
void apply_options(const SolveOptions& options, ResolvedSettings& r, Pending& p) {
  if (options.threads < 0) throw std::invalid_argument("threads must be positive");
  if (options.threads > 0)
    if (auto why = rt::thread_count_problem(options.threads, "threads"); !why.empty()) throw std::invalid_argument(why);
  r.solver.threads = options.threads > 0 ? options.threads : p.threads;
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
  if (options.single_precision) p.store = *options.single_precision;
  if (options.precision) r.solver.precision = *options.precision;
  if (options.error_estimate) r.error_estimate = *options.error_estimate;
  const auto positive = [](std::optional<double> v, const char* what, double& out) {
    if (!v) return;
    if (!(*v > 0 && std::isfinite(*v))) throw std::invalid_argument(fmt::format("{} {} is not a number > 0", what, *v));
    out = *v;
  };
  positive(options.converge_tolerance, "converge tolerance", r.converge.tolerance);
  positive(options.converge_window, "converge window", r.converge.window);
  positive(options.converge_max_time, "converge max time", r.converge.max_time);
  positive(options.converge_band, "converge band", r.converge.band);
  if (r.converge.window > r.converge.max_time)
    throw std::invalid_argument(fmt::format("the converge window {:g} is longer than the longest solve, {:g} "
                                            "(converge_max_time)", r.converge.window, r.converge.max_time));
  // float32 values stored as float64 would double the file and add no digits
  r.single_precision = p.store.value_or(r.solver.precision == rt::Precision::float32);
  if (options.output_times || options.output_every) {
    p.times = options.output_times;
    p.every = options.output_every;
    if (p.every && !(std::isfinite(*p.every) && *p.every > 0))
      throw std::invalid_argument(
          fmt::format("every {}: the time between snapshots must be a finite number > 0", *p.every));
    p.rule = p.every && p.times ? fmt::format("every {:g} and at the listed times", *p.every)
             : p.every          ? fmt::format("every {:g}", *p.every)
                                : std::string("at the listed times");
  }
}

/// The snapshot rule when neither the blocks nor the options give one:
/// what a simulator interpolating V(., t) over the horizon needs.
void default_rule(const Model& model, const std::string& spec, Pending& p) {
  if (p.times || p.every) return;
  const SpecIR* s = model.find_spec(spec);
  const double h = s ? horizon(s->formula) : 0.0;
  if (h > 0 && std::isfinite(h)) {
    p.every = h / default_snapshots_per_horizon;
    p.rule = fmt::format("every {:g} (the default: horizon {:g} / {})", *p.every, h, default_snapshots_per_horizon);
  }
}

/// The model's grid with the options' node counts applied.
std::vector<rt::Axis> grid_axes(const Model& model, const SolveOptions& options) {
  std::vector<rt::Axis> axes;
  for (const auto& s : model.system.states) axes.push_back({s.name, s.lo, s.hi, s.nodes, s.periodic});
  for (auto& a : axes) {
    if (options.nodes) a.nodes = *options.nodes;
    if (auto it = options.axis_nodes.find(a.name); it != options.axis_nodes.end()) a.nodes = it->second;
  }
  for (const auto& [name, n] : options.axis_nodes) {
    if (std::none_of(axes.begin(), axes.end(), [&](const rt::Axis& a) { return a.name == name; })) {
      std::vector<std::string> names;
      for (const auto& a : axes) names.push_back(a.name);
      throw std::invalid_argument(fmt::format("--nodes: unknown state '{}'; the states are {}", name, fmt::join(names, ", ")));
    }
    (void)n;
  }
  for (const auto& a : axes) {
    const std::size_t least = a.periodic ? 4 : 2;
    if (a.nodes < least)
      throw std::invalid_argument(fmt::format("axis {} needs at least {} nodes, not {}", a.name, least, a.nodes));
  }
  return axes;
}

}  // namespace

ResolvedSettings resolve_settings(const Model& model, const std::string& spec, const SolveOptions& options) {
  ResolvedSettings r;
  Pending p;
  for (const SolveBlock* b : blocks_for(model, spec)) apply_block(*b, r, p);
  apply_options(options, r, p);
  default_rule(model, spec, p);
  r.output_every = p.every;
  r.output_rule = p.rule;
  r.axes = grid_axes(model, options);
  if (p.times) {
    std::sort(p.times->begin(), p.times->end());
    p.times->erase(std::unique(p.times->begin(), p.times->end()), p.times->end());
    for (double t : *p.times)
      if (t < 0) throw std::invalid_argument(fmt::format("output time {} is negative", t));
    r.output_times = *p.times;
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
  if (s.error_estimate) j["error_estimate"] = true;  // absent without: such files are as before
  j["converge"] = {{"tolerance", s.converge.tolerance}, {"window", s.converge.window}, {"max_time", s.converge.max_time}};
  if (std::isfinite(s.converge.band)) j["converge"]["band"] = s.converge.band;
  return j.dump();
}

}  // namespace hjc
