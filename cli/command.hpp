#pragma once
// One `hjc` subcommand. Each command lives in its own file (cmd_<name>.cpp)
// and registers itself with the CLI11 app; the callback returns the process
// exit code: 0 success, 1 diagnostics (bad input), 2 usage error.

#include <CLI/CLI.hpp>

#include <functional>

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
void add_monitor_command(CLI::App& app, ExitCode& code);
void add_plan_command(CLI::App& app, ExitCode& code);
void add_plot_command(CLI::App& app, ExitCode& code);
void add_simulate_command(CLI::App& app, ExitCode& code);

}  // namespace hjc::cli
