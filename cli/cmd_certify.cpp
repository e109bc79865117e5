// `hjc certify OUT.h5 [--samples N] [--margin M] [--seed S] [--random K]
//  [--dt DT] [--threads N] [--json]`: Monte-Carlo certification of a compiled
// value against its spec (behaviour/certify.hpp): from random initial states,
// closed loops under the worst case and K random disturbances, each trace
// monitored (behaviour/monitor.hpp). A file compiled with --error-estimate
// takes each state's error estimate e as its margin unless --margin is
// given; the states with |V| <= e are reported as uncertain.
#include "behaviour/certify.hpp"
#include "behaviour/monitor.hpp"
#include "cli/command.hpp"
#include "cli/point_args.hpp"
#include "compiler/solution.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

namespace hjc::cli {

namespace {

struct CertifyArgs {
  std::string file;
  std::size_t samples = 200;
  std::string margin;  // "": the file's error estimate when it has one, else 0
  std::uint64_t seed = 1;
  std::size_t random = 3;
  std::string dt;
  std::string duration;  // "": the spec's horizon (PlanController)
  int threads = 0;
  bool json = false;
  bool quiet = false;
  static constexpr const char* name = "certify";
  static constexpr const char* description = "Check a compiled value against its spec by simulation (Monte Carlo)";
};

std::string percent(std::size_t k, std::size_t n) {
  return n == 0 ? std::string("-") : fmt::format("{:.1f}%", 100.0 * static_cast<double>(k) / static_cast<double>(n));
}

/// The options from the arguments; a wrong value throws (a usage error).
/// Without --margin the margin is the file's error estimate (set once the
/// file is read: error_margin_if_any).
CertifyOptions options_from(const CertifyArgs& args) {
  CertifyOptions opts;
  opts.samples = args.samples;
  opts.seed = args.seed;
  opts.random_disturbances = args.random;
  opts.threads = args.threads;
  if (!args.margin.empty()) {
    opts.margin = parse_number(args.margin, "--margin");
    if (opts.margin < 0) throw std::invalid_argument(fmt::format("--margin: {} is negative", args.margin));
  }
  if (!args.dt.empty()) {
    opts.dt = parse_number(args.dt, "--dt");
    if (opts.dt <= 0) throw std::invalid_argument(fmt::format("--dt: {} is not a positive step", args.dt));
  }
  if (args.samples == 0) throw std::invalid_argument("--samples: needs at least 1");
  if (auto why = count_problem(args.samples, args.random, "--samples", "--random"); !why.empty())
    throw std::invalid_argument(why);
  if (args.threads < 0) throw std::invalid_argument(fmt::format("--threads: {} is negative", args.threads));
  return opts;
}

/// A redrawn bar on a terminal (nothing with --quiet or --json).
std::function<void(std::size_t, std::size_t)> progress_bar(bool tty) {
  return [tty](std::size_t done, std::size_t total) {
    if (!tty) return;
    const std::size_t width = 30, filled = total ? done * width / total : width;
    fmt::print(stderr, "\rcertify [{}{}] {}/{}", std::string(filled, '#'), std::string(width - filled, '.'), done,
               total);
    if (done == total) fmt::print(stderr, "\n");
  };
}

/// The claims' words: "V > e" with the error estimate as the margin, "V > 0.1", "V > 0".
struct Claims {
  std::string positive, negative, neither;
};

Claims claims(const CertifyOptions& opts) {
  if (opts.error_margin) return {"V > e", "V < -e", "|V| <= e (uncertain at this resolution)"};
  // margin 0: "V < 0" and "V = 0", not "V < -0" and "|V| <= 0"
  if (opts.margin > 0)
    return {fmt::format("V > {:g}", opts.margin), fmt::format("V < -{:g}", opts.margin),
            fmt::format("|V| <= {:g}", opts.margin)};
  return {"V > 0", "V < 0", "V = 0"};
}

void print_json(const Certificate& c, const CertifyOptions& opts, const Solution& sol) {
  auto state_json = [&](const std::vector<double>& x) {
    nlohmann::json j = nlohmann::json::object();
    for (std::size_t k = 0; k < x.size(); ++k) j[sol.axes()[k].name] = x[k];
    return j;
  };
  nlohmann::json j;
  j["spec"] = sol.spec_name();
  j["samples"] = c.samples;
  j["margin"] = opts.error_margin ? nlohmann::json("error estimate") : nlohmann::json(opts.margin);
  j["seed"] = opts.seed;
  j["random_disturbances"] = opts.random_disturbances;
  j["positive"] = {{"n", c.positive}, {"satisfied", c.satisfied}};
  j["negative"] = {{"n", c.negative}, {"falsified", c.falsified}};
  j["uncertain"] = {{"n", c.uncertain}};
  j["counterexamples"] = nlohmann::json::array();
  const char* pos = opts.error_margin ? "V > e" : "V > margin";
  const char* neg = opts.error_margin ? "V < -e" : "V < -margin";
  for (const auto& ce : c.counterexamples) {
    nlohmann::json cj{{"state", state_json(ce.state)},
                      {"value", ce.value},
                      {"disturbance", ce.disturbance},
                      {"robustness", ce.robustness},
                      {"claim", ce.claimed_satisfiable ? pos : neg}};
    if (opts.error_margin) cj["error"] = ce.margin;
    j["counterexamples"].push_back(std::move(cj));
  }
  j["seconds"] = c.seconds;
  fmt::print("{}\n", j.dump());
}

void print_text(const Certificate& c, const CertifyOptions& opts, const Solution& sol) {
  fmt::print("certify {}: {} initial states, {} traces each (worst + {} random), {:.2f}s\n", sol.spec_name(),
             c.samples, opts.random_disturbances + 1, opts.random_disturbances, c.seconds);
  const Claims w = claims(opts);
  if (opts.error_margin) fmt::print("  margin: each state's error estimate e (the file's; --margin M replaces it)\n");
  fmt::print("  {}: {} states, {} satisfied under every disturbance ({})\n", w.positive, c.positive, c.satisfied,
             percent(c.satisfied, c.positive));
  fmt::print("  {}: {} states, {} falsified by the worst case ({})\n", w.negative, c.negative, c.falsified,
             percent(c.falsified, c.negative));
  fmt::print("  {}: {} states, not counted\n", w.neither, c.uncertain);
  if (c.counterexamples.empty()) {
    fmt::print("no counterexamples\n");
    return;
  }
  fmt::print("counterexamples (the worst first):\n");
  for (const auto& ce : c.counterexamples) {
    std::vector<std::string> xs;
    for (std::size_t k = 0; k < ce.state.size(); ++k)
      xs.push_back(fmt::format("{}={:.6g}", sol.axes()[k].name, ce.state[k]));
    const std::string v = opts.error_margin ? fmt::format("{:.4g} \u00b1 {:.3g}", ce.value, ce.margin)
                                            : fmt::format("{:.4g}", ce.value);
    const char* claim = ce.claimed_satisfiable ? (opts.error_margin ? "V > e" : "V > 0")
                                               : (opts.error_margin ? "V < -e" : "V < 0");
    fmt::print("  {}  V = {}  {}  robustness {:.4g}  ({} but {})\n", fmt::join(xs, ","), v, ce.disturbance,
               ce.robustness, claim, ce.claimed_satisfiable ? "violated" : "the worst case satisfied");
  }
}

int run_certify(const CertifyArgs& args) {
  return run_guarded("certify", [&] {
    CertifyOptions opts = as_usage([&] { return options_from(args); });
    const double duration = as_usage([&] {
      if (args.duration.empty()) return 0.0;
      const double d = parse_number(args.duration, "--duration");
      if (!(d > 0)) throw std::invalid_argument(fmt::format("--duration: {} is not a positive time", args.duration));
      return d;
    });
    Solution sol = Solution::load(args.file);
    opts.error_margin = args.margin.empty() && sol.has_error_estimate();
    PlanController controller(sol, duration);
    const Model& model = sol.model();
    const std::string spec = sol.spec_name();
    const bool tty = ::isatty(2) != 0 && !args.quiet && !args.json;
    opts.progress = progress_bar(tty);
    opts.stop_requested = [] { return SigintFlag::interrupted(); };
    Certificate c;
    {
      const SigintFlag sigint;
      c = certify(controller, [&](const Trace& tr) { return robustness(model, spec, tr); }, opts);
    }
    if (c.stopped) {
      if (tty) fmt::print(stderr, "\n");
      fmt::print(stderr, "hjc certify: interrupted after {} of {} samples\n", c.samples, opts.samples);
      return 130;
    }
    if (args.json)
      print_json(c, opts, sol);
    else
      print_text(c, opts, sol);
    return 0;
  });
}

}  // namespace

void add_certify_command(CLI::App& app, ExitCode& code) {
  auto [cmd, args] = add_value_command(app, code, run_certify);
  cmd->add_option("--samples", args->samples, "Initial states, uniform on the grid's box (default 200)");
  cmd->add_option("--margin", args->margin,
                  "Count states with V > M or V < -M only (default: each state's error estimate e when the file has "
                  "one, --error-estimate; else 0)");
  cmd->add_option("--seed", args->seed, "Seed of the states and random disturbances (default 1)");
  cmd->add_option("--random", args->random, "Random disturbances per state, besides the worst case (default 3)");
  cmd->add_option("--dt", args->dt, "The simulation step (default: the grid's CFL step)");
  cmd->add_option("--duration", args->duration,
                  "Simulate each state on [0, T] (default: the spec's horizon; for an unbounded window [a, inf), "
                  "its finite part plus the time its stages took to converge)");
  cmd->add_option("--threads", args->threads, "Worker threads (default: every core)")->check(thread_count());
  cmd->add_flag("--json", args->json, "Print one JSON object (positive, negative, counterexamples)");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
}

}  // namespace hjc::cli
