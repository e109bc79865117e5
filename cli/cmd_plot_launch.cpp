// `hjc plot` as `hjc` runs it: the command is listed, with its options, but
// drawn by the hjc-plot program beside `hjc` (cli/plot_main.cpp), which
// links PLplot. So the other commands do not load PLplot and its libraries
// (freetype, qhull, libpng and seven more: 0.7 MiB of every process, and
// their start-up): main() hands a `plot` command line over before anything
// else (run_plot_program), and this registration is what `hjc --help` and
// the suggestions for a mistyped command see.
#include "cli/command.hpp"
#include "cli/plot_args.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include <unistd.h>

namespace hjc::cli {

namespace {

char** g_argv = nullptr;  // main()'s command line, handed over as it is

int hand_over(const PlotArgs&) { return run_plot_program(g_argv); }

}  // namespace

int run_plot_program(char** argv) {
  std::error_code ec;
  std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) self = argv[0];
  const std::filesystem::path program = self.parent_path() / "hjc-plot";
  ::execv(program.c_str(), argv);  // returns only when it could not run it
  const int err = errno;
  return fail("plot", fmt::format("cannot run {}: {}; `hjc plot` is that program, built and installed beside hjc "
                                  "where PLplot is found (libplplot-dev)",
                                  program.string(), std::strerror(err)));
}

void add_plot_command(CLI::App& app, ExitCode& code, char** argv) {
  g_argv = argv;
  auto [cmd, args] = add_value_command(app, code, hand_over);
  add_plot_options(*cmd, *args);
}

}  // namespace hjc::cli
