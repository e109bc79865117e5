// `hjc plot OUT.h5 [--slice name=v,...] [--time T] [--trace trace.csv ...]
// [--overlay other.h5] [--size WxH] -o fig.png|svg|pdf`: a picture of a
// compiled value function through the hjc::plot library (plot/plot.hpp):
// a 2-D slice as a heat map with V = 0 and the spec's predicates, or a 1-D
// line plot. Exit 1: bad input (the file, the slice, a trace, ...); 2: usage.
#include "cli/command.hpp"
#include "cli/point_args.hpp"
#include "plot/plot.hpp"

#include <fmt/format.h>

#include <memory>
#include <string>
#include <vector>

namespace hjc::cli {

namespace {

struct PlotArgs {
  std::string file;
  std::vector<std::string> slice;
  double time = 0.0;
  std::vector<std::string> traces;
  std::string overlay;
  std::string size = "800x640";
  std::string output;
};

int run_plot(const PlotArgs& args) {
  try {
    plot::Options o;
    o.output = args.output;
    try {
      Assignments slice;
      for (const auto& item : args.slice) parse_assignments(item, "--slice", slice);
      o.slice = slice;
    } catch (const std::invalid_argument& e) {
      throw plot::PlotError(e.what(), /*usage=*/true);
    }
    o.time = args.time;
    o.traces = args.traces;
    o.overlay = args.overlay;
    std::tie(o.width, o.height) = plot::parse_size(args.size);
    for (const auto& note : plot::plot(args.file, o)) fmt::print(stderr, "hjc plot: warning: {}\n", note);
    fmt::print("wrote {} ({}x{}, t = {:g})\n", args.output, o.width, o.height, o.time);
    return 0;
  } catch (const plot::PlotError& e) {
    fmt::print(stderr, "hjc plot: error: {}\n", e.what());
    return e.usage() ? 2 : 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "hjc plot: error: {}: {}\n", args.file, e.what());
    return 1;
  }
}

}  // namespace

void add_plot_command(CLI::App& app, ExitCode& code) {
  auto args = std::make_shared<PlotArgs>();
  auto* cmd = app.add_subcommand("plot", "Draw a compiled value function (.h5): a 2-D slice or a 1-D line, as PNG/SVG/PDF");
  cmd->add_option("file", args->file, "Value-function file written by `hjc compile`")->required();
  cmd->add_option("--slice", args->slice,
                  "Fix the other axes: name=value, comma-separated (th=0.5); the two (or one) left free are drawn")
      ->allow_extra_args(false);
  cmd->add_option("--time", args->time, "Time t of V(x, t) (default 0; between stored snapshots: linear in t)");
  cmd->add_option("--trace", args->traces, "A trace CSV to draw on top (repeatable)")->allow_extra_args(false);
  cmd->add_option("--overlay", args->overlay, "Another .h5 on the same axes: its V = 0 is drawn dashed");
  cmd->add_option("--size", args->size, "Picture size WIDTHxHEIGHT in pixels (PDF: points; default 800x640)");
  cmd->add_option("-o,--output", args->output, "The picture: .png, .svg or .pdf")->required();
  cmd->callback([args, &code] { code.value = run_plot(*args); });
}

}  // namespace hjc::cli
