#include "plot/legend_layout.hpp"

#include <algorithm>
#include <cmath>

namespace hjc::plot {

namespace {
constexpr double kUsable = 0.94;  // of the page's width
}

double legend_width(std::size_t columns, std::size_t chars, int width) {
  const double column = 0.06 * width + (static_cast<double>(chars) + 3.0) * kLegendCharPx;
  return static_cast<double>(columns) * column;
}

LegendLayout legend_layout(std::size_t entries, std::size_t longest, int width) {
  LegendLayout l;
  const double room = kUsable * width - 0.06 * width;
  l.max_chars = room > 4 * kLegendCharPx ? static_cast<std::size_t>(room / kLegendCharPx) - 3 : 1;
  const std::size_t chars = std::min(longest, l.max_chars);
  std::size_t columns = 3;
  while (columns > 1 && legend_width(columns, chars, width) > kUsable * width) --columns;
  columns = std::min(columns, std::max<std::size_t>(entries, 1));
  l.rows = entries == 0 ? 0 : (entries + columns - 1) / columns;
  l.columns = l.rows == 0 ? 1 : (entries + l.rows - 1) / l.rows;  // none of them empty
  return l;
}

std::size_t label_chars(const std::string& label) {
  std::size_t n = 0;
  for (unsigned char c : label) n += (c & 0xC0) != 0x80 ? 1 : 0;
  return n;
}

std::string fit_label(const std::string& label, std::size_t max_chars) {
  if (label_chars(label) <= max_chars) return label;
  const std::size_t keep = max_chars > 3 ? max_chars - 3 : 0;
  std::size_t n = 0, at = 0;
  for (; at < label.size(); ++at) {
    const auto c = static_cast<unsigned char>(label[at]);
    if ((c & 0xC0) != 0x80) {
      if (n == keep) break;
      ++n;
    }
  }
  return label.substr(0, at) + "...";
}

}  // namespace hjc::plot
