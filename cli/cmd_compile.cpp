// `hjc compile FILE [--spec NAME] [-o OUT.h5] [--threads N] [--scheme S]
// [--rk K] [--cfl C] [--nodes N | --nodes name=N,...] [--max-memory SIZE]
// [--every DT] [--precision single|double] [--store-precision single|double] [--error-estimate] [--bound under]
// [--quiet]`: parse,
// check, plan and solve a spec, and write
// its value function to an .h5 file (runtime/io/value_file.hpp). Command-line
// settings override the spec's `solve` block. The file appears only when
// everything succeeded; Ctrl-C stops between time steps and leaves no file.
#include "compiler/solve.hpp"
#include "compiler/compile.hpp"
#include "cli/command.hpp"
#include "cli/launch.hpp"
#include "runtime/memory.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace hjc::cli {

namespace {

struct CompileArgs {
  std::string file;
  std::string spec;
  std::string output;
  int threads = 0;
  std::string scheme;
  int rk = 0;
  double cfl = 0;
  std::string nodes;
  bool nodes_given = false;  // `--nodes ""` is a mistake, not "no --nodes"
  std::string max_memory;
  std::string bound;
  std::size_t max_memory_tasks = PlanOptions{}.max_memory_tasks;
  std::size_t clock_samples = PlanOptions{}.clock_samples;
  double every = 0;
  std::string store_precision;
  std::string precision;
  bool quiet = false;
  bool json = false;
  bool force = false;
  bool error_estimate = false;
  double converge = 0, converge_window = 0, converge_max_time = 0, converge_band = 0;
  std::string ranks_per_axis;
  static constexpr const char* name = "compile";
  static constexpr const char* description = "Compile a spec into its value function (.h5)";
};

std::string format_seconds(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 10) return fmt::format("{:.2f}s", s);
  if (s < 60) return fmt::format("{:.1f}s", s);
  if (s < 3600) return fmt::format("{}m{:02}s", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return fmt::format("{}h{:02}m", static_cast<int>(s) / 3600, (static_cast<int>(s) % 3600) / 60);
}

std::string format_rate(double per_second) {
  if (per_second >= 1e9) return fmt::format("{:.2f}G", per_second / 1e9);
  if (per_second >= 1e6) return fmt::format("{:.1f}M", per_second / 1e6);
  if (per_second >= 1e3) return fmt::format("{:.1f}k", per_second / 1e3);
  return fmt::format("{:.0f}", per_second);
}

/// Progress on stderr: a redrawn bar on a terminal; off a terminal (a log,
/// a batch job) a line every few seconds (HJC_PROGRESS_SECONDS, default 5)
/// with the stage, the share of the solve done and the time left; and a line
/// per finished stage either way.
class ProgressPrinter {
 public:
  ProgressPrinter(bool quiet, std::size_t rk) : quiet_(quiet), tty_(::isatty(2) != 0), rk_(rk) {
    if (const char* every = std::getenv("HJC_PROGRESS_SECONDS")) {
      char* end = nullptr;
      const double v = std::strtod(every, &end);
      if (end != every && *end == '\0' && std::isfinite(v) && v >= 0) log_every_ = v;
    }
  }

  void operator()(const SolveProgress& p) {
    if (quiet_) return;
    const double span = p.t1 - p.t0;
    // the error estimate's coarser solve runs first; its elapsed time restarts with the main solve
    const char* grid = p.coarse ? "coarser grid (error estimate): " : "";
    if (p.coarse != coarse_) {
      coarse_ = p.coarse;
      stage_start_ = last_draw_ = last_line_ = 0;
    }
    if (p.stage_done) {
      if (tty_) fmt::print(stderr, "\r\033[K");
      const double updates = static_cast<double>(p.nodes) * static_cast<double>(p.steps) *
                             static_cast<double>(rk_) * static_cast<double>(p.group_size);
      fmt::print(stderr, "{}stage {}/{} t in [{:g}, {:g}]{}: {} steps, {}, {} node updates/s\n", grid, p.stage + 1,
                 p.stages, p.t0, p.t1, p.group_size > 1 ? fmt::format(" ({} in lockstep)", p.group_size) : "",
                 p.steps, format_seconds(p.stage_seconds),
                 format_rate(p.stage_seconds > 0 ? updates / p.stage_seconds : 0.0));
      stage_start_ = p.elapsed_seconds;
      return;
    }
    if (!tty_) {
      if (p.elapsed_seconds - last_line_ < log_every_) return;
      last_line_ = p.elapsed_seconds;
      const double eta = p.fraction_done > 0 ? p.elapsed_seconds * (1 - p.fraction_done) / p.fraction_done : NAN;
      fmt::print(stderr, "{}stage {}/{}: {:.0f}% of the solve done, t = {:.4g} in [{:g}, {:g}], {} steps, {} elapsed, about {} left\n",
                 grid, p.stage + 1, p.stages, 100.0 * p.fraction_done, p.t, p.t0, p.t1, p.steps,
                 format_seconds(p.elapsed_seconds), format_seconds(eta));
      std::fflush(stderr);
      return;
    }
    if (p.elapsed_seconds - last_draw_ < 0.1 && p.steps > 1) return;
    last_draw_ = p.elapsed_seconds;
    const double frac = span > 0 ? std::clamp((p.t1 - p.t) / span, 0.0, 1.0) : 1.0;
    const double in_stage = p.elapsed_seconds - stage_start_;
    // Time left for the whole solve, from the fraction of all stages' simulated time done.
    const double eta = p.fraction_done > 0 ? p.elapsed_seconds * (1 - p.fraction_done) / p.fraction_done : NAN;
    const double rate = in_stage > 0 ? static_cast<double>(p.nodes) * static_cast<double>(p.steps) *
                                           static_cast<double>(rk_) * static_cast<double>(p.group_size) / in_stage
                                     : 0.0;
    constexpr int width = 24;
    const int filled = static_cast<int>(frac * width);
    fmt::print(stderr, "\r\033[K{}stage {}/{} [{}{}] t = {:.4g} in [{:g}, {:g}], {} steps, {} node updates/s, ETA {}",
               grid, p.stage + 1, p.stages, std::string(static_cast<std::size_t>(filled), '#'),
               std::string(static_cast<std::size_t>(width - filled), '.'), p.t, p.t0, p.t1, p.steps,
               format_rate(rate), format_seconds(eta));
    std::fflush(stderr);
  }

 private:
  bool quiet_;
  bool tty_;
  std::size_t rk_;
  double last_draw_ = -1;
  double stage_start_ = 0;
  double log_every_ = 5.0;  // off a terminal: seconds between progress lines
  double last_line_ = 0;
  bool coarse_ = false;      // the reports are the error estimate's coarser solve's
};

/// "--nodes 51" or "--nodes px=101,py=81" (each state once).
void parse_nodes(const std::string& text, bool given, SolveOptions& opts) {
  if (!given) return;
  if (text.find_first_not_of(", ") == std::string::npos)
    throw std::invalid_argument(
        fmt::format("--nodes: '{}' gives no node count (expected N for every axis, or name=N,... per axis)", text));
  auto parse_count = [](const std::string& s) -> std::size_t {
    std::size_t used = 0;
    long long v = 0;
    try {
      v = std::stoll(s, &used);
    } catch (...) {
      used = 0;
    }
    if (used != s.size() || s.empty() || v < 2 || v > 100000000)
      throw std::invalid_argument(fmt::format("--nodes: '{}' is not a node count (an integer >= 2)", s));
    return static_cast<std::size_t>(v);
  };
  if (text.find('=') == std::string::npos) {
    opts.nodes = parse_count(text);
    return;
  }
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t comma = text.find(',', pos);
    if (comma == std::string::npos) comma = text.size();
    std::string part = text.substr(pos, comma - pos);
    pos = comma + 1;
    if (part.empty()) continue;
    auto eq = part.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument(fmt::format("--nodes: expected name=N, got '{}'", part));
    const std::string name = part.substr(0, eq);
    if (opts.axis_nodes.count(name)) throw std::invalid_argument(fmt::format("--nodes: '{}' is given twice", name));
    opts.axis_nodes[name] = parse_count(part.substr(eq + 1));
  }
}

/// --every: a finite time step > 0 (CLI11's check: a message, or "" when fine).
std::string time_step_check(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0))
    return fmt::format("'{}' is not a time step > 0 (e.g. --every 0.1)", text);
  return {};
}

/// A finite number > 0 for the option that `example` shows (CLI11's
/// PositiveNumber printed its range up to DBL_MAX in full, and called a
/// word "not in range").
std::function<std::string(const std::string&)> positive_number_check(std::string example) {
  return [example = std::move(example)](const std::string& text) -> std::string {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0))
      return fmt::format("'{}' is not a finite number > 0 (e.g. {})", text, example);
    return {};
  };
}

/// User + system CPU time of this process (all threads): on a shared machine
/// the honest companion of the wall time.
double cpu_seconds() {
  rusage ru{};
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

std::uint64_t peak_rss_bytes() {
  rusage ru{};
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
  return static_cast<std::uint64_t>(ru.ru_maxrss) * 1024;  // Linux: KiB
}

/// "--ranks-per-axis 2,1,1" (or 2x1x1): ranks along each axis.
std::vector<int> parse_ranks_per_axis(const std::string& text) {
  std::vector<int> out;
  if (text.empty()) return out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find_first_of(",x", pos);
    if (end == std::string::npos) end = text.size();
    const std::string part = text.substr(pos, end - pos);
    std::size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(part, &used);
    } catch (...) {
      used = 0;
    }
    if (part.empty() || used != part.size() || v < 1)
      throw std::invalid_argument(
          fmt::format("--ranks-per-axis: '{}' is not a list of rank counts >= 1, one per axis (e.g. 2,1,1)", text));
    out.push_back(v);
    pos = end + 1;
  }
  return out;
}

/// The request from the arguments (before any work: a usage mistake costs nothing).
CompileRequest request_from(const CompileArgs& args) {
  CompileRequest r;
  r.spec_file = args.file;
  r.spec = args.spec;
  r.output = args.output;
  r.force = args.force;
  r.solve.threads = args.threads;
  if (!args.scheme.empty()) r.solve.scheme = rt::parse_scheme(args.scheme);
  if (args.rk != 0) r.solve.rk_order = args.rk;
  if (args.cfl != 0) r.solve.cfl = args.cfl;
  parse_nodes(args.nodes, args.nodes_given, r.solve);
  if (!args.max_memory.empty()) {
    auto b = rt::parse_byte_size(args.max_memory);
    if (!b || *b == 0)
      throw std::invalid_argument(fmt::format("--max-memory: '{}' is not a size (e.g. 512M, 8G)", args.max_memory));
    r.solve.max_memory_bytes = *b;
  }
  r.plan.bound_under = args.bound == "under";
  r.plan.max_memory_tasks = args.max_memory_tasks;
  r.plan.clock_samples = args.clock_samples;
  if (args.every != 0) r.solve.output_every = args.every;
  if (!args.store_precision.empty()) r.solve.single_precision = args.store_precision == "single";
  if (!args.precision.empty()) r.solve.precision = rt::parse_precision(args.precision);
  if (args.error_estimate) r.solve.error_estimate = true;
  if (args.converge != 0) r.solve.converge_tolerance = args.converge;
  if (args.converge_window != 0) r.solve.converge_window = args.converge_window;
  if (args.converge_max_time != 0) r.solve.converge_max_time = args.converge_max_time;
  if (args.converge_band != 0) r.solve.converge_band = args.converge_band;
  r.solve.communicator = world();
  r.solve.ranks_per_axis = parse_ranks_per_axis(args.ranks_per_axis);
  return r;
}

void print_summary(const Compiled& c, double wall) {
  const auto& st = c.solution.stats;
  fmt::print(stderr, "{}: {} stage{}, {} steps, {} ({} solving, {} CPU), {} node updates/s, peak memory {}\n",
             c.plan.spec, st.stages, st.stages == 1 ? "" : "s", st.steps, format_seconds(wall),
             format_seconds(st.wall_seconds), format_seconds(cpu_seconds()),
             format_rate(st.wall_seconds > 0 ? static_cast<double>(st.node_updates) / st.wall_seconds : 0.0),
             rt::format_bytes(peak_rss_bytes()));
  if (st.peak_memory_bytes > 0)
    fmt::print(stderr, "solver memory (estimate{}): {}, {}\n", st.ranks > 1 ? ", rank 0" : "",
               rt::format_bytes(st.peak_memory_bytes), st.memory.per_node(st.memory_nodes));
  if (st.ranks > 1)
    fmt::print(stderr, "ranks: {}, the grid split {} ({} per halo exchange of V; {} exchanging on rank 0); peak "
                       "memory is rank 0's\n",
               st.ranks, st.split, rt::format_bytes(st.halo_bytes), format_seconds(st.halo_seconds));
  fmt::print(stderr, "V(., 0) in [{:.4g}, {:.4g}], V > 0 on {:.1f}% of the grid{}\n", c.summary.v_min,
             c.summary.v_max, 100.0 * c.summary.positive_share,
             c.summary.bound ? " (a sound under-approximation: --bound under)" : "");
  const auto& s = c.summary;
  if (s.error) {
    const std::string grids =
        s.error->coarser_nodes.empty()
            ? fmt::format("against a {} grid, at order 1: no third grid", fmt::join(s.error->coarse_nodes, " x "))
            : fmt::format("against {} and {} grids, at the order observed", fmt::join(s.error->coarse_nodes, " x "),
                          fmt::join(s.error->coarser_nodes, " x "));
    fmt::print(stderr,
               "error estimate of V(., 0) ({}, solved in {}): largest {:.3g}, median {:.3g}; |V| <= e, the sign "
               "uncertain at this resolution, on {:.1f}% of the grid\n",
               grids, format_seconds(s.error->coarse_seconds), s.error->max, s.error->median,
               100.0 * s.error->uncertain_share);
  }
  for (const auto& vs : c.solution.data().stages) {
    if (!vs.converged) continue;
    const rt::StageConvergence& cv = *vs.converged;
    // what changed over the last window, and where the criterion looked
    const std::string change = fmt::format(
        "changed by at most {:.3g}{} over the last {:g} s, tolerance {:g}{}", cv.residual,
        std::isfinite(cv.band) ? fmt::format(" where |V| <= {:g}, {:.3g} at any node", cv.band, cv.largest_change) : "",
        cv.window, cv.tolerance, std::isfinite(cv.band) ? ", the band's nodes" : "");
    if (std::isfinite(vs.t1))  // a recurrence (docs/recurrence.md)
      fmt::print(stderr,
                 "{}, the recurrence of period {:g} on {} clock nodes: its value at clock 0 converged after {:g} s of "
                 "solve time (V(., 0) {}); its zero set settled after {:g} s\n",
                 vs.name, vs.t1 - vs.t0, vs.snapshots.size(), cv.time, change, cv.zero_set_time);
    else
      fmt::print(stderr,
                 "{}, [{:g}, inf): converged after {:g} s of solve time (V {}); its zero set settled after {:g} s\n",
                 vs.name, vs.t0, cv.time, change, cv.zero_set_time);
  }
  // a recurrence keeps its value at its clock's nodes, whatever the rule (docs/recurrence.md)
  const auto recurrences = static_cast<std::size_t>(
      std::count_if(c.plan.stages.begin(), c.plan.stages.end(), [](const PlanStage& ps) { return ps.recur; }));
  std::string rule = c.settings.output_rule.empty() ? "at the stages' t0 only" : c.settings.output_rule;
  if (recurrences > 0 && recurrences == c.plan.stages.size())
    rule = "at the clock's nodes";
  else if (recurrences > 0)
    rule += "; the recurrence's at its clock's nodes";
  fmt::print(stderr,
             "file: {}, {} value arrays{} (snapshots {}), computed in {} precision, stored as {}, {:.0f}% of their {} "
             "as float64\n",
             rt::format_bytes(s.file_bytes), s.snapshots,
             s.error ? " and as many float32 error arrays" : "", rule,
             rt::to_string(c.settings.solver.precision), c.settings.single_precision ? "float32" : "float64",
             s.data_bytes ? 100.0 * static_cast<double>(s.file_bytes) / static_cast<double>(s.data_bytes) : 0.0,
             rt::format_bytes(s.data_bytes));
}

/// The summary as one JSON object on stdout (`--json`), for scripts and
/// batch jobs: the same figures as print_summary's.
void print_summary_json(const Compiled& c, double wall) {
  const auto& st = c.solution.stats;
  const auto& s = c.summary;
  const auto per_node = [&](std::uint64_t bytes) {
    return st.memory_nodes ? static_cast<double>(bytes) / static_cast<double>(st.memory_nodes) : 0.0;
  };
  nlohmann::json j;
  j["spec"] = c.plan.spec;
  j["file"] = c.output_path;
  j["stages"] = st.stages;
  j["steps"] = st.steps;
  j["wall_seconds"] = wall;
  j["solve_seconds"] = st.wall_seconds;
  j["cpu_seconds"] = cpu_seconds();
  j["node_updates"] = st.node_updates;
  j["node_updates_per_second"] = st.wall_seconds > 0 ? static_cast<double>(st.node_updates) / st.wall_seconds : 0.0;
  j["peak_rss_bytes"] = peak_rss_bytes();
  j["solver_memory"] = {{"estimate_bytes", st.peak_memory_bytes},
                        {"nodes", st.memory_nodes},
                        {"bytes_per_node",
                         {{"values", per_node(st.memory.values)},
                          {"fields", per_node(st.memory.fields)},
                          {"released_terminals", per_node(st.memory.released)},
                          {"masks", per_node(st.memory.masks)},
                          {"edges", per_node(st.memory.edges)},
                          {"snapshots", per_node(st.memory.snapshots)},
                          {"scratch", per_node(st.memory.scratch)}}}};
  j["ranks"] = st.ranks;
  if (st.ranks > 1) {
    j["split"] = st.split;
    j["halo_bytes"] = st.halo_bytes;
    j["halo_seconds"] = st.halo_seconds;
  }
  j["v_min"] = s.v_min;
  j["v_max"] = s.v_max;
  j["positive_share"] = s.positive_share;
  j["bound"] = s.bound;
  j["nodes"] = s.nodes;
  j["value_arrays"] = s.snapshots;
  j["data_bytes"] = s.data_bytes;
  j["file_bytes"] = s.file_bytes;
  j["precision"] = rt::to_string(c.settings.solver.precision);
  nlohmann::json conv = nlohmann::json::array();
  for (std::size_t i = 0; i < c.solution.data().stages.size(); ++i)
    if (const auto& cv = c.solution.data().stages[i].converged)
      conv.push_back({{"stage", i + 1}, {"converged_after", cv->time}, {"residual", cv->residual},
                      {"zero_set_settled_after", cv->zero_set_time}, {"tolerance", cv->tolerance},
                      {"window", cv->window}, {"largest_change", cv->largest_change},
                      {"band", std::isfinite(cv->band) ? nlohmann::json(cv->band) : nlohmann::json(nullptr)}});
  if (!conv.empty()) j["converged"] = conv;
  j["stored_as"] = c.settings.single_precision ? "float32" : "float64";
  j["output_rule"] = c.settings.output_rule;
  if (s.error)
    j["error"] = {{"max", s.error->max},
                  {"median", s.error->median},
                  {"uncertain_share", s.error->uncertain_share},
                  {"coarse_nodes", s.error->coarse_nodes},
                  {"coarser_nodes", s.error->coarser_nodes},
                  {"coarse_seconds", s.error->coarse_seconds}};
  fmt::print("{}\n", j.dump());
}

int interrupted(const std::string& out) {
  fmt::print(stderr, "hjc compile: interrupted; {} was not written\n", out);
  return 130;
}

/// What a compile that failed says, where the common rule does not do: an
/// interrupted solve (exit 130), a plan refused for memory (what to change),
/// a failure once the output file is known (it was not written).
std::optional<int> compile_failed(const std::exception& e, const std::string& out, bool solving, bool quiet,
                                  bool memory_limit) {
  if (dynamic_cast<const DiagnosticError*>(&e)) return std::nullopt;
  const auto* solve = dynamic_cast<const SolveFailure*>(&e);
  if (solve && ::isatty(2) && !quiet && !solve->memory) fmt::print(stderr, "\n");
  if ((solve && solve->interrupted) || SigintFlag::interrupted()) return interrupted(out);
  if (solve && solve->memory)
    return fail("compile", fmt::format("{}; use --nodes for a coarser grid{}{}",
                                       e.what(), memory_limit ? " or raise --max-memory" : "",
#ifdef HJC_WITH_MPI
                                       ", or split it over more ranks (mpirun -n P hjc compile; docs/scale.md)"
#else
                                       ""
#endif
                                       ));
  if (solve || (!out.empty() && solving)) return fail("compile", fmt::format("{}; {} was not written", e.what(), out));
  return fail("compile", e.what());
}

int run_compile(const CompileArgs& args) {
  const auto wall_start = std::chrono::steady_clock::now();
  CompileRequest request;
  std::optional<ProgressPrinter> printer;
  std::string out = args.output;  // where the file goes, once known
  std::optional<SigintFlag> sigint;
  const OwnRule own = [&](const std::exception& e) {
    return compile_failed(e, out, printer.has_value(), args.quiet, request.solve.max_memory_bytes != 0);
  };
  Compiled c;
  const int failed = run_guarded("compile", [&] {
    request = request_from(args);
    if (const unsigned cores = std::thread::hardware_concurrency(); cores > 0 && args.threads > static_cast<int>(cores))
      fmt::print(stderr,
                 "hjc compile: warning: --threads {} is more than this machine's {} cores: the threads beyond them "
                 "only take turns on a core (the values do not depend on the count)\n",
                 args.threads, cores);
    request.before_solve = [&](const Compiled& planned) {
      fmt::print(stderr, "{}", render(planned.warnings, planned.model.source.get()));
      out = planned.output_path;
      printer.emplace(args.quiet, static_cast<std::size_t>(planned.settings.solver.rk_order));
    };
    request.solve.progress = [&printer](const SolveProgress& p) { (*printer)(p); };
    request.solve.stop_requested = [] { return SigintFlag::interrupted(); };
    sigint.emplace();
    c = compile(request);
    return 0;
  }, Others::error, own);
  if (failed != 0) return failed;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (!args.quiet) print_summary(c, wall);
  if (args.json) print_summary_json(c, wall);
  else if (!args.quiet) fmt::print("wrote {}\n", c.output_path);
  return 0;
}

}  // namespace

void add_compile_command(CLI::App& app, ExitCode& code) {
  auto [cmd, args] = add_command(app, code, run_compile);
  add_spec_file(*cmd, args->file);
  add_spec_choice(*cmd, args->spec);
  cmd->add_option("-o,--output", args->output, "Output file (default: the spec's `output` file, else next to the spec: drone.stl -> drone.h5)")
      ->check(non_empty_path());
  cmd->add_flag("--force", args->force, "Replace a read-only file at the output path (a device or a folder never is)");
  cmd->add_flag("--json", args->json, "Print the summary as one JSON object on stdout (with -q: that alone)");
  cmd->add_option("--threads", args->threads,
                  "Worker threads (default: the spec's `threads`, else all cores; results do not depend on it)")
      ->check(thread_count());
  cmd->add_option("--scheme", args->scheme, "Spatial scheme")->check(CLI::IsMember(scheme_choices(/*best_first=*/true)));
  cmd->add_option("--rk", args->rk, "TVD Runge-Kutta order")->check(CLI::IsMember({1, 2, 3}));
  cmd->add_option("--cfl", args->cfl, "CFL number in (0, 1]")->check(CLI::Range(1e-6, 1.0));
  cmd->add_option("--converge", args->converge,
                  "Unbounded windows [a, inf): converged once V changes by at most this over one window, at every "
                  "node (default 1e-4)")
      ->check(positive_number_check("--converge 1e-4"));
  cmd->add_option("--converge-window", args->converge_window,
                  "... the window: seconds of solve time between the values compared (default 1)")
      ->check(positive_number_check("--converge-window 1"));
  cmd->add_option("--converge-max-time", args->converge_max_time,
                  "... and the longest it may take, in seconds of solve time (default 100)")
      ->check(positive_number_check("--converge-max-time 100"));
  cmd->add_option("--converge-band", args->converge_band,
                  "... and where the tolerance holds: at the nodes with |V| <= this (default: every node)")
      ->check(positive_number_check("--converge-band 1"));
  cmd->add_option("--nodes", args->nodes, "Grid nodes: N for every axis, or name=N,... per axis")
      ->each([given = &args->nodes_given](const std::string&) { *given = true; });
  cmd->add_option("--max-memory", args->max_memory, "Refuse plans that need more memory (e.g. 512M, 8G)");
  cmd->add_option("--every", args->every,
                  "Snapshots every DT in each stage's slice, plus its ends (replaces the spec's `output ... at` / "
                  "`every`; default: every horizon/40)")
      ->check(time_step_check);
  cmd->add_option("--store-precision", args->store_precision,
                  "Value arrays in the file as double (float64) or single (float32: half the size); default: the "
                  "precision V is computed in (--precision)")
      ->check(CLI::IsMember({"single", "double"}));
  cmd->add_option("--precision", args->precision,
                  "Compute V in double (float64, default) or single (float32: about 7 significant digits, faster; "
                  "its error: docs/accuracy.md). The file then stores it in the same precision unless "
                  "--store-precision or the spec's `store` says otherwise")
      ->check(CLI::IsMember({"single", "double"}));
  cmd->add_flag("--error-estimate", args->error_estimate,
                "Also solve on a grid with half the nodes per axis (about 2^-(d+1) of the time) and store each node's "
                "error estimate e beside V: eval, certify and plot then say where the sign of V is uncertain "
                "(docs/accuracy.md); not under mpirun");
  add_planner_limits(*cmd, args->max_memory_tasks, args->clock_samples);
  cmd->add_option("--bound", args->bound, "Allow a sound bound where no exact plan exists")
      ->check(CLI::IsMember({"under"}));
  cmd->add_option("--ranks-per-axis", args->ranks_per_axis,
                  "Under mpirun: how many ranks split each axis, one count per axis (e.g. 2,1,1; the product is the "
                  "rank count); default: the split that exchanges the fewest halo nodes");
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing but errors: no progress, summary or `wrote FILE` line");
}

}  // namespace hjc::cli
