// `hjc`: the command-line driver. A thin client of the library: every
// subcommand is a cmd_<name>.cpp that calls the public API. `hjc plot` is
// drawn by the hjc-plot program beside it (cli/cmd_plot_launch.cpp).

#include "cli/command.hpp"
#include "cli/launch.hpp"
#include "compiler/version.hpp"

#include <fmt/core.h>

#include <string_view>

int main(int argc, char** argv) {
#ifdef HJC_WITH_PLOT
  // before MPI or anything else starts: the process becomes hjc-plot
  if (argc >= 2 && std::string_view(argv[1]) == "plot") return hjc::cli::run_plot_program(argv);
#endif
  hjc::cli::set_up_process();
  hjc::cli::launch(&argc, &argv);  // a rank of mpirun, or one process
  CLI::App app{"hjc: compile timed STL specifications into Hamilton-Jacobi reachability value functions"};
  app.name("hjc");
  app.set_version_flag("--version", fmt::format("hjc {} (commit {})\n{}", hjc::version_string(), hjc::version_commit(),
                                             hjc::cli::mpi_description()));
  app.require_subcommand(1);

  hjc::cli::ExitCode code;
  hjc::cli::add_bench_command(app, code);
  hjc::cli::add_certify_command(app, code);
  hjc::cli::add_check_command(app, code);
  hjc::cli::add_compile_command(app, code);
  hjc::cli::add_eval_command(app, code);
  hjc::cli::add_export_command(app, code);
  hjc::cli::add_monitor_command(app, code);
  hjc::cli::add_plan_command(app, code);
#ifdef HJC_WITH_PLOT
  hjc::cli::add_plot_command(app, code, argv);
#endif
  hjc::cli::add_simulate_command(app, code);
  return hjc::cli::parse_and_run(app, code, argc, argv);
}
