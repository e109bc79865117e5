// `hjc plan FILE [--spec NAME] [--format text|dot|json] [--bound under]
// [--emit plan|lowered]`: parse, check and plan; print the stages in solve
// order (backward in time), each with its slice, r / q / l, the rule and the
// paper result it rests on, and the answer. `--emit lowered` prints the
// lowered plan instead (lower.hpp: the runtime source of every tube, on the
// grid of the spec's `solve` block). Exit 0 planned, 1 diagnostics (syntax,
// check, or "not exactly decomposable"), 2 usage.
#include "compiler/api.hpp"
#include "compiler/build/build_model.hpp"
#include "cli/command.hpp"
#include "compiler/lower/lower.hpp"
#include "compiler/plan/planner.hpp"
#include "grammar/parse.hpp"

#include <fmt/core.h>

#include <memory>
#include <string>

namespace hjc::cli {

void add_plan_command(CLI::App& app, ExitCode& code) {
  auto* cmd = app.add_subcommand("plan", "Plan a spec: the chain of GRA stages its value is computed with");
  struct Args {
    std::string file, spec, format = "text", bound, emit = "plan";
    std::size_t max_memory_tasks = PlanOptions{}.max_memory_tasks;
    std::size_t clock_samples = PlanOptions{}.clock_samples;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("file", args->file, "Spec file")->required();
  cmd->add_option("--spec", args->spec, "The spec to plan (default: every spec in the file)");
  cmd->add_option("--format", args->format, "Output format")->check(CLI::IsMember({"text", "dot", "json"}));
  cmd->add_option("--bound", args->bound,
                  "`under`: plan disjunctions that are not exactly decomposable as the sound under-approximation "
                  "max(V1, V2), marked as a bound")
      ->check(CLI::IsMember({"under"}));
  cmd->add_option("--max-memory-tasks", args->max_memory_tasks,
                  "The most reach tasks a conjunction may have (its memory solves 2^k value functions)")
      ->check(CLI::Range(1, 16));
  cmd->add_option("--clock-samples", args->clock_samples,
                  "Hand-over times sampled per nested-target window where an outer G still runs at the hand-over "
                  "(the value is from below by the change of what remains of the G over one step; docs/exactness.md)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--emit", args->emit, "What to print: the plan, or the lowered plan (text only)")
      ->check(CLI::IsMember({"plan", "lowered"}));
  cmd->callback([args, &code] {
    if (args->emit == "lowered" && args->format != "text") {
      fmt::print(stderr, "error: --emit lowered has a text form only (drop --format {})\n", args->format);
      code.value = 2;
      return;
    }
    auto parsed = parse_file(args->file);
    if (!parsed.ok()) {
      fmt::print(stderr, "{}", render(parsed.diagnostics, parsed.source.get()));
      code.value = 1;
      return;
    }
    try {
      Model model = build_model(*parsed.file);
      PlanOptions options;
      options.bound_under = args->bound == "under";
      options.max_memory_tasks = args->max_memory_tasks;
      options.clock_samples = args->clock_samples;
      std::vector<std::string> names;
      if (!args->spec.empty())
        names.push_back(args->spec);
      else
        for (auto& s : model.specs) names.push_back(s.name);
      // every spec is planned; the ones that fail report their diagnostics
      nlohmann::json all = nlohmann::json::array();
      std::vector<Diagnostic> failed;
      std::size_t printed = 0;
      for (const auto& name : names) {
        try {
          Plan p = plan(model, name, options);
          std::vector<Diagnostic> warnings = p.warnings;
          if (auto w = memory_warning(model, p)) warnings.push_back(*w);
          fmt::print(stderr, "{}", render(warnings, parsed.source.get()));
          if (args->emit == "lowered") {
            const ResolvedSettings settings = resolve_settings(model, name, SolveOptions{});
            fmt::print("{}{}", printed ? "\n" : "", to_text(lower(model, p, {settings.axes, settings.output_times, settings.output_every})));
          } else if (args->format == "json")
            all.push_back(to_json(p));
          else if (args->format == "dot")
            fmt::print("{}", to_dot(p));
          else
            fmt::print("{}{}", printed ? "\n" : "", to_text(p));
          ++printed;
        } catch (const DiagnosticError& e) {
          failed.insert(failed.end(), e.diagnostics().begin(), e.diagnostics().end());
        }
      }
      if (args->format == "json" && printed) fmt::print("{}\n", (all.size() == 1 ? all[0] : all).dump(2));
      if (!failed.empty()) fmt::print(stderr, "{}", render(failed, parsed.source.get()));
      code.value = failed.empty() ? 0 : 1;
    } catch (const DiagnosticError& e) {
      fmt::print(stderr, "{}", render(e.diagnostics(), parsed.source.get()));
      code.value = 1;
    }
  });
}

}  // namespace hjc::cli
