// `hjc plot OUT.h5 [--slice name=v,...] [--time T] [--trace trace.csv ...]
// [--overlay other.h5] [--memory a,b] [--size WxH] -o fig.png|svg|pdf`: a picture of a
// compiled value function through the hjc::plot library (plot/plot.hpp):
// a 2-D slice as a heat map with V = 0 and the spec's predicates, or a 1-D
// line plot. Exit 1: bad input (the file, the slice, a trace, ...); 2: usage.
#include "cli/command.hpp"
#include "cli/plot_args.hpp"
#include "cli/point_args.hpp"
#include "plot/plot.hpp"

#include <fmt/format.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hjc::cli {

namespace {


/// Exit 2 for usage (the slice, the size, the output's format: PlotError's
/// usage()), 1 for the input; an error that is not PlotError's names the file.
int run_plot(const PlotArgs& args) {
  const OwnRule plot_rule = [&args](const std::exception& e) -> std::optional<int> {
    if (const auto* p = dynamic_cast<const plot::PlotError*>(&e)) return fail("plot", e.what(), p->usage() ? 2 : 1);
    if (dynamic_cast<const UsageError*>(&e)) return std::nullopt;
    return fail("plot", fmt::format("{}: {}", args.file, e.what()));
  };
  return run_guarded("plot", [&] {
    plot::Options o;
    o.output = args.output;
    o.force = args.force;
    o.slice = as_usage<std::invalid_argument>([&] {
      Assignments slice;
      for (const auto& item : args.slice) parse_assignments(item, "--slice", slice);
      return slice;
    });
    o.time = args.time;
    o.traces = args.traces;
    o.overlay = args.overlay;
    if (args.memory) {  // comma-separated task names; empty: none achieved
      o.memory.emplace();
      std::string rest = *args.memory;
      for (std::size_t pos = 0; !trimmed(rest).empty();) {
        const std::size_t c = rest.find(',', pos);
        o.memory->push_back(trimmed(rest.substr(pos, c == std::string::npos ? std::string::npos : c - pos)));
        if (c == std::string::npos) break;
        pos = c + 1;
      }
    }
    std::tie(o.width, o.height) = plot::parse_size(args.size);
    for (const auto& note : plot::plot(args.file, o)) fmt::print(stderr, "hjc plot: warning: {}\n", note);
    fmt::print("wrote {} ({}x{}, t = {:g})\n", args.output, o.width, o.height, o.time);
    return 0;
  }, Others::error, plot_rule);
}

}  // namespace

void add_plot_command(CLI::App& app, ExitCode& code) {
  auto [cmd, args] = add_value_command(app, code, run_plot);
  add_plot_options(*cmd, *args);
}

}  // namespace hjc::cli
