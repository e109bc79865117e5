// `hjc check FILE... [--emit ast]`: parse and validate spec files.
//
// Runs parse() and build_model() (validate() and the typed model: affine
// dynamics, shapes, time breakpoints), and plans every spec for what its
// solve would meet (lower/preflight.hpp). Exit 0 with one summary line per
// file when every file is clean, then one line per spec that plans: its time
// steps and solving time (warnings are printed but do not fail; a solve of
// more steps than one may take is an error), 1 when any file has errors (all of them are
// printed, rendered with file:line:col, the line and a caret), 2 for usage
// errors (CLI11). `--emit ast` prints the syntax tree of each file that
// parses (what the golden tests compare).
#include "compiler/solve.hpp"
#include "compiler/lower/memory_budget.hpp"
#include "compiler/lower/preflight.hpp"
#include "cli/command.hpp"
#include "grammar/parse.hpp"
#include "grammar/printer.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hjc::cli {

namespace {

std::string plural(std::size_t n, const char* word) {
  return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s");
}

template <typename T>
std::string names(const std::vector<T>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item.name;
  return out;
}

/// `file: system NAME, N-D (x, y), K predicates, M specs (a, b)`
std::string summary(const std::string& path, const ast::SpecFile& file) {
  std::string out = path + ": ";
  if (file.system) {
    const auto& sys = *file.system;
    out += fmt::format("system {}, {}-D ({})", sys.name, sys.states.size(), names(sys.states));
  } else {
    out += "no system";
  }
  out += ", " + plural(file.preds.size(), "predicate");
  out += ", " + plural(file.specs.size(), "spec");
  if (!file.specs.empty()) out += " (" + names(file.specs) + ")";
  return out;
}

/// What a solve of each spec would meet, with the spec's own settings: a
/// warning when its plan needs more memory than this machine has or an axis
/// has fewer nodes than the scheme's stencil reads, an error when it takes
/// more time steps than a solve may, else one line with the step count and
/// the time (specs that do not plan are `hjc plan`'s business).
struct SolveNotes {
  std::vector<Diagnostic> warnings, errors;
  std::vector<std::string> lines;  // "  spec: at least N time steps ..."
};

SolveNotes solve_notes(const Model& model) {
  SolveNotes out;
  for (const auto& spec : model.specs) {
    try {
      const Plan p = plan(model, spec.name);
      if (auto w = memory_warning(model, p)) out.warnings.push_back(*w);
      const ResolvedSettings settings = resolve_settings(model, spec.name, SolveOptions{});
      for (auto& w : stencil_warnings(model, settings))
        if (std::none_of(out.warnings.begin(), out.warnings.end(), [&](const Diagnostic& d) {
              return d.message == w.message && d.span.begin == w.span.begin;
            }))
          out.warnings.push_back(std::move(w));
      if (auto refused = step_refusal(model, p, settings))
        out.errors.push_back(std::move(*refused));
      else
        out.lines.push_back(fmt::format("  {}: {}", spec.name, describe(estimate_steps(model, p, settings))));
    } catch (const DiagnosticError&) {
    }
  }
  return out;
}

/// Checks one file; prints its diagnostics to stderr and its summary (or AST)
/// to stdout. Returns 0 when it has no errors, 1 otherwise; an exception
/// other than the file's diagnostics is a bug in hjc, not in the spec: it is
/// said so ("FILE: internal error: WHAT"), and the other files are checked.
int check_one(const std::string& path, bool emit_ast) {
  const OwnRule internal_error = [&path](const std::exception& e) -> std::optional<int> {
    if (dynamic_cast<const DiagnosticError*>(&e)) return std::nullopt;
    fmt::print(stderr, "{}: internal error: {}\n", path, e.what());
    return 1;
  };
  return run_guarded("check", [&] {
    ParseResult parsed = parse_file(path);
    std::fputs(render(parsed.diagnostics, parsed.source.get()).c_str(), stderr);
    if (!parsed.ok()) return 1;
    if (emit_ast) std::fputs(ast::dump(*parsed.file).c_str(), stdout);
    const Model model = checked_model(parsed);
    std::vector<Diagnostic> warnings = model.warnings;
    SolveNotes notes = solve_notes(model);
    for (auto& w : notes.warnings) warnings.push_back(std::move(w));
    std::fputs(render(warnings, parsed.source.get()).c_str(), stderr);
    if (!notes.errors.empty()) throw DiagnosticError(std::move(notes.errors), parsed.source);
    if (!emit_ast) fmt::print("{}\n", summary(path, *parsed.file));
    if (!emit_ast)
      for (const auto& line : notes.lines) fmt::print("{}\n", line);
    return 0;
  }, Others::error, internal_error);
}

struct CheckArgs {
  std::vector<std::string> files;
  std::string emit;
  static constexpr const char* name = "check";
  static constexpr const char* description = "Parse and check spec files; print a summary per file";
};

int run_check(const CheckArgs& args) {
  bool ok = true;
  for (const auto& path : args.files) ok = check_one(path, args.emit == "ast") == 0 && ok;
  std::fflush(stdout);
  return ok ? 0 : 1;
}

}  // namespace

void add_check_command(CLI::App& app, ExitCode& code) {
  auto [cmd, args] = add_command(app, code, run_check);
  cmd->add_option("files", args->files, "Spec files")->required();
  cmd->add_option("--emit", args->emit, "Print an intermediate form instead of the summary: ast")
      ->check(CLI::IsMember({"ast"}));
}

}  // namespace hjc::cli
