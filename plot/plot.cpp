// plot(): load, check, draw into a temporary file next to the output, rename.
#include "plot/plot.hpp"

#include "runtime/io/output_target.hpp"
#include "runtime/io/pending_files.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <fcntl.h>
#include <unistd.h>

namespace hjc::plot {

namespace {

namespace fs = std::filesystem;

/// Removes the temporary file unless it was renamed into place.
struct TempFile {
  fs::path path;
  bool keep = false;
  ~TempFile() {
    if (!keep && !path.empty()) {
      std::error_code ec;
      fs::remove(path, ec);
    }
  }
};

/// cairo sizes an SVG in points; the request is in pixels: the header's
/// width="Wpt" height="Hpt" become W and H (px, the same numbers: the
/// viewBox is W x H already).
void svg_size_in_pixels(const fs::path& path, int width, int height) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  in.close();
  const std::string from = fmt::format("width=\"{}pt\" height=\"{}pt\"", width, height);
  const auto at = text.find(from);
  if (at == std::string::npos || at > 2000) return;
  text.replace(at, from.size(), fmt::format("width=\"{}px\" height=\"{}px\"", width, height));
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out.flush()) throw PlotError(fmt::format("{}: cannot write: {}", path.string(), std::strerror(errno)));
}

}  // namespace

std::vector<std::string> plot(const std::string& file, const Options& o) {
  const auto format = format_from_path(o.output);
  if (!format) {
    const std::string ext = fs::path(o.output).extension().string();
    throw PlotError(fmt::format("-o {}: unknown format{}; the formats are .png, .svg and .pdf", o.output,
                                ext.empty() ? std::string(" (no extension)") : " '" + ext + "'"),
                    true);
  }
  if (o.width < 100 || o.height < 100 || o.width > 8000 || o.height > 8000)
    throw PlotError(fmt::format("--size {}x{}: each side must be 100 to 8000 pixels", o.width, o.height), true);

  Solution sol;
  try {
    sol = Solution::load(file, /*with_stages=*/o.time != 0.0 || o.memory.has_value());
  } catch (const std::exception& e) {
    throw PlotError(e.what());
  }

  // The output directory must take a file before anything is drawn (PLplot
  // itself would only complain on stderr, or end the process).
  fs::path target;
  try {
    target = rt::output_target(o.output, o.force);  // not a device or a folder; through a link
  } catch (const rt::OutputTargetError& e) {
    throw PlotError(fmt::format("-o {}", e.what()), true);
  }
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  TempFile tmp{rt::temporary_name(target)};
  {
    const int fd = ::open(tmp.path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
      const int err = errno;
      tmp.path.clear();  // not ours
      throw PlotError(fmt::format("-o {}: cannot write in {}: {}", o.output, dir.string(), std::strerror(err)));
    }
    ::close(fd);
  }
  const rt::PendingFile pending(tmp.path.string());  // a signal removes it (rt::remove_pending_files)

  Figure fig = make_figure(sol, file, o);
  render(fig, tmp.path.string(), *format, o.width, o.height);

  std::error_code ec;
  if (!fs::exists(tmp.path, ec) || fs::file_size(tmp.path, ec) == 0)
    throw PlotError(fmt::format("-o {}: PLplot wrote nothing", o.output));
  if (*format == Format::svg) svg_size_in_pixels(tmp.path, o.width, o.height);
  fs::rename(tmp.path, target, ec);
  if (ec) throw PlotError(fmt::format("-o {}: cannot rename the finished file into place: {}", o.output, ec.message()));
  tmp.keep = true;
  return fig.notes;
}

}  // namespace hjc::plot
