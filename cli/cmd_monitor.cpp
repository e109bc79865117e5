// `hjc monitor SPEC.stl [--spec NAME] TRACE.csv [--time T] [--json]`: the
// STL robustness of a spec on a sampled trace (behaviour/monitor.hpp,
// docs/monitor.md) and its verdict. Needs only the typed model (no plan):
// it works for specs the planner refuses. Exit 0 whatever the verdict, 1 for
// bad input (spec text, trace file, spec choice), 2 for usage errors.
#include "behaviour/monitor.hpp"
#include "behaviour/trace.hpp"
#include "compiler/solve.hpp"
#include "cli/command.hpp"
#include "cli/point_args.hpp"
#include "compiler/compile.hpp"
#include "compiler/plan/planner.hpp"
#include "grammar/parse.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <memory>
#include <string>

namespace hjc::cli {

namespace {

struct MonitorArgs {
  std::string spec_file;
  std::string trace_file;
  std::string spec;
  std::string time = "0";
  bool json = false;
  static constexpr const char* name = "monitor";
  static constexpr const char* description = "The STL robustness of a spec on a sampled trace (.csv)";
};

/// The robustness and its verdict, as text or JSON.
void print_robustness(const MonitorArgs& args, const SpecIR& spec, const Trace& trace, double time, double r) {
  if (args.json) {
    nlohmann::json j;
    j["spec"] = spec.name;
    j["trace"] = args.trace_file;
    j["time"] = time;
    j["samples"] = trace.samples();
    j["robustness"] = std::isfinite(r) ? nlohmann::json(r) : nlohmann::json(nullptr);  // JSON has no infinity
    j["satisfied"] = r > 0;
    // only for a spec with an unbounded operator: a bounded spec's object is as it was
    if (has_unbounded(spec.formula)) j["finite_trace"] = true;
    fmt::print("{}\n", j.dump());
    return;
  }
  fmt::print("{} on {} ({} sample{}, t in [{:g}, {:g}])\n", spec.name, args.trace_file, trace.samples(),
             trace.samples() == 1 ? "" : "s", trace.time().front(), trace.time().back());
  fmt::print("  robustness at t = {:g}: {:.9g}\n", time, r);
  if (has_unbounded(spec.formula))
    fmt::print("  note: finite-trace robustness: each unbounded window [t + a, inf) is cut at the trace's end "
               "(t = {:g}), its last sample held past it (docs/monitor.md)\n",
               trace.time().back());
  if (r > 0)
    fmt::print("  satisfied: robustness > 0, the trace meets {} with that margin\n", spec.name);
  else if (r < 0)
    fmt::print("  violated: robustness < 0, the trace misses {} by that margin\n", spec.name);
  else
    fmt::print("  not satisfied: robustness = 0, the trace is on the boundary of {} (no margin either way)\n",
               spec.name);
}

/// Exit 2 for --time, 1 for the spec file (its diagnostics), the spec choice
/// and the trace (TraceError: the file, its columns, its time span); any
/// other exception is an internal error.
int run_monitor(const MonitorArgs& args) {
  return run_guarded("monitor", [&] {
    const double time = as_usage([&] { return parse_number(args.time, "--time"); });
    const ParseResult parsed = parse_file(args.spec_file);
    const Model model = checked_model(parsed);
    // default_spec names the file itself; an unknown --spec gets it here
    const SpecIR& spec = as_input<std::invalid_argument>(
        [&]() -> const SpecIR& { return spec_named(model, args.spec.empty() ? default_spec(model) : args.spec); },
        args.spec.empty() ? std::string() : args.spec_file);
    return as_input([&] {
      const Trace trace = read_trace_csv(args.trace_file);
      const double r = robustness(spec.formula, state_names(model.system), trace, time);
      print_robustness(args, spec, trace, time, r);
      return 0;
    });
  }, Others::internal);
}

}  // namespace

void add_monitor_command(CLI::App& app, ExitCode& code) {
  auto [cmd, args] = add_command(app, code, run_monitor);
  add_spec_file(*cmd, args->spec_file, "spec_file");
  cmd->add_option("trace", args->trace_file, "Trace CSV: a 't' column and one column per state")->required();
  add_spec_choice(*cmd, args->spec);
  cmd->add_option("--time", args->time, "The time t the robustness is taken at (default 0)");
  cmd->add_flag("--json", args->json, "Print one JSON object (robustness, satisfied, spec, samples, ...)");
}

}  // namespace hjc::cli
