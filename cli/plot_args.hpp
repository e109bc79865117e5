#pragma once
// `hjc plot`'s arguments and options, shared by `hjc` (which lists the
// command, then hands it to the hjc-plot program: cli/cmd_plot_launch.cpp)
// and hjc-plot (which draws: cli/cmd_plot.cpp).

#include "cli/command.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hjc::cli {

struct PlotArgs {
  std::string file;
  std::vector<std::string> slice;
  double time = 0.0;
  std::vector<std::string> traces;
  std::string overlay;
  std::optional<std::string> memory;  // --memory a,b
  std::string size = "800x640";
  std::string output;
  bool force = false;
  static constexpr const char* name = "plot";
  static constexpr const char* description =
      "Draw a compiled value function (.h5): a 2-D slice or a 1-D line, as PNG/SVG/PDF";
};

/// The options of `hjc plot` on its subcommand.
inline void add_plot_options(CLI::App& sub, PlotArgs& a) {
  CLI::App* cmd = &sub;
  PlotArgs* args = &a;
  add_repeated(*cmd, "--slice", args->slice,
               "Fix the other axes: name=value, comma-separated (th=0.5); the two (or one) left free are drawn");
  add_value_time(*cmd, args->time);
  add_repeated(*cmd, "--trace", args->traces, "A trace CSV to draw on top (repeatable)");
  cmd->add_option("--memory", args->memory,
                  "For a conjunction of reach tasks: draw V of the memory state where these tasks (comma-separated, "
                  "as `hjc plan` lists them) are achieved; default: the spec's value");
  cmd->add_option("--overlay", args->overlay, "Another .h5 on the same axes: its V = 0 is drawn dashed");
  cmd->add_option("--size", args->size, "Picture size WIDTHxHEIGHT in pixels (PDF: points; default 800x640)");
  cmd->add_option("-o,--output", args->output, "The picture: .png, .svg or .pdf")->required()->check(non_empty_path());
  cmd->add_flag("--force", args->force, "Replace a read-only file at -o (a device or a folder never is)");
}

}  // namespace hjc::cli
