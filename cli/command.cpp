// What the commands share (command.hpp): the mapping of exceptions to
// messages and exit codes, the checked model, Ctrl-C, the common options.
#include "cli/command.hpp"

#include "compiler/build/build_model.hpp"
#include "grammar/source.hpp"
#include "runtime/problem.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <csignal>

namespace hjc::cli {

int fail(const char* command, const std::string& message, int code) {
  fmt::print(stderr, "hjc {}: error: {}\n", command, message);
  return code;
}

int run_guarded(const char* command, const std::function<int()>& work, Others others, const OwnRule& own) {
  try {
    return work();
  } catch (const std::exception& e) {
    if (own)
      if (const auto code = own(e)) return *code;
    if (dynamic_cast<const UsageError*>(&e)) return fail(command, e.what(), 2);
    if (const auto* d = dynamic_cast<const DiagnosticError*>(&e)) {
      fmt::print(stderr, "{}", d->render());
      return 1;
    }
    if (others == Others::error || dynamic_cast<const InputError*>(&e)) return fail(command, e.what());
    throw;
  }
}

namespace detail {

void rethrow_as_usage() {
  try {
    throw;
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }
}

void rethrow_as_input(const std::string& context) {
  try {
    throw;
  } catch (const std::exception& e) {
    throw InputError(context.empty() ? std::string(e.what()) : context + ": " + e.what());
  }
}

}  // namespace detail

Model checked_model(const ParseResult& parsed) {
  if (!parsed.ok()) throw DiagnosticError(parsed.diagnostics, parsed.source);
  try {
    return build_model(*parsed.file);  // validate() and the builder's own checks
  } catch (const DiagnosticError& e) {
    throw DiagnosticError(e.diagnostics(), parsed.source);
  }
}

namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void on_sigint(int) {
  g_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C kills at once
}

}  // namespace

SigintFlag::SigintFlag() {
  g_interrupted.store(false);
  previous_ = std::signal(SIGINT, on_sigint);
}

SigintFlag::~SigintFlag() { std::signal(SIGINT, previous_); }

bool SigintFlag::interrupted() { return g_interrupted.load(); }

void add_value_file(CLI::App& cmd, std::string& file) {
  cmd.add_option("file", file, "Value-function file written by `hjc compile`")->required();
}

void add_spec_file(CLI::App& cmd, std::string& file, const char* name) {
  cmd.add_option(name, file, "Spec file")->required();
}

void add_spec_choice(CLI::App& cmd, std::string& spec) {
  cmd.add_option("--spec", spec, "Which spec of the file (needed when it has several)");
}

CLI::Option* add_repeated(CLI::App& cmd, const char* name, std::vector<std::string>& values,
                          const std::string& description) {
  return cmd.add_option(name, values, description)->allow_extra_args(false);
}

void add_value_time(CLI::App& cmd, double& time) {
  cmd.add_option("--time", time, "Time t of V(x, t) (default 0; between stored snapshots: linear in t)");
}

void add_planner_limits(CLI::App& cmd, std::size_t& max_memory_tasks, std::size_t& clock_samples) {
  cmd.add_option("--max-memory-tasks", max_memory_tasks,
                 "The most reach tasks a conjunction may have (its memory solves 2^k value functions)")
      ->check(CLI::Range(1, 16));
  cmd.add_option("--clock-samples", clock_samples,
                 "Hand-over times sampled per nested-target window where an outer G still runs at the hand-over "
                 "(the value is from below by the change of what remains of the G over one step; docs/exactness.md)")
      ->check(CLI::Range(1, 4096));
}

std::vector<std::string> scheme_choices(bool best_first) {
  std::vector<std::string> names;
  for (const auto& [name, scheme] : rt::scheme_names()) names.emplace_back(name);
  if (best_first) std::reverse(names.begin(), names.end());
  return names;
}

}  // namespace hjc::cli
