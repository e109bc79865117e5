// What the commands share (command.hpp): the mapping of exceptions to
// messages and exit codes, the checked model, Ctrl-C, the common options.
#include "cli/command.hpp"

#include "runtime/io/pending_files.hpp"

#include "compiler/build/build_model.hpp"
#include "grammar/suggest.hpp"
#include "grammar/source.hpp"
#include "runtime/parallel.hpp"
#include "runtime/problem.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <csignal>
#include <iterator>
#include <limits>

namespace hjc::cli {

int fail(const char* command, const std::string& message, int code) {
  fmt::print(stderr, "hjc {}: error: {}\n", command, message);
  return code;
}

namespace {

/// `--name` or `-n` as written (`--name=value`: the name alone).
std::string option_word(const std::string& arg) {
  const auto eq = arg.find('=');
  return arg.rfind("--", 0) == 0 ? arg.substr(0, eq) : arg.substr(0, std::min<std::size_t>(2, arg.size()));
}

bool looks_like_option(const std::string& arg) {
  return arg.size() > 1 && arg[0] == '-' && arg != "--" &&
         std::isdigit(static_cast<unsigned char>(arg[1])) == 0 && arg[1] != '.';  // not a negative number
}

/// "unknown option --node; did you mean --nodes?" for the first option of
/// argv that `cmd` does not have, or "".
std::string unknown_option(const CLI::App& cmd, const std::vector<std::string>& args) {
  std::vector<std::string> names;
  for (const CLI::Option* o : cmd.get_options()) {
    for (const auto& l : o->get_lnames()) names.push_back("--" + l);
    for (const auto& sn : o->get_snames()) names.push_back("-" + sn);
  }
  for (const auto& arg : args) {
    if (arg == "--") break;
    if (!looks_like_option(arg)) continue;
    const std::string word = option_word(arg);
    if (std::find(names.begin(), names.end(), word) != names.end()) continue;
    // compared without their dashes, so that "--node" is one edit from "--nodes"
    std::vector<std::string> bare;
    for (const auto& n : names) bare.push_back(n.substr(n.find_first_not_of('-')));
    const std::vector<std::string_view> candidates(bare.begin(), bare.end());
    const std::string best = closest(word.substr(std::min(word.find_first_not_of('-'), word.size())), candidates);
    if (best.empty())
      return fmt::format("unknown option {} (`hjc {} --help` lists the options)", word, cmd.get_name());
    const auto it = std::find(bare.begin(), bare.end(), best);
    return fmt::format("unknown option {}; did you mean {}?", word, names[static_cast<std::size_t>(it - bare.begin())]);
  }
  return {};
}

}  // namespace

int usage_failed(const CLI::App& app, const CLI::ParseError& e, int argc, const char* const* argv) {
  std::vector<std::string> args(argv + std::min(argc, 1), argv + argc);
  const auto commands = app.get_subcommands([](const CLI::App*) { return true; });
  const CLI::App* cmd = nullptr;
  std::size_t at = 0;
  for (; at < args.size() && !cmd; ++at)
    for (const CLI::App* c : commands)
      if (c->get_name() == args[at]) cmd = c;
  if (!cmd) {  // no command: perhaps a mistyped one
    std::vector<std::string_view> names;
    for (const CLI::App* c : commands) names.push_back(c->get_name());
    for (const auto& arg : args) {
      if (looks_like_option(arg)) continue;
      const std::string best = closest(arg, names);
      if (!best.empty()) {
        fmt::print(stderr, "hjc: error: unknown command '{}'; did you mean '{}'?\n", arg, best);
        return 2;
      }
      break;
    }
    fmt::print(stderr, "hjc: error: {}\n", e.what());
    return 2;
  }
  const std::string name = cmd->get_name();
  std::string message = e.what();
  if (dynamic_cast<const CLI::ExtrasError*>(&e))
    if (std::string unknown = unknown_option(*cmd, {args.begin() + static_cast<std::ptrdiff_t>(at), args.end()});
        !unknown.empty())
      message = std::move(unknown);
  return fail(name.c_str(), message, 2);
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

// Ctrl-C, and what `timeout`, batch schedulers and mpirun (ending a job)
// send: the file being written goes at once (its writer may never get to
// remove it: mpirun follows with SIGKILL), then the command stops between
// steps. A second signal kills at once.
constexpr int kStopSignals[] = {SIGINT, SIGTERM, SIGHUP};

extern "C" void on_stop_signal(int sig) {
  hjc::rt::remove_pending_files();
  g_interrupted.store(true);
  std::signal(sig, SIG_DFL);
}

extern "C" void on_fatal_signal(int sig) {
  hjc::rt::remove_pending_files();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

void remove_temporaries_on_signals() {
  for (int sig : kStopSignals) std::signal(sig, on_fatal_signal);
}

SigintFlag::SigintFlag() {
  g_interrupted.store(false);
  for (std::size_t i = 0; i < std::size(kStopSignals); ++i) previous_[i] = std::signal(kStopSignals[i], on_stop_signal);
}

SigintFlag::~SigintFlag() {
  for (std::size_t i = 0; i < std::size(kStopSignals); ++i) std::signal(kStopSignals[i], previous_[i]);
}

bool SigintFlag::interrupted() { return g_interrupted.load(); }

CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& path) { return path.empty() ? std::string("an empty path names no file") : std::string(); },
      "PATH");
}

CLI::Validator thread_count() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        long long n = 0;
        const char* end = text.data() + text.size();
        auto [at, ec] = std::from_chars(text.data(), end, n);
        const bool huge = ec == std::errc::result_out_of_range && at == end && !text.starts_with('-');
        if (!huge && (ec != std::errc() || at != end || n < 0))
          return fmt::format("'{}' is not a thread count (1 or more; 0: the default)", text);
        if (!huge && n == 0) return {};
        std::string why = rt::thread_count_problem(huge ? std::numeric_limits<long long>::max() : n, "");
        if (huge && !why.empty()) why.replace(0, why.find(' '), text);  // the number as written
        return why;  // CLI11 names the option
      },
      "N");
}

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
