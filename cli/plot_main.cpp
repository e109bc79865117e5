// hjc-plot: `hjc plot`, the one command that links PLplot, as its own
// program. `hjc` hands a `plot` command line over to it unchanged
// (cli/cmd_plot_launch.cpp), so its messages, exit codes and help are
// those of `hjc plot`.

#include "cli/command.hpp"

int main(int argc, char** argv) {
  hjc::cli::set_up_process();
  CLI::App app{"hjc: compile timed STL specifications into Hamilton-Jacobi reachability value functions"};
  app.name("hjc");
  app.require_subcommand(1);
  hjc::cli::ExitCode code;
  hjc::cli::add_plot_command(app, code);
  return hjc::cli::parse_and_run(app, code, argc, argv);
}
