// `hjc simulate OUT.h5 --from name=v,... [--disturbance worst|zero|random[:SEED]|FILE.csv]
//  [--dt DT] [--duration T] [-o trace.csv] [--json]`: the closed loop of a compiled spec from
// one start (behaviour/simulate.hpp), the spec's robustness on the trace
// (behaviour/monitor.hpp) and the verdict.
#include "behaviour/monitor.hpp"
#include "behaviour/simulate.hpp"
#include "cli/command.hpp"
#include "cli/point_args.hpp"
#include "compiler/solution.hpp"
#include "runtime/io/output_target.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace hjc::cli {

namespace {

struct SimulateArgs {
  std::string file;
  std::vector<std::string> from;
  std::string disturbance = "worst";
  std::string dt;
  std::string duration;
  std::string output;
  bool force = false;
  bool json = false;
  static constexpr const char* name = "simulate";
  static constexpr const char* description = "Simulate the closed loop of a compiled spec (.h5) and monitor the spec";
};

nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void print_json(const SimulateArgs& args, const Solution& sol, const SimulationOptions& opts, const Simulation& sim,
                double rob) {
  nlohmann::json j;
  j["robustness"] = json_number(rob);
  j["satisfied"] = rob > 0.0;
  j["value_at_start"] = json_number(sim.value_at_start);
  j["samples"] = sim.trace.samples();
  j["trace"] = args.output.empty() ? nlohmann::json(nullptr) : nlohmann::json(args.output);
  j["spec"] = sol.spec_name();
  j["disturbance"] = opts.disturbance.describe();
  j["dt"] = sim.dt;
  j["choice"] = sim.choice;
  j["left_grid"] = sim.left_grid;
  j["events"] = nlohmann::json::array();
  for (const auto& e : sim.events) j["events"].push_back({{"t", e.t}, {"text", e.text}});
  fmt::print("{}\n", j.dump());
}

void print_text(const SimulateArgs& args, const Solution& sol, const SimulationOptions& opts, const Simulation& sim,
                const std::vector<double>& x0, double rob) {
  std::vector<std::string> start;
  for (std::size_t k = 0; k < x0.size(); ++k) start.push_back(fmt::format("{} = {:g}", sol.axes()[k].name, x0[k]));
  if (sim.dt == 0.0)  // a state formula: nothing moves
    fmt::print("{} from {}: V = {:.4g}; a state formula (no time): its value is its predicate's at the start\n",
               sol.spec_name(), fmt::join(start, ", "), sim.value_at_start);
  else
    fmt::print("{} from {}: V = {:.4g}; disturbance {}, dt {:.4g}, {} samples to t = {:g}\n", sol.spec_name(),
               fmt::join(start, ", "), sim.value_at_start, opts.disturbance.describe(), sim.dt, sim.trace.samples(),
               sim.trace.time().back());
  if (!sim.choice.empty()) fmt::print("  the controller {}\n", sim.choice);
  for (const auto& e : sim.events) fmt::print("  t = {:.4g}: {}\n", e.t, e.text);
  fmt::print("robustness {:.6g}: {}\n", rob,
             rob > 0.0 ? "satisfied" : rob < 0.0 ? "violated" : "on the boundary (robustness 0: not satisfied)");
  if (!args.output.empty()) fmt::print("wrote {}\n", args.output);
}

int run_simulate(const SimulateArgs& args) {
  return run_guarded("simulate", [&] {
    SimulationOptions opts;
    double duration = 0.0;
    const Assignments from = as_usage([&] {
      Assignments start;
      for (const auto& f : args.from) parse_assignments(f, "--from", start);
      if (!args.dt.empty()) {
        opts.dt = parse_number(args.dt, "--dt");
        if (opts.dt <= 0) throw std::invalid_argument(fmt::format("--dt: {} is not a positive step", args.dt));
      }
      if (!args.duration.empty()) {
        duration = parse_number(args.duration, "--duration");
        if (!(duration > 0))
          throw std::invalid_argument(fmt::format("--duration: {} is not a positive time", args.duration));
      }
      return start;
    });
    // where the trace goes, checked before simulating (a device or a folder is never replaced)
    const std::string trace_out = args.output.empty() ? std::string() : rt::output_target(args.output, args.force);
    Solution sol = Solution::load(args.file);
    opts.disturbance = DisturbancePolicy::parse(args.disturbance);
    check_state_names(from, sol.axis_names());
    const std::vector<double> x0 = sol.point(std::map<std::string, double>(from.begin(), from.end()));
    PlanController controller(sol, duration);
    Simulation sim = simulate(controller, x0, opts);
    for (const auto& w : sim.warnings) fmt::print(stderr, "hjc simulate: warning: {}\n", w);
    const double rob = robustness(sol.model(), sol.spec_name(), sim.trace);
    if (!trace_out.empty()) write_trace_csv(trace_out, sim.trace);
    if (args.json)
      print_json(args, sol, opts, sim, rob);
    else
      print_text(args, sol, opts, sim, x0, rob);
    return 0;
  });
}

}  // namespace

void add_simulate_command(CLI::App& app, ExitCode& code) {
  auto [cmd, args] = add_value_command(app, code, run_simulate);
  add_repeated(*cmd, "--from", args->from, "The start: name=value for every state, comma-separated (px=3,py=3)")
      ->required();
  cmd->add_option("--disturbance", args->disturbance,
                  "worst (default), zero, random[:SEED] (uniform in D, held for each step) or FILE.csv (columns t, "
                  "d[0], ...)");
  cmd->add_option("--dt", args->dt, "The step (default: the grid's CFL step)");
  cmd->add_option("--duration", args->duration,
                  "Simulate on [0, T] (default: the spec's horizon; for an unbounded window [a, inf), its "
                  "finite part plus the time its stages took to converge)");
  cmd->add_option("-o,--output", args->output, "Write the trace CSV here (t, states, u[i], d[k], V, stage)")
      ->check(non_empty_path());
  cmd->add_flag("--force", args->force, "Replace a read-only file at -o (a device or a folder never is)");
  cmd->add_flag("--json", args->json, "Print one JSON object (robustness, satisfied, value_at_start, samples, trace)");
}

}  // namespace hjc::cli
