// `hjc plan FILE [--spec NAME] [--format text|dot|json] [--bound under]
// [--emit plan|lowered]`: parse, check and plan; print the stages in solve
// order (backward in time), each with its slice, r / q / l, the rule and the
// paper result it rests on, the answer, and what its solve takes with the
// spec's settings (`solve: at least N time steps ...`; more than a solve may
// take is an error, lower/preflight.hpp). `--emit lowered` prints the
// lowered plan instead (lower.hpp: the runtime source of every tube, on the
// grid of the spec's `solve` block). Exit 0 planned, 1 diagnostics (syntax,
// check, or "not exactly decomposable"), 2 usage.
#include "compiler/solve.hpp"
#include "compiler/lower/memory_budget.hpp"
#include "compiler/lower/preflight.hpp"
#include "cli/command.hpp"
#include "compiler/lower/lower.hpp"
#include "compiler/plan/planner.hpp"
#include "grammar/parse.hpp"

#include <fmt/core.h>

#include <memory>
#include <string>

namespace hjc::cli {

namespace {

struct PlanArgs {
  std::string file, spec, format = "text", bound, emit = "plan";
  std::size_t max_memory_tasks = PlanOptions{}.max_memory_tasks;
  std::size_t clock_samples = PlanOptions{}.clock_samples;
  static constexpr const char* name = "plan";
  static constexpr const char* description = "Plan a spec: the chain of GRA stages its value is computed with";
};

/// What is printed of the plans, in the order planned.
struct Printed {
  nlohmann::json json = nlohmann::json::array();  // --format json: printed at the end
  std::size_t count = 0;
};

/// Plans one spec; prints its warnings and the plan (or keeps its JSON).
void print_plan(const PlanArgs& args, const Model& model, const ParseResult& parsed, const std::string& name,
                const PlanOptions& options, Printed& printed) {
  Plan p = plan(model, name, options);
  std::vector<Diagnostic> warnings = p.warnings;
  if (auto w = memory_warning(model, p)) warnings.push_back(*w);
  const ResolvedSettings settings = resolve_settings(model, name, SolveOptions{});
  for (auto& w : stencil_warnings(model, settings)) warnings.push_back(std::move(w));
  fmt::print(stderr, "{}", render(warnings, parsed.source.get()));
  // more time steps than a solve may take: refused here as compile would
  if (auto refused = step_refusal(model, p, settings)) throw DiagnosticError({std::move(*refused)}, parsed.source);
  if (args.emit == "lowered") {
    fmt::print("{}{}", printed.count ? "\n" : "",
               to_text(lower(model, p, {settings.axes, settings.output_times, settings.output_every})));
  } else if (args.format == "json")
    printed.json.push_back(to_json(p));
  else if (args.format == "dot")
    fmt::print("{}", to_dot(p));
  else
    fmt::print("{}{}solve: {}\n", printed.count ? "\n" : "", to_text(p), describe(estimate_steps(model, p, settings)));
  ++printed.count;
}

/// Every spec is planned; the ones that fail report their diagnostics
/// (exit 1). The file's own errors: exit 1; anything else is an internal error.
int run_plan(const PlanArgs& args) {
  if (args.emit == "lowered" && args.format != "text") {
    fmt::print(stderr, "error: --emit lowered has a text form only (drop --format {})\n", args.format);
    return 2;
  }
  return run_guarded("plan", [&] {
    const ParseResult parsed = parse_file(args.file);
    const Model model = checked_model(parsed);
    PlanOptions options;
    options.bound_under = args.bound == "under";
    options.max_memory_tasks = args.max_memory_tasks;
    options.clock_samples = args.clock_samples;
    std::vector<std::string> names;
    if (!args.spec.empty())
      names.push_back(args.spec);
    else
      for (auto& s : model.specs) names.push_back(s.name);
    std::vector<Diagnostic> failed;
    Printed printed;
    for (const auto& name : names) {
      try {
        print_plan(args, model, parsed, name, options, printed);
      } catch (const DiagnosticError& e) {  // not a failure of the command: the next spec is planned
        failed.insert(failed.end(), e.diagnostics().begin(), e.diagnostics().end());
      }
    }
    if (args.format == "json" && printed.count)
      fmt::print("{}\n", (printed.json.size() == 1 ? printed.json[0] : printed.json).dump(2));
    if (!failed.empty()) fmt::print(stderr, "{}", render(failed, parsed.source.get()));
    return failed.empty() ? 0 : 1;
  }, Others::internal);
}

}  // namespace

void add_plan_command(CLI::App& app, ExitCode& code) {
  auto [cmd, args] = add_command(app, code, run_plan);
  add_spec_file(*cmd, args->file);
  cmd->add_option("--spec", args->spec, "The spec to plan (default: every spec in the file)");
  cmd->add_option("--format", args->format, "Output format")->check(CLI::IsMember({"text", "dot", "json"}));
  cmd->add_option("--bound", args->bound,
                  "`under`: plan disjunctions that are not exactly decomposable as the sound under-approximation "
                  "max(V1, V2), marked as a bound")
      ->check(CLI::IsMember({"under"}));
  add_planner_limits(*cmd, args->max_memory_tasks, args->clock_samples);
  cmd->add_option("--emit", args->emit, "What to print: the plan, or the lowered plan (text only)")
      ->check(CLI::IsMember({"plan", "lowered"}));
}

}  // namespace hjc::cli
