#pragma once
// hjc::plot: pictures of a compiled value function (.h5) through PLplot.
//
//   .h5 file (+ traces, + an overlay .h5)  --make_figure-->  Figure (plain data)
//   Figure  --render-->  PNG / SVG / PDF file
//
// make_figure() does all the choosing and checking (the slice, the time, the
// predicates of the spec rebuilt from the spec text stored in the file, the
// trace columns, the overlay's axes) and throws PlotError; render() only
// draws. plot() is both, writing the output atomically (a temporary file in
// the target directory, renamed when complete), as `hjc plot` does.
// PLplot is an implementation detail: nothing here includes it.

#include "behaviour/trace.hpp"
#include "compiler/solution.hpp"

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace hjc::plot {

/// Output formats, chosen by the output file's extension.
enum class Format { png, svg, pdf };

/// The format of `path` by its extension (.png, .svg, .pdf; any case), if known.
std::optional<Format> format_from_path(const std::string& path);

/// A request that cannot be drawn. `usage` marks a malformed request (exit 2
/// of the CLI: bad extension, bad size), otherwise it is bad input (exit 1:
/// the file, the slice, the time, a trace, the overlay, the output directory).
/// what() is one line naming what is at fault.
class PlotError : public std::runtime_error {
 public:
  PlotError(const std::string& what, bool usage = false) : std::runtime_error(what), usage_(usage) {}
  bool usage() const { return usage_; }

 private:
  bool usage_;
};

struct Options {
  std::string output;                                  // .png, .svg or .pdf
  bool force = false;                                  // replace a read-only file there (rt::output_target)
  std::vector<std::pair<std::string, double>> slice;   // fixed axes (state name, coordinate)
  double time = 0.0;                                   // V(., t): stored, or linear in t between snapshots
  std::vector<std::string> traces;                     // trace CSV paths
  std::string overlay;                                 // another .h5 whose V = 0 is drawn dashed
  std::optional<std::vector<std::string>> memory;      // V of the memory state where these tasks are achieved
  int width = 800, height = 640;                       // pixels (PDF: points)
};

/// "800x640" -> (800, 640); throws PlotError (usage) naming the text.
std::pair<int, int> parse_size(const std::string& text);

/// Values on a regular lattice of the two free axes: v[i * ys.size() + j]
/// at (xs[i], ys[j]).
struct Field {
  std::vector<double> xs, ys;
  std::vector<double> v;
  double at(std::size_t i, std::size_t j) const { return v[i * ys.size() + j]; }
};

/// One named curve: a predicate's zero set (2-D), a predicate over x (1-D),
/// or a trace.
struct Layer {
  std::string label;
  Field field;                    // 2-D predicate / overlay
  std::vector<double> x, y;       // 1-D predicate curve, or a trace (NaN breaks the line)
  bool crosses_zero = false;      // the predicate's zero set is in view
  // a trace on a slice: its samples where a fixed state is more than a
  // cell from the slice (NaN elsewhere; x, y are NaN there), drawn faded
  std::vector<double> faded_x, faded_y;
};

/// Everything a picture shows, in plot coordinates.
struct Figure {
  int dims = 2;                   // 1: a line plot over x; 2: a heat map over (x, y)
  std::string title, xlabel, ylabel;
  double xlo = 0, xhi = 1, ylo = 0, yhi = 1;  // the plot window

  // 2-D
  Field value;                    // V at the free axes' nodes (contours)
  Field image;                    // V resampled for the heat map (160 to 300 per axis)
  double vmin = 0, vmax = 0;      // the colour bar's range
  std::optional<Layer> overlay;   // another file's V (its V = 0 dashed)
  /// A file with an error estimate: |V| - e at value's lattice; where it is
  /// <= 0 the sign of V is uncertain (hatched, its edge V = +-e dashed).
  std::optional<Field> band;

  // 1-D
  std::vector<double> x, v;       // V over x
  std::vector<double> e;          // the error estimate at x (a file with one; V +- e dashed), else empty
  std::vector<double> zeros;      // where V changes sign (linear between nodes)

  std::vector<Layer> preds;       // the spec's predicates, by name
  std::vector<Layer> traces;      // trajectories on top (start = first point)
  std::vector<std::string> notes; // warnings to print (e.g. predicates not drawn)
};

/// Builds the figure of `file` (loaded as `sol`, with stages when
/// options.time != 0) for `options`. Throws PlotError.
Figure make_figure(const Solution& sol, const std::string& file, const Options& options);

/// Draws `figure` into `path` (written directly; see plot()). Throws PlotError
/// when PLplot lacks the format's driver or reports an error.
void render(const Figure& figure, const std::string& path, Format format, int width, int height);

/// All of `hjc plot FILE options`: loads the file, makes the figure and renders
/// it to options.output atomically. Returns the figure's notes. Throws PlotError.
std::vector<std::string> plot(const std::string& file, const Options& options);

}  // namespace hjc::plot
