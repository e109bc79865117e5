#pragma once
// How the legend below a picture is laid out: how many columns fit the
// page's width for the longest label, and labels too long for one column
// cut with an ellipsis, so that no entry runs off the right edge.
//
// The width model (pixels): a column is the line sample (6% of the page)
// plus the label at kLegendCharPx per character and three characters of
// spacing; PLplot gives every column the width of the longest label. The
// cairo devices draw text at a fixed size in pixels whatever the page's
// size, so the character width is a constant (measured on the PNG device:
// 8.3 px; 9 keeps a margin).

#include <cstddef>
#include <string>

namespace hjc::plot {

inline constexpr double kLegendCharPx = 9.0;

struct LegendLayout {
  std::size_t columns = 1, rows = 0;
  std::size_t max_chars = 0;  ///< the longest label that fits one column across the page
};

/// The layout for `entries` labels, the longest `longest` characters, on a
/// page `width` pixels wide: at most 3 columns, none empty.
LegendLayout legend_layout(std::size_t entries, std::size_t longest, int width);

/// The width in pixels a layout of `columns` columns of labels of `chars` characters takes.
double legend_width(std::size_t columns, std::size_t chars, int width);

/// Characters (UTF-8 code points) of a label.
std::size_t label_chars(const std::string& label);

/// `label`, cut to `max_chars` characters with "..." when longer.
std::string fit_label(const std::string& label, std::size_t max_chars);

}  // namespace hjc::plot
