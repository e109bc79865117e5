// `hjc monitor SPEC.stl [--spec NAME] TRACE.csv [--time T] [--json]`: the
// STL robustness of a spec on a sampled trace (behaviour/monitor.hpp,
// docs/monitor.md) and its verdict. Needs only the typed model (no plan):
// it works for specs the planner refuses. Exit 0 whatever the verdict, 1 for
// bad input (spec text, trace file, spec choice), 2 for usage errors.
#include "behaviour/monitor.hpp"
#include "behaviour/trace.hpp"
#include "compiler/api.hpp"
#include "compiler/build/build_model.hpp"
#include "cli/command.hpp"
#include "compiler/compile.hpp"
#include "compiler/plan/planner.hpp"
#include "grammar/parse.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>

namespace hjc::cli {

namespace {

struct MonitorArgs {
  std::string spec_file;
  std::string trace_file;
  std::string spec;
  std::string time = "0";
  bool json = false;
};

std::optional<double> finite_number(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

int run_monitor(const MonitorArgs& args) {
  auto fail = [](const std::string& msg) {
    fmt::print(stderr, "hjc monitor: error: {}\n", msg);
    return 1;
  };
  const auto time = finite_number(args.time);
  if (!time) {
    fmt::print(stderr, "hjc monitor: error: --time: '{}' is not a finite number\n", args.time);
    return 2;
  }
  ParseResult parsed = parse_file(args.spec_file);
  if (!parsed.ok()) {
    std::fputs(render(parsed.diagnostics, parsed.source.get()).c_str(), stderr);
    return 1;
  }
  Model model;
  try {
    model = build_model(*parsed.file);
  } catch (const DiagnosticError& e) {
    std::fputs(render(e.diagnostics(), parsed.source.get()).c_str(), stderr);
    return 1;
  }
  const SpecIR* chosen = nullptr;
  try {
    chosen = &spec_named(model, args.spec.empty() ? default_spec(model) : args.spec);
  } catch (const std::invalid_argument& e) {
    // default_spec names the file itself; an unknown --spec gets it here
    return fail(args.spec.empty() ? std::string(e.what()) : fmt::format("{}: {}", args.spec_file, e.what()));
  }
  const SpecIR& spec = *chosen;
  try {
    const Trace trace = read_trace_csv(args.trace_file);
    const double r = robustness(spec.formula, state_names(model.system), trace, *time);
    if (args.json) {
      nlohmann::json j;
      j["spec"] = spec.name;
      j["trace"] = args.trace_file;
      j["time"] = *time;
      j["samples"] = trace.samples();
      j["robustness"] = std::isfinite(r) ? nlohmann::json(r) : nlohmann::json(nullptr);  // JSON has no infinity
      j["satisfied"] = r > 0;
      fmt::print("{}\n", j.dump());
      return 0;
    }
    fmt::print("{} on {} ({} sample{}, t in [{:g}, {:g}])\n", spec.name, args.trace_file, trace.samples(),
               trace.samples() == 1 ? "" : "s", trace.time().front(), trace.time().back());
    fmt::print("  robustness at t = {:g}: {:.9g}\n", *time, r);
    if (r > 0)
      fmt::print("  satisfied: robustness > 0, the trace meets {} with that margin\n", spec.name);
    else if (r < 0)
      fmt::print("  violated: robustness < 0, the trace misses {} by that margin\n", spec.name);
    else
      fmt::print("  not satisfied: robustness = 0, the trace is on the boundary of {} (no margin either way)\n",
                 spec.name);
    return 0;
  } catch (const std::exception& e) {  // TraceError: the file, its columns, its time span
    return fail(e.what());
  }
}

}  // namespace

void add_monitor_command(CLI::App& app, ExitCode& code) {
  auto args = std::make_shared<MonitorArgs>();
  auto* cmd = app.add_subcommand("monitor", "The STL robustness of a spec on a sampled trace (.csv)");
  cmd->add_option("spec_file", args->spec_file, "Spec file")->required();
  cmd->add_option("trace", args->trace_file, "Trace CSV: a 't' column and one column per state")->required();
  cmd->add_option("--spec", args->spec, "Which spec of the file (needed when it has several)");
  cmd->add_option("--time", args->time, "The time t the robustness is taken at (default 0)");
  cmd->add_flag("--json", args->json, "Print one JSON object (robustness, satisfied, spec, samples, ...)");
  cmd->callback([args, &code] { code.value = run_monitor(*args); });
}

}  // namespace hjc::cli
