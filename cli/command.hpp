#pragma once
// One `hjc` subcommand. Each command lives in its own file (cmd_<name>.cpp)
// and registers itself with the CLI11 app; the callback returns the process
// exit code: 0 success, 1 diagnostics (bad input), 2 usage error, 130
// interrupted. What the commands share is here: the one mapping from the
// exceptions a command's work throws to its messages and exit codes
// (run_guarded), the spec file read into its model with its diagnostics,
// Ctrl-C, and the options several commands register with the same words.

#include "compiler/model/model.hpp"
#include "grammar/parse.hpp"

#include <CLI/CLI.hpp>

#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace hjc::cli {

/// The exit code a subcommand callback stores for main() to return.
struct ExitCode {
  int value = 0;
};

/// Registration functions, one per subcommand file. Each adds a subcommand to
/// `app` whose callback writes its exit code to `code`.
void add_bench_command(CLI::App& app, ExitCode& code);
void add_certify_command(CLI::App& app, ExitCode& code);
void add_check_command(CLI::App& app, ExitCode& code);
void add_compile_command(CLI::App& app, ExitCode& code);
void add_eval_command(CLI::App& app, ExitCode& code);
void add_export_command(CLI::App& app, ExitCode& code);
void add_monitor_command(CLI::App& app, ExitCode& code);
void add_plan_command(CLI::App& app, ExitCode& code);
void add_plot_command(CLI::App& app, ExitCode& code);  // hjc-plot's: it draws (cmd_plot.cpp)
/// hjc's `plot`: listed, and handed to hjc-plot with the command line `argv` (cmd_plot_launch.cpp).
void add_plot_command(CLI::App& app, ExitCode& code, char** argv);
/// Replaces this process with hjc-plot, the program beside this one, on
/// `argv` (`hjc plot ...` as typed); returns only when it cannot be run
/// (the message printed, exit 1).
int run_plot_program(char** argv);

/// What both programs (`hjc`, hjc-plot) set up before their command line is
/// read: the allocator, HDF5's exit, SIGXFSZ, the temporary files' signal
/// handlers (cli/process.cpp).
void set_up_process();
/// Parses the command line and runs the command; main()'s exit code
/// (usage errors, --help, --version and internal errors worded alike).
int parse_and_run(CLI::App& app, ExitCode& code, int argc, char** argv);
void add_simulate_command(CLI::App& app, ExitCode& code);

/// Adds the subcommand Args::name (its help line: Args::description): its
/// callback runs `run` on the parsed arguments and stores the exit code in
/// `code`. Returns the subcommand, to add the options to, and the arguments
/// they are parsed into.
template <class Args>
std::pair<CLI::App*, std::shared_ptr<Args>> add_command(CLI::App& app, ExitCode& code, int (*run)(const Args&)) {
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(Args::name, Args::description);
  cmd->callback([args, &code, run] { code.value = run(*args); });
  return {cmd, args};
}

/// The positional `file`: "Value-function file written by `hjc compile`" (required).
void add_value_file(CLI::App& cmd, std::string& file);

/// add_command for a command that reads a value-function file: with the
/// positional `file` (Args::file) first.
template <class Args>
std::pair<CLI::App*, std::shared_ptr<Args>> add_value_command(CLI::App& app, ExitCode& code, int (*run)(const Args&)) {
  auto added = add_command(app, code, run);
  add_value_file(*added.first, added.second->file);
  return added;
}

// --- failures -------------------------------------------------------------

/// A value on the command line that CLI11 does not check, wrong (a number
/// that does not parse, a count out of range): exit 2.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A failure of the user's input, already worded, where the command leaves
/// other exceptions to main() (Others::internal): exit 1.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What run_guarded does with an exception no earlier row of its table maps.
enum class Others {
  error,     ///< "hjc CMD: error: WHAT", exit 1: every failure of the work is the input's
  internal,  ///< on to main(): "hjc: internal error: WHAT", exit 3 (a bug in hjc)
};

/// A command's own rule for what its work throws, asked first: the exit code
/// once it has printed its message, or nullopt to leave the exception to the
/// common rows.
using OwnRule = std::function<std::optional<int>(const std::exception&)>;

/// Prints "hjc CMD: error: MESSAGE" to stderr; returns `code`.
int fail(const char* command, const std::string& message, int code = 1);

/// What main() says of a command line CLI11 refused (not --help / --version):
/// "hjc CMD: error: WHAT" like every other error; an option the command does
/// not have is named with the closest one it has ("unknown option --node;
/// did you mean --nodes?"), a mistyped command with the closest command.
/// Returns 2 (a usage error).
int usage_failed(const CLI::App& app, const CLI::ParseError& e, int argc, const char* const* argv);

/// Runs a command's work, which returns the exit code, and maps what it
/// throws to a message on stderr and an exit code, in this order:
///
/// | thrown                       | message                                    | exit |
/// |------------------------------|--------------------------------------------|------|
/// | what `own` answers for       | its own                                    | its  |
/// | UsageError                   | hjc CMD: error: WHAT                       | 2    |
/// | DiagnosticError              | the diagnostics, rendered against the text | 1    |
/// | InputError                   | hjc CMD: error: WHAT                       | 1    |
/// | any other std::exception     | hjc CMD: error: WHAT (Others::error)       | 1    |
/// |                              | or on to main() (Others::internal)         | 3    |
///
/// The one place a command's exceptions become messages; `command` is its
/// name ("compile").
int run_guarded(const char* command, const std::function<int()>& work, Others others = Others::error,
                const OwnRule& own = {});

namespace detail {
[[noreturn]] void rethrow_as_usage();
[[noreturn]] void rethrow_as_input(const std::string& context);
}  // namespace detail

/// Runs `check` and returns what it returns; an `E` it throws is a
/// UsageError with the same message (exit 2).
template <class E = std::exception, class F>
decltype(auto) as_usage(F&& check) {
  try {
    return std::forward<F>(check)();
  } catch (const E&) {
    detail::rethrow_as_usage();
  }
}

/// Runs `step` and returns what it returns; an `E` it throws is an
/// InputError (exit 1) worded "CONTEXT: WHAT" (WHAT alone when `context` is
/// empty). Other exceptions go on as they are.
template <class E = std::exception, class F>
decltype(auto) as_input(F&& step, const std::string& context = {}) {
  try {
    return std::forward<F>(step)();
  } catch (const E&) {
    detail::rethrow_as_input(context);
  }
}

// --- the spec file --------------------------------------------------------

/// The model of a parsed spec file. Its errors, the parser's (warnings
/// included) or the model builder's, are thrown as a DiagnosticError that
/// renders against the file's text (run_guarded prints them, exit 1).
Model checked_model(const ParseResult& parsed);

// --- Ctrl-C ---------------------------------------------------------------

/// Ctrl-C while it lives: the first sets a flag that the work asks between
/// steps (interrupted()), a second kills at once (the default handler).
/// Made: the flag is cleared and the handler installed; gone: the previous
/// handler is back (the flag keeps its value).
/// For the whole run: SIGINT, SIGTERM and SIGHUP remove the temporary file
/// being written (a value file, a picture, a trace: rt::remove_pending_files)
/// and then end the process as the signal would. A SigintFlag, while it
/// lives, stops the work between steps instead.
void remove_temporaries_on_signals();

class SigintFlag {
 public:
  SigintFlag();
  ~SigintFlag();
  SigintFlag(const SigintFlag&) = delete;
  SigintFlag& operator=(const SigintFlag&) = delete;
  /// True once Ctrl-C (SIGINT), SIGTERM or SIGHUP came while a SigintFlag
  /// lived (until the next is made). The signal also removes the temporary
  /// file being written (rt::remove_pending_files).
  static bool interrupted();

 private:
  void (*previous_[3])(int);
};

// --- options registered by several commands with the same words ----------

/// Refuses an empty path (`-o ""` would otherwise mean the default).
CLI::Validator non_empty_path();

/// --threads N: a count of threads, 0 (the default) or 1 to rt::kMaxThreads.
CLI::Validator thread_count();

/// The positional spec file (`name`: "file", "spec_file"; required).
void add_spec_file(CLI::App& cmd, std::string& file, const char* name = "file");
/// --spec NAME: "Which spec of the file (needed when it has several)".
void add_spec_choice(CLI::App& cmd, std::string& spec);
/// An option given once per value (`--at px=1 --at px=2`): the words after
/// it are not more values.
CLI::Option* add_repeated(CLI::App& cmd, const char* name, std::vector<std::string>& values,
                          const std::string& description);
/// --time T of V(x, t).
void add_value_time(CLI::App& cmd, double& time);
/// --max-memory-tasks K and --clock-samples N, the planner's limits.
void add_planner_limits(CLI::App& cmd, std::size_t& max_memory_tasks, std::size_t& clock_samples);
/// The scheme names for --scheme, lowest order first (`best_first`: the reverse).
std::vector<std::string> scheme_choices(bool best_first = false);

}  // namespace hjc::cli
