// `hjc compile FILE [--spec NAME] [-o OUT.h5] [--threads N] [--scheme S]
// [--rk K] [--cfl C] [--nodes N | --nodes name=N,...] [--max-memory SIZE]
// [--bound under] [--quiet]`: parse, check, plan and solve a spec, and write
// its value function to an .h5 file (runtime/io_hdf5.hpp). Command-line
// settings override the spec's `solve` block. The file appears only when
// everything succeeded; Ctrl-C stops between time steps and leaves no file.
#include "compiler/api.hpp"
#include "compiler/build_model.hpp"
#include "compiler/cli/command.hpp"
#include "runtime/memory.hpp"

#include <fmt/format.h>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <memory>
#include <string>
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
  std::string max_memory;
  std::string bound;
  bool quiet = false;
};

std::atomic<bool> g_interrupted{false};

extern "C" void on_sigint(int) {
  g_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C kills at once
}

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

/// Progress on stderr: a redrawn bar on a terminal, one line per stage otherwise.
class ProgressPrinter {
 public:
  ProgressPrinter(bool quiet, std::size_t rk) : quiet_(quiet), tty_(::isatty(2) != 0), rk_(rk) {}

  void operator()(const SolveProgress& p) {
    if (quiet_) return;
    const double span = p.t1 - p.t0;
    if (p.stage_done) {
      if (tty_) fmt::print(stderr, "\r\033[K");
      const double updates = static_cast<double>(p.nodes) * static_cast<double>(p.steps) *
                             static_cast<double>(rk_) * static_cast<double>(p.group_size);
      fmt::print(stderr, "stage {}/{} t in [{:g}, {:g}]{}: {} steps, {}, {} node updates/s\n", p.stage + 1, p.stages,
                 p.t0, p.t1, p.group_size > 1 ? fmt::format(" ({} in lockstep)", p.group_size) : "", p.steps,
                 format_seconds(p.stage_seconds),
                 format_rate(p.stage_seconds > 0 ? updates / p.stage_seconds : 0.0));
      stage_start_ = p.elapsed_seconds;
      return;
    }
    if (!tty_) return;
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
    fmt::print(stderr, "\r\033[Kstage {}/{} [{}{}] t = {:.4g} in [{:g}, {:g}], {} steps, {} node updates/s, ETA {}",
               p.stage + 1, p.stages, std::string(static_cast<std::size_t>(filled), '#'),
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
};

/// "--nodes 51" or "--nodes px=101,py=81".
void parse_nodes(const std::string& text, SolveOptions& opts) {
  if (text.empty()) return;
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
    opts.axis_nodes[part.substr(0, eq)] = parse_count(part.substr(eq + 1));
  }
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

int run_compile(const CompileArgs& args) {
  namespace fs = std::filesystem;
  const auto wall_start = std::chrono::steady_clock::now();
  auto fail = [](const std::string& msg) {
    fmt::print(stderr, "hjc compile: error: {}\n", msg);
    return 1;
  };

  // ---- options (before any work: a usage mistake costs nothing) ----
  SolveOptions opts;
  PlanOptions plan_opts;
  try {
    if (args.threads < 0) throw std::invalid_argument("--threads must be positive");
    opts.threads = args.threads;
    if (!args.scheme.empty()) opts.scheme = rt::parse_scheme(args.scheme);
    if (args.rk != 0) opts.rk_order = args.rk;
    if (args.cfl != 0) opts.cfl = args.cfl;
    parse_nodes(args.nodes, opts);
    if (!args.max_memory.empty()) {
      auto b = rt::parse_byte_size(args.max_memory);
      if (!b || *b == 0)
        throw std::invalid_argument(fmt::format("--max-memory: '{}' is not a size (e.g. 512M, 8G)", args.max_memory));
      opts.max_memory_bytes = *b;
    }
    if (!args.bound.empty()) {
      if (args.bound != "under") throw std::invalid_argument(fmt::format("--bound: only 'under' is offered, not '{}'", args.bound));
      plan_opts.bound_under = true;
    }
  } catch (const std::exception& e) {
    return fail(e.what());
  }

  // ---- front half: every user error is a Diagnostic ----
  std::shared_ptr<const SourceFile> source;
  Model model;
  Plan plan;
  std::string spec_name = args.spec;
  try {
    auto parsed = parse_file(args.file);
    source = parsed.source;
    SpecFile ast = std::move(parsed).take();
    model = build_model(ast);
    if (spec_name.empty()) {
      if (model.specs.size() != 1) {
        std::vector<std::string> names;
        for (const auto& s : model.specs) names.push_back(s.name);
        return fail(model.specs.empty()
                        ? fmt::format("{} defines no spec", args.file)
                        : fmt::format("{} defines {} specs ({}); choose one with --spec NAME", args.file,
                                      model.specs.size(), fmt::join(names, ", ")));
      }
      spec_name = model.specs.front().name;
    }
    plan = hjc::plan(model, spec_name, plan_opts);
    fmt::print(stderr, "{}", render(plan.warnings, source.get()));
  } catch (const DiagnosticError& e) {
    fmt::print(stderr, "{}", render(e.diagnostics(), source.get()));
    return 1;
  }

  ResolvedSettings settings;
  try {
    settings = resolve_settings(model, spec_name, opts);
  } catch (const DiagnosticError& e) {
    fmt::print(stderr, "{}", render(e.diagnostics(), source.get()));
    return 1;
  } catch (const std::exception& e) {
    return fail(e.what());
  }

  {
    double horizon = 0;
    for (const auto& st : plan.stages)
      if (!st.solve_once) horizon = std::max(horizon, st.t1);
    for (double t : settings.output_times)
      if (t > horizon + 1e-9)
        fmt::print(stderr, "hjc compile: warning: output time {:g} is after the end of {} (t = {:g}); nothing is stored there\n",
                   t, spec_name, horizon);
  }

  // ---- where the file goes: -o, else the solve block's output (next to the spec), else spec.h5 ----
  fs::path out;
  if (!args.output.empty()) {
    out = args.output;
  } else if (!settings.output_path.empty()) {
    out = fs::path(settings.output_path).is_absolute() ? fs::path(settings.output_path)
                                                       : fs::path(args.file).parent_path() / settings.output_path;
  } else {
    out = fs::path(args.file).replace_extension(".h5");
  }
  {
    fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return fail(fmt::format("cannot write {}: {} is not a directory", out.string(), dir.string()));
    if (::access(dir.c_str(), W_OK) != 0)
      return fail(fmt::format("cannot write {}: no permission to write in {}", out.string(), dir.string()));
    if (fs::is_directory(out, ec)) return fail(fmt::format("cannot write {}: it is a directory", out.string()));
    if (fs::exists(out, ec) && fs::equivalent(out, args.file, ec))
      return fail(fmt::format("-o {} is the spec file itself; choose another output", out.string()));
  }

  // ---- solve ----
  ProgressPrinter printer(args.quiet, static_cast<std::size_t>(settings.solver.rk_order));
  opts.progress = [&printer](const SolveProgress& p) { printer(p); };
  opts.stop_requested = [] { return g_interrupted.load(); };
  g_interrupted.store(false);
  auto old_handler = std::signal(SIGINT, on_sigint);
  struct RestoreSignal {
    decltype(old_handler) h;
    ~RestoreSignal() { std::signal(SIGINT, h); }
  } restore{old_handler};

  Solution sol;
  try {
    sol = solve(model, plan, opts);
    sol.save(out.string(), [] { return g_interrupted.load(); });
  } catch (const SolveFailure& e) {
    if (::isatty(2) && !args.quiet && !e.memory) fmt::print(stderr, "\n");
    if (e.interrupted || g_interrupted.load()) {
      fmt::print(stderr, "hjc compile: interrupted; {} was not written\n", out.string());
      return 130;
    }
    if (e.memory)
      return fail(fmt::format("{}; use --nodes for a coarser grid{}", e.what(),
                              opts.max_memory_bytes ? " or raise --max-memory" : ""));
    return fail(fmt::format("{}; {} was not written", e.what(), out.string()));
  } catch (const std::exception& e) {
    if (g_interrupted.load()) {
      fmt::print(stderr, "hjc compile: interrupted; {} was not written\n", out.string());
      return 130;
    }
    return fail(fmt::format("{}; {} was not written", e.what(), out.string()));
  }

  // ---- summary ----
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const auto& V = sol.data().answer.values;
  double vmin = INFINITY, vmax = -INFINITY;
  std::size_t positive = 0;
  for (double v : V) {
    vmin = std::min(vmin, v);
    vmax = std::max(vmax, v);
    positive += v > 0;
  }
  if (!args.quiet) {
    const auto& st = sol.stats;
    fmt::print(stderr, "{}: {} stage{}, {} steps, {} ({} solving, {} CPU), {} node updates/s, peak memory {}\n",
               spec_name, st.stages, st.stages == 1 ? "" : "s", st.steps, format_seconds(wall),
               format_seconds(st.wall_seconds), format_seconds(cpu_seconds()),
               format_rate(st.wall_seconds > 0 ? static_cast<double>(st.node_updates) / st.wall_seconds : 0.0),
               rt::format_bytes(peak_rss_bytes()));
    fmt::print(stderr, "V(., 0) in [{:.4g}, {:.4g}], V > 0 on {:.1f}% of the grid{}\n", vmin, vmax,
               V.empty() ? 0.0 : 100.0 * static_cast<double>(positive) / static_cast<double>(V.size()),
               sol.is_bound() ? " (a sound under-approximation: --bound under)" : "");
  }
  if (!args.quiet) fmt::print("wrote {}\n", out.string());
  return 0;
}

}  // namespace

void add_compile_command(CLI::App& app, ExitCode& code) {
  auto args = std::make_shared<CompileArgs>();
  auto* cmd = app.add_subcommand("compile", "Compile a spec into its value function (.h5)");
  cmd->add_option("file", args->file, "Spec file")->required();
  cmd->add_option("--spec", args->spec, "Which spec of the file (needed when it has several)");
  cmd->add_option("-o,--output", args->output, "Output file (default: the spec's `output` file, else next to the spec: drone.stl -> drone.h5)");
  cmd->add_option("--threads", args->threads, "Worker threads (default: the spec's `threads`, else all cores; results do not depend on it)");
  cmd->add_option("--scheme", args->scheme, "Spatial scheme")->check(CLI::IsMember({"weno5", "eno3", "eno2", "upwind1"}));
  cmd->add_option("--rk", args->rk, "TVD Runge-Kutta order")->check(CLI::IsMember({1, 2, 3}));
  cmd->add_option("--cfl", args->cfl, "CFL number in (0, 1]")->check(CLI::Range(1e-6, 1.0));
  cmd->add_option("--nodes", args->nodes, "Grid nodes: N for every axis, or name=N,... per axis");
  cmd->add_option("--max-memory", args->max_memory, "Refuse plans that need more memory (e.g. 512M, 8G)");
  cmd->add_option("--bound", args->bound, "Allow a sound bound where no exact plan exists")
      ->check(CLI::IsMember({"under"}));
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing but errors: no progress, summary or `wrote FILE` line");
  cmd->callback([args, &code] { code.value = run_compile(*args); });
}

}  // namespace hjc::cli
