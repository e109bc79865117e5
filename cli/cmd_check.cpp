// `hjc check FILE... [--emit ast]`: parse and validate spec files.
//
// Runs parse() and build_model() (validate() and the typed model: affine
// dynamics, shapes, time breakpoints). Exit 0 with one summary line per file when
// every file is clean (warnings
// are printed but do not fail), 1 when any file has errors (all of them are
// printed, rendered with file:line:col, the line and a caret), 2 for usage
// errors (CLI11). `--emit ast` prints the syntax tree of each file that
// parses (what the golden tests compare).
#include "compiler/api.hpp"
#include "compiler/build/build_model.hpp"
#include "cli/command.hpp"
#include "grammar/parse.hpp"
#include "grammar/printer.hpp"

#include <fmt/core.h>

#include <cstdio>
#include <memory>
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

/// A warning for every spec whose plan would need more memory than this
/// machine has (specs that do not plan are `hjc plan`'s business).
std::vector<Diagnostic> memory_warnings(const Model& model) {
  std::vector<Diagnostic> out;
  for (const auto& spec : model.specs) {
    try {
      if (auto w = memory_warning(model, plan(model, spec.name))) out.push_back(*w);
    } catch (const DiagnosticError&) {
    }
  }
  return out;
}

/// Checks one file; prints its diagnostics to stderr and its summary (or AST)
/// to stdout. Returns true when it has no errors.
bool check_one(const std::string& path, bool emit_ast) {
  ParseResult parsed = parse_file(path);
  std::fputs(render(parsed.diagnostics, parsed.source.get()).c_str(), stderr);
  if (!parsed.ok()) return false;
  if (emit_ast) std::fputs(ast::dump(*parsed.file).c_str(), stdout);
  try {
    const Model model = build_model(*parsed.file);  // validate() and the builder's own checks
    std::vector<Diagnostic> warnings = model.warnings;
    for (auto& w : memory_warnings(model)) warnings.push_back(std::move(w));
    std::fputs(render(warnings, parsed.source.get()).c_str(), stderr);
  } catch (const DiagnosticError& e) {
    std::fputs(render(e.diagnostics(), parsed.source.get()).c_str(), stderr);
    return false;
  }
  if (!emit_ast) fmt::print("{}\n", summary(path, *parsed.file));
  return true;
}

}  // namespace

void add_check_command(CLI::App& app, ExitCode& code) {
  auto* cmd = app.add_subcommand("check", "Parse and check spec files; print a summary per file");
  auto files = std::make_shared<std::vector<std::string>>();
  auto emit = std::make_shared<std::string>();
  cmd->add_option("files", *files, "Spec files")->required();
  cmd->add_option("--emit", *emit, "Print an intermediate form instead of the summary: ast")
      ->check(CLI::IsMember({"ast"}));
  cmd->callback([files, emit, &code] {
    bool ok = true;
    for (const auto& path : *files) {
      try {
        ok = check_one(path, *emit == "ast") && ok;
      } catch (const std::exception& e) {  // a bug in hjc, not in the spec: say so, do not crash
        fmt::print(stderr, "{}: internal error: {}\n", path, e.what());
        ok = false;
      }
    }
    std::fflush(stdout);
    code.value = ok ? 0 : 1;
  });
}

}  // namespace hjc::cli
