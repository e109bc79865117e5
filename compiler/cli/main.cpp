// `hjc`: the command-line driver. A thin client of the library: every
// subcommand is a cmd_<name>.cpp that calls the public API.

#include "compiler/cli/command.hpp"
#include "compiler/version.hpp"

#include <fmt/core.h>

#include <exception>

int main(int argc, char** argv) {
  CLI::App app{"hjc: compile timed STL specifications into Hamilton-Jacobi reachability value functions"};
  app.name("hjc");
  app.set_version_flag("--version", fmt::format("hjc {} (commit {})", hjc::version_string(), hjc::version_commit()));
  app.require_subcommand(1);

  hjc::cli::ExitCode code;
  hjc::cli::add_bench_command(app, code);
  hjc::cli::add_certify_command(app, code);
  hjc::cli::add_check_command(app, code);
  hjc::cli::add_compile_command(app, code);
  hjc::cli::add_eval_command(app, code);
  hjc::cli::add_monitor_command(app, code);
  hjc::cli::add_plan_command(app, code);
#ifdef HJC_WITH_PLOT
  hjc::cli::add_plot_command(app, code);
#endif
  hjc::cli::add_simulate_command(app, code);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;  // usage error
  } catch (const std::exception& e) {
    fmt::print(stderr, "hjc: internal error: {}\n", e.what());
    return 3;
  }
  return code.value;
}
