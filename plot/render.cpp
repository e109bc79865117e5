// render: a Figure -> PNG / SVG / PDF through PLplot's cairo drivers. The
// only file of hjc that includes PLplot.
#include "plot/plot.hpp"
#include "plot/legend_layout.hpp"

#include <plplot/plstream.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace hjc::plot {

namespace {

struct Rgb {
  PLINT r, g, b;
};

// cmap0: the line colours. None is near black but the V = 0 contour, so it
// stands out (and a test can find it) on every background.
enum : PLINT { kBg = 0, kFg = 1, kOverlay = 2, kZeroLevel = 3, kCurve = 4, kHalo = 5, kPred0 = 6, kTrace0 = 12, kFaded0 = 16 };
constexpr std::array<Rgb, 6> kPredColours{{{0, 150, 60}, {235, 130, 0}, {0, 160, 210}, {200, 0, 200},
                                           {150, 90, 30}, {130, 130, 0}}};
constexpr std::array<Rgb, 4> kTraceColours{{{110, 40, 170}, {0, 150, 150}, {190, 70, 0}, {220, 0, 110}}};

// The diverging heat-map palette (V < 0 red, V = 0 white, V > 0 blue), at
// s = V / max|V| in {-1, -0.5, 0, 0.5, 1}.
constexpr std::array<Rgb, 5> kDiverging{{{178, 24, 43}, {244, 165, 130}, {255, 255, 255}, {146, 197, 222}, {33, 102, 172}}};

Rgb diverging(double s) {
  s = std::clamp(s, -1.0, 1.0);
  const double u = (s + 1.0) * 2.0;  // 0 .. 4
  const auto i = static_cast<std::size_t>(std::min(3.0, std::floor(u)));
  const double f = u - static_cast<double>(i);
  auto mix = [&](PLINT a, PLINT b) { return static_cast<PLINT>(std::lround(a + f * (b - a))); };
  return {mix(kDiverging[i].r, kDiverging[i + 1].r), mix(kDiverging[i].g, kDiverging[i + 1].g),
          mix(kDiverging[i].b, kDiverging[i + 1].b)};
}

// PLplot reports errors through global handlers: an abort (the call is
// skipped) is remembered and turned into a PlotError after drawing; an exit
// (PLplot then ends the process) removes the unfinished file first.
std::string g_output;
std::string g_abort;

int on_plexit(const char* message) {
  if (!g_output.empty()) std::remove(g_output.c_str());
  std::fprintf(stderr, "hjc plot: error: PLplot: %s\n", message ? message : "");
  return 1;
}

void on_plabort(const char* message) {
  if (g_abort.empty()) g_abort = message ? message : "unknown error";
}

// Line widths are in device pixels, text scales with the page: widths (and
// the trace discs) are multiplied by this, the picture's size over 800x640.
double g_line_scale = 1.0;

void pen(plstream& pls, double width) { pls.width(width * g_line_scale); }

/// Dashes (PLplot's style 2 lengths, in micrometres of the page, which the
/// cairo drivers keep at a fixed number of pixels), scaled like the widths.
void dashed(plstream& pls) {
  const PLINT mark = static_cast<PLINT>(std::lround(2000 * g_line_scale));
  const PLINT space = static_cast<PLINT>(std::lround(1500 * g_line_scale));
  pls.styl(1, &mark, &space);
}

/// PLplot text: '#' starts an escape sequence.
std::string esc(const std::string& s) {
  std::string out;
  for (char c : s) {
    out += c;
    if (c == '#') out += '#';
  }
  return out;
}

/// Index (i, j) of a Field -> plot coordinates (the lattice is uniform).
struct Lattice {
  double x0, hx, y0, hy;
};

void lattice_tr(PLFLT x, PLFLT y, PLFLT* tx, PLFLT* ty, PLPointer data) {
  const auto* l = static_cast<const Lattice*>(data);
  *tx = l->x0 + x * l->hx;
  *ty = l->y0 + y * l->hy;
}

/// A Field as PLplot's array of rows (f[i][j] at (xs[i], ys[j])).
struct Rows {
  explicit Rows(const Field& f) : rows(f.xs.size()) {
    for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = f.v.data() + i * f.ys.size();
  }
  std::vector<const PLFLT*> rows;
};

Lattice lattice_of(const Field& f) {
  const double hx = f.xs.size() > 1 ? (f.xs.back() - f.xs.front()) / static_cast<double>(f.xs.size() - 1) : 1.0;
  const double hy = f.ys.size() > 1 ? (f.ys.back() - f.ys.front()) / static_cast<double>(f.ys.size() - 1) : 1.0;
  return {f.xs.front(), hx, f.ys.front(), hy};
}

/// Hatches where f <= 0 (the band |V| <= e) in the current colour.
void hatch_nonpositive(plstream& pls, const Field& f) {
  if (f.xs.size() < 2 || f.ys.size() < 2) return;
  Rows rows(f);
  pls.psty(3);  // lines at 45 degrees
  pls.shade(rows.rows.data(), static_cast<PLINT>(f.xs.size()), static_cast<PLINT>(f.ys.size()), nullptr,
            f.xs.front(), f.xs.back(), f.ys.front(), f.ys.back(), -std::numeric_limits<PLFLT>::max(), 0.0, 0,
            kOverlay, 1.0 * g_line_scale, 0, 0.0, 0, 0.0, plfill, true, nullptr, nullptr);
  pls.psty(0);
}

void zero_contour(plstream& pls, const Field& f) {
  if (f.xs.size() < 2 || f.ys.size() < 2) return;
  Rows rows(f);
  Lattice l = lattice_of(f);
  const PLFLT level = 0.0;
  pls.cont(rows.rows.data(), static_cast<PLINT>(f.xs.size()), static_cast<PLINT>(f.ys.size()), 1,
           static_cast<PLINT>(f.xs.size()), 1, static_cast<PLINT>(f.ys.size()), &level, 1, lattice_tr, &l);
}

/// A polyline broken at non-finite points.
void broken_line(plstream& pls, const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<PLFLT> px, py;
  auto flush = [&] {
    if (px.size() >= 2) pls.line(static_cast<PLINT>(px.size()), px.data(), py.data());
    px.clear(), py.clear();
  };
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      px.push_back(x[i]);
      py.push_back(y[i]);
    } else {
      flush();
    }
  }
  flush();
}

/// A filled disc of `radius_px` pixels at (x, y).
void disc(plstream& pls, double x, double y, double radius_px, int width, int height) {
  PLFLT vx0, vx1, vy0, vy1, wx0, wx1, wy0, wy1;
  pls.gvpd(vx0, vx1, vy0, vy1);
  pls.gvpw(wx0, wx1, wy0, wy1);
  const double rx = radius_px * (wx1 - wx0) / ((vx1 - vx0) * width);
  const double ry = radius_px * (wy1 - wy0) / ((vy1 - vy0) * height);
  std::array<PLFLT, 32> cx{}, cy{};
  for (std::size_t k = 0; k < cx.size(); ++k) {
    const double a = 2.0 * M_PI * static_cast<double>(k) / static_cast<double>(cx.size());
    cx[k] = x + rx * std::cos(a);
    cy[k] = y + ry * std::sin(a);
  }
  pls.fill(static_cast<PLINT>(cx.size()), cx.data(), cy.data());
}

struct Legend {
  std::vector<PLINT> opt, text_colors, box_colors, box_patterns, line_colors, line_styles, symbol_colors,
      symbol_numbers;
  std::vector<PLFLT> box_scales, box_widths, line_widths, symbol_scales;
  std::vector<std::string> text, symbols;

  std::size_t max_chars = 1000;  // longer labels are cut (legend_layout)

  void add(const std::string& label, PLINT colour, PLINT style, double width, bool symbol = false) {
    opt.push_back(PL_LEGEND_LINE | (symbol ? PL_LEGEND_SYMBOL : 0));
    text_colors.push_back(kFg);
    text.push_back(esc(fit_label(label, max_chars)));
    box_colors.push_back(kBg), box_patterns.push_back(0), box_scales.push_back(1), box_widths.push_back(1);
    line_colors.push_back(colour), line_styles.push_back(style), line_widths.push_back(width * g_line_scale);
    symbol_colors.push_back(colour), symbol_scales.push_back(1.2), symbol_numbers.push_back(1);
    symbols.push_back("\u25CF");  // a filled circle, as the start of a trace is drawn
  }

  std::size_t rows(std::size_t columns) const { return (opt.size() + columns - 1) / columns; }

  void draw(plstream& pls, std::size_t columns) const {
    if (opt.empty()) return;
    std::vector<const char*> t, s;
    for (const auto& x : text) t.push_back(x.c_str());
    for (const auto& x : symbols) s.push_back(x.c_str());
    PLFLT w = 0, h = 0;
    const auto n = static_cast<PLINT>(opt.size());
    pls.legend(&w, &h, PL_LEGEND_BACKGROUND, PL_POSITION_BOTTOM | PL_POSITION_INSIDE | PL_POSITION_SUBPAGE, 0.0,
               0.015, 0.06, kBg, kFg, 1, static_cast<PLINT>(rows(columns)), static_cast<PLINT>(columns), n,
               opt.data(), 1.0, 0.9, 2.0, 0.0, text_colors.data(), t.data(), box_colors.data(),
               box_patterns.data(), box_scales.data(), box_widths.data(), line_colors.data(), line_styles.data(),
               line_widths.data(), symbol_colors.data(), symbol_scales.data(), symbol_numbers.data(), s.data());
  }
};

const char* device_of(Format f) {
  switch (f) {
    case Format::png: return "pngcairo";
    case Format::svg: return "svgcairo";
    case Format::pdf: return "pdfcairo";
  }
  return "pngcairo";
}

bool has_device(const char* name) {
  std::array<const char*, 256> menus{}, devices{};
  int n = static_cast<int>(devices.size());
  const char** m = menus.data();
  const char** dv = devices.data();
  plgDevs(&m, &dv, &n);
  for (int i = 0; i < n; ++i)
    if (devices[static_cast<std::size_t>(i)] && std::string(devices[static_cast<std::size_t>(i)]) == name) return true;
  return false;
}

void draw_2d(plstream& pls, const Figure& fig, Legend& legend) {
  // Heat map: cmap1 runs from V = vmin (0) to vmax (1), white at V = 0; each
  // side of 0 spans its half of the diverging palette, so the side with the
  // smaller range (often V > 0) still reads.
  const double lo = fig.vmin, hi = fig.vmax > fig.vmin ? fig.vmax : fig.vmin + 1.0;
  auto side = [&](double v) { return v < 0 ? v / std::abs(lo) : (v > 0 ? v / hi : 0.0); };  // in [-1, 1]
  std::vector<double> knots;
  for (double v : {lo, 0.5 * lo, 0.0, 0.5 * hi, hi})
    if (v >= lo && v <= hi && (knots.empty() || v > knots.back())) knots.push_back(v);
  std::vector<PLFLT> pos, r, g, b;
  for (double v : knots) {
    const Rgb c = diverging(side(v));
    pos.push_back((v - lo) / (hi - lo));
    r.push_back(c.r / 255.0), g.push_back(c.g / 255.0), b.push_back(c.b / 255.0);
  }
  pls.scmap1n(256);
  pls.scmap1l(true, static_cast<PLINT>(pos.size()), pos.data(), r.data(), g.data(), b.data(), nullptr);

  const Field& im = fig.image;
  if (im.xs.size() >= 2 && im.ys.size() >= 2) {
    const Lattice l = lattice_of(im);
    Rows rows(im);
    // Each value is the centre of its cell.
    pls.imagefr(rows.rows.data(), static_cast<PLINT>(im.xs.size()), static_cast<PLINT>(im.ys.size()),
                im.xs.front() - 0.5 * l.hx, im.xs.back() + 0.5 * l.hx, im.ys.front() - 0.5 * l.hy,
                im.ys.back() + 0.5 * l.hy, lo, hi, lo, hi, nullptr, nullptr);
  }

  // The band where the sign is uncertain (|V| <= e) under the lines: hatched, its edges dashed.
  if (fig.band) {
    pls.col0(kOverlay);
    hatch_nonpositive(pls, *fig.band);
    pen(pls, 1.5);
    dashed(pls);
    zero_contour(pls, *fig.band);
    pls.lsty(1);
  }
  // V = 0 first, the predicates over it (thinner): where a predicate's zero
  // set is V's, both stay visible.
  pls.col0(kFg);
  pen(pls, 3.5);
  zero_contour(pls, fig.value);
  for (std::size_t k = 0; k < fig.preds.size(); ++k) {
    const auto colour = static_cast<PLINT>(kPred0 + k % kPredColours.size());
    pls.col0(colour);
    pen(pls, 2.0);
    pls.lsty(1);
    zero_contour(pls, fig.preds[k].field);
  }
  if (fig.overlay) {
    pls.col0(kOverlay);
    pen(pls, 2.5);
    dashed(pls);
    zero_contour(pls, fig.overlay->field);
    pls.lsty(1);
  }
  legend.add("V = 0", kFg, 1, 3.5);
  if (fig.band) legend.add("|V| <= e (sign uncertain)", kOverlay, 2, 1.5);
  if (fig.overlay)
    legend.add(fig.overlay->label + (fig.overlay->crosses_zero ? "" : " (none in view)"), kOverlay, 2, 2.5);
  for (std::size_t k = 0; k < fig.preds.size(); ++k)
    legend.add(fig.preds[k].label + " = 0" + (fig.preds[k].crosses_zero ? "" : " (none in view)"),
               static_cast<PLINT>(kPred0 + k % kPredColours.size()), 1, 2.0);
}

void draw_1d(plstream& pls, const Figure& fig, Legend& legend) {
  // The V = 0 level, the predicates, the overlay, V, then where V = 0.
  pls.col0(kZeroLevel);
  pen(pls, 1.0);
  const std::array<PLFLT, 2> lx{fig.xlo, fig.xhi}, ly{0.0, 0.0};
  pls.line(2, lx.data(), ly.data());
  for (std::size_t k = 0; k < fig.preds.size(); ++k) {
    pls.col0(static_cast<PLINT>(kPred0 + k % kPredColours.size()));
    pen(pls, 2.0);
    broken_line(pls, fig.preds[k].x, fig.preds[k].y);
  }
  if (fig.overlay) {
    pls.col0(kOverlay);
    pen(pls, 2.5);
    dashed(pls);
    broken_line(pls, fig.overlay->x, fig.overlay->y);
    pls.lsty(1);
  }
  if (!fig.e.empty()) {  // the error estimate: V - e and V + e dashed
    std::vector<double> below(fig.v.size()), above(fig.v.size());
    for (std::size_t i = 0; i < fig.v.size() && i < fig.e.size(); ++i)
      below[i] = fig.v[i] - fig.e[i], above[i] = fig.v[i] + fig.e[i];
    pls.col0(kCurve);
    pen(pls, 1.5);
    dashed(pls);
    broken_line(pls, fig.x, below);
    broken_line(pls, fig.x, above);
    pls.lsty(1);
  }
  pls.col0(kCurve);
  pen(pls, 3.0);
  broken_line(pls, fig.x, fig.v);
  pls.col0(kFg);
  pen(pls, 2.0);
  for (double z : fig.zeros) {
    const std::array<PLFLT, 2> zx{z, z}, zy{fig.ylo, fig.yhi};
    pls.line(2, zx.data(), zy.data());
  }

  legend.add("V", kCurve, 1, 3.0);
  if (!fig.e.empty()) legend.add("V \u00b1 e", kCurve, 2, 1.5);
  std::vector<std::string> zs;
  for (std::size_t i = 0; i < fig.zeros.size() && i < 4; ++i) zs.push_back(fmt::format("{:.4g}", fig.zeros[i]));
  if (fig.zeros.size() > 4) zs.push_back("...");
  legend.add(fig.zeros.empty() ? std::string("V = 0: nowhere") : fmt::format("V = 0 at {} = {}", fig.xlabel, fmt::join(zs, ", ")),
             kFg, 1, 2.0);
  if (fig.overlay) legend.add(fig.overlay->label, kOverlay, 2, 2.5);
  for (std::size_t k = 0; k < fig.preds.size(); ++k)
    legend.add(fig.preds[k].label, static_cast<PLINT>(kPred0 + k % kPredColours.size()), 1, 2.0);
}

}  // namespace

void render(const Figure& fig, const std::string& path, Format format, int width, int height) {
  const char* device = device_of(format);
  if (!has_device(device))
    throw PlotError(fmt::format("PLplot has no '{}' driver (install plplot-driver-cairo)", device));

  g_output = path;
  g_abort.clear();
  plsexit(on_plexit);
  plsabort(on_plabort);
  {
    plstream pls;
    pls.sdev(device);
    pls.sfnam(path.c_str());
    pls.spage(0, 0, width, height, 0, 0);
    pls.scmap0n(20);
    pls.scol0(kBg, 255, 255, 255);
    pls.scol0(kFg, 0, 0, 0);
    pls.scol0(kOverlay, 90, 90, 90);
    pls.scol0(kZeroLevel, 170, 170, 170);
    pls.scol0(kCurve, 33, 102, 172);
    pls.scol0(kHalo, 255, 255, 255);
    for (std::size_t k = 0; k < kPredColours.size(); ++k)
      pls.scol0(static_cast<PLINT>(kPred0 + k), kPredColours[k].r, kPredColours[k].g, kPredColours[k].b);
    for (std::size_t k = 0; k < kTraceColours.size(); ++k) {
      const Rgb& c = kTraceColours[k];
      pls.scol0(static_cast<PLINT>(kTrace0 + k), c.r, c.g, c.b);
      auto fade = [](int v) { return static_cast<PLINT>(v + (255 - v) * 0.6); };  // 60% of the way to white
      pls.scol0(static_cast<PLINT>(kFaded0 + k), fade(c.r), fade(c.g), fade(c.b));
    }
    pls.init();
    pls.adv(0);
    g_line_scale = std::clamp(std::min(width / 800.0, height / 640.0), 0.5, 10.0);
    const double scale = g_line_scale;

    Legend legend;
    const std::size_t entries = 1 + (fig.overlay ? 1 : 0) + fig.preds.size() + fig.traces.size() +
                                (fig.dims == 1 ? 1 : 0) + (fig.band || !fig.e.empty() ? 1 : 0);
    // the longest label draw_2d, draw_1d and the traces add (at most: with
    // their suffixes), for as many columns as fit across the page
    std::size_t longest = label_chars("|V| <= e (sign uncertain)");
    if (fig.dims == 1) longest = std::max(longest, label_chars("V = 0 at " + fig.xlabel) + 4 * 11 + 5);
    if (fig.overlay) longest = std::max(longest, label_chars(fig.overlay->label) + 15);
    for (const auto& p : fig.preds) longest = std::max(longest, label_chars(p.label) + 19);
    for (const auto& t : fig.traces) longest = std::max(longest, label_chars(t.label));
    const LegendLayout layout = legend_layout(entries, longest, width);
    legend.max_chars = layout.max_chars;
    const std::size_t rows = layout.rows, columns = layout.columns;
    const double bottom = 0.12 + 0.045 * static_cast<double>(rows);
    // A 2-D slice keeps equal scales on both axes unless their ranges differ
    // more than 3:1 (then they are unlikely to share a unit).
    const double ratio = (fig.yhi - fig.ylo) / (fig.xhi - fig.xlo);
    if (fig.dims == 2 && ratio > 1.0 / 3.0 && ratio < 3.0)
      pls.vpas(0.10, 0.82, bottom, 0.91, ratio);
    else
      pls.vpor(0.10, fig.dims == 2 ? 0.82 : 0.95, bottom, 0.91);
    pls.wind(fig.xlo, fig.xhi, fig.ylo, fig.yhi);

    if (fig.dims == 2)
      draw_2d(pls, fig, legend);
    else
      draw_1d(pls, fig, legend);

    // Traces: a white halo under each line so it reads on any colour; the start a disc.
    for (std::size_t k = 0; k < fig.traces.size(); ++k) {
      const auto& tr = fig.traces[k];
      const auto colour = static_cast<PLINT>(kTrace0 + k % kTraceColours.size());
      if (!tr.faded_x.empty()) {  // off the slice: thinner, faded, no halo, under the rest
        pls.col0(static_cast<PLINT>(kFaded0 + k % kTraceColours.size()));
        pen(pls, 1.5);
        broken_line(pls, tr.faded_x, tr.faded_y);
      }
      pls.col0(kHalo);
      pen(pls, 5.0);
      broken_line(pls, tr.x, tr.y);
      pls.col0(colour);
      pen(pls, 2.0);
      broken_line(pls, tr.x, tr.y);
      for (std::size_t i = 0; i < tr.x.size() && i < tr.y.size(); ++i) {  // the start, on the slice or off it
        const bool on = std::isfinite(tr.x[i]) && std::isfinite(tr.y[i]);
        const bool off = !on && i < tr.faded_x.size() && std::isfinite(tr.faded_x[i]) && std::isfinite(tr.faded_y[i]);
        if (!on && !off) continue;
        const double px = on ? tr.x[i] : tr.faded_x[i], py = on ? tr.y[i] : tr.faded_y[i];
        pls.col0(kHalo);
        disc(pls, px, py, 6.0 * scale, width, height);
        pls.col0(on ? colour : static_cast<PLINT>(kFaded0 + k % kTraceColours.size()));
        disc(pls, px, py, 4.5 * scale, width, height);
        break;
      }
      legend.add(tr.label, colour, 1, 2.0, /*symbol=*/true);
    }

    pls.col0(kFg);
    pen(pls, 1.0);
    pls.box("bcnst", 0, 0, "bcnstv", 0, 0);
    pls.lab(esc(fig.xlabel).c_str(), esc(fig.ylabel).c_str(), esc(fig.title).c_str());

    if (fig.dims == 2) {
      PLFLT cw = 0, ch = 0;
      std::array<PLINT, 1> label_opts{PL_COLORBAR_LABEL_TOP};
      std::array<const char*, 1> labels{"V"};
      std::array<const char*, 1> axis_opts{"bcvtm"};
      std::array<PLFLT, 1> ticks{0.0};
      std::array<PLINT, 1> sub_ticks{0};
      std::array<PLINT, 1> n_values{2};
      const double hi = fig.vmax > fig.vmin ? fig.vmax : fig.vmin + 1.0;
      std::array<PLFLT, 2> range{fig.vmin, hi};
      std::array<const PLFLT*, 1> values{range.data()};
      pls.colorbar(&cw, &ch, PL_COLORBAR_IMAGE, PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT,
                   0.025, 0.0, 0.04, 1.0, kBg, kFg, 1, 0.0, 0.0, kFg, 1.0, 1, label_opts.data(), labels.data(), 1,
                   axis_opts.data(), ticks.data(), sub_ticks.data(), n_values.data(), values.data());
    }
    legend.draw(pls, columns);
  }  // ~plstream: PLplot finishes and closes the file
  plsexit(nullptr);
  plsabort(nullptr);
  g_output.clear();
  if (!g_abort.empty()) {
    std::remove(path.c_str());
    throw PlotError(fmt::format("PLplot: {}", g_abort));
  }
}

}  // namespace hjc::plot
