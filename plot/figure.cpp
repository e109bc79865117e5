// make_figure: the choosing and checking half of `hjc plot` (no PLplot here).
#include "compiler/model/model.hpp"
#include "plot/plot.hpp"
#include "runtime/interpolate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <set>

namespace hjc::plot {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Heat-map cells per axis: a coarse grid is resampled (multilinearly) to at
// least kImageMin so the picture is smooth, a fine one to at most kImageMax
// (PLplot draws one polygon per cell, and SVG/PDF keep every one).
constexpr std::size_t kImageMin = 160;
constexpr std::size_t kImageMax = 300;
constexpr std::size_t kPredMin = 241;   // predicate lattice per axis: at least this fine ...
constexpr std::size_t kPredMax = 601;   // ... and at most this
constexpr std::size_t kPredMin1d = 801;

std::string stem_of(const std::string& path) { return std::filesystem::path(path).filename().string(); }

std::string join_times(const std::vector<double>& ts) {
  std::vector<std::string> parts;
  for (double t : ts) parts.push_back(fmt::format("{:g}", t));
  return fmt::format("{}", fmt::join(parts, ", "));
}

std::vector<std::string> names_of(const std::vector<rt::Axis>& axes) {
  std::vector<std::string> names;
  for (const auto& a : axes) names.push_back(a.name);
  return names;
}

/// The coordinates at which an axis is drawn: its nodes, and on a periodic
/// axis also `hi` (the wrapped first node), so the picture spans [lo, hi].
std::vector<double> node_coords(const rt::Axis& a) {
  const std::size_t n = a.nodes + (a.periodic ? 1 : 0);
  std::vector<double> xs(n);
  for (std::size_t i = 0; i < n; ++i) xs[i] = a.coord(i);
  xs.back() = a.hi;  // exactly (a periodic axis: the first node again)
  return xs;
}

std::vector<double> uniform(double lo, double hi, std::size_t n) {
  std::vector<double> xs(n);
  for (std::size_t i = 0; i < n; ++i)
    xs[i] = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
  xs.back() = hi;
  return xs;
}

/// f at every (xs[i], ys[j]) of the free axes ax, ay, the other coordinates from `point`.
Field sample(const std::vector<double>& xs, const std::vector<double>& ys, std::size_t ax, std::size_t ay,
             std::vector<double> point, const std::function<double(const std::vector<double>&)>& f) {
  Field out{xs, ys, std::vector<double>(xs.size() * ys.size())};
  for (std::size_t i = 0; i < xs.size(); ++i) {
    point[ax] = xs[i];
    for (std::size_t j = 0; j < ys.size(); ++j) {
      point[ay] = ys[j];
      out.v[i * ys.size() + j] = f(point);
    }
  }
  return out;
}

bool changes_sign(const std::vector<double>& v) {
  bool neg = false, pos = false;
  for (double x : v) {
    neg = neg || x < 0;
    pos = pos || x > 0;
  }
  return neg && pos;
}

/// The predicates the spec's formula reads, by name (a `pred NAME` keeps its
/// name; an inline one is named by its text), each once, negations unwrapped
/// (the zero set of -p is that of p).
std::vector<std::pair<std::string, Expr>> spec_predicates(const Formula& f) {
  std::vector<std::pair<std::string, Expr>> out;
  std::set<std::string> seen;
  std::function<void(const Formula&)> walk = [&](const Formula& g) {
    if (!g) return;
    if (g->kind == FormulaKind::pred) {
      Expr e = g->pred;
      if (e->op == Op::neg) e = e->args[0];
      if (e.is_constant()) return;
      std::string name = e->op == Op::named ? e->name : to_string(e);
      if (seen.insert(name).second) out.emplace_back(name, e);
    }
    for (const auto& a : g->args) walk(a);
  };
  walk(f);
  return out;
}

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

/// V of `f` at time t, or nullptr.
/// V(., t) of a solution: a stored snapshot or the blend of the two around t
/// (Solution::values); nullopt when the file stores nothing that covers t.
std::optional<std::vector<double>> values_or_null(const Solution& s, double t) {
  if (!std::isfinite(t)) return std::nullopt;
  try {
    return s.values(t);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

}  // namespace

std::optional<Format> format_from_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (std::filesystem::path(path).filename().string().size() <= ext.size()) return std::nullopt;  // ".png" alone
  if (ext == ".png") return Format::png;
  if (ext == ".svg") return Format::svg;
  if (ext == ".pdf") return Format::pdf;
  return std::nullopt;
}

std::pair<int, int> parse_size(const std::string& text) {
  auto bad = [&] {
    return PlotError(fmt::format("--size {}: expected WIDTHxHEIGHT in pixels, each 100 to 8000 (e.g. 800x640)", text),
                     true);
  };
  const auto x = text.find_first_of("xX");
  if (x == std::string::npos) throw bad();
  auto num = [&](const std::string& s) {
    if (s.empty() || s.size() > 5 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw bad();
    int v = std::atoi(s.c_str());
    if (v < 100 || v > 8000) throw bad();
    return v;
  };
  return {num(text.substr(0, x)), num(text.substr(x + 1))};
}

Figure make_figure(const Solution& sol, const std::string& file, const Options& o) {
  const rt::ValueFile& data = sol.data();
  const auto& axes = data.axes;
  const std::size_t d = axes.size();
  const auto names = names_of(axes);
  Figure fig;

  // --memory: the stage of that memory state acting at t (as eval's --memory)
  std::optional<std::size_t> memory_stage;
  std::string memory_text;
  if (o.memory) {
    std::string label;
    try {
      label = sol.memory_label(*o.memory);
    } catch (const std::invalid_argument& e) {
      throw PlotError(fmt::format("--memory: {}: {}", file, e.what()), true);
    }
    memory_stage = sol.memory_stage_at(label, o.time);
    if (!memory_stage)
      throw PlotError(fmt::format("--memory {}: {}", label,
                                  sol.memory_done(label)
                                      ? "every task of a disjunct is achieved there: nothing remains to draw"
                                      : fmt::format("no stage of that memory state acts at t = {:g}", o.time)));
    memory_text = fmt::format(", with {} achieved (memory state)", label);
  }
  // The time: a stored snapshot, or linear in t between the two around it.
  const std::optional<std::vector<double>> values = [&]() -> std::optional<std::vector<double>> {
    if (!memory_stage) return values_or_null(sol, o.time);
    try {
      return sol.stage_values(*memory_stage, o.time);
    } catch (const std::invalid_argument&) {
      return std::nullopt;
    }
  }();
  if (!values)
    throw PlotError(fmt::format("--time {:g}: {} stores no value at t = {:g}; the stored times are {}", o.time, file,
                                o.time, join_times(sol.times())));

  // The slice: fixed axes from --slice, the others free.
  std::vector<double> point(d, kNaN);
  std::vector<bool> fixed(d, false);
  std::vector<std::string> slice_text;
  for (const auto& [name, v] : o.slice) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end())
      throw PlotError(fmt::format("--slice {}={:g}: {} has no state '{}'; the states are {}", name, v, file, name,
                                  fmt::join(names, ", ")));
    const auto k = static_cast<std::size_t>(it - names.begin());
    const rt::Axis& a = axes[k];
    const double tol = 1e-9 * a.spacing();
    if (!a.periodic && (v < a.lo - tol || v > a.hi + tol))
      throw PlotError(fmt::format("--slice {}={:g}: outside the axis {} in [{:g}, {:g}]", name, v, name, a.lo, a.hi));
    point[k] = std::clamp(v, a.periodic ? v : a.lo, a.periodic ? v : a.hi);
    fixed[k] = true;
    slice_text.push_back(fmt::format("{} = {:g}", name, v));
  }
  std::vector<std::size_t> free;
  for (std::size_t k = 0; k < d; ++k)
    if (!fixed[k]) free.push_back(k);
  if (free.empty())
    throw PlotError(fmt::format("--slice fixes every state of {} ({}); leave one or two free", file,
                                fmt::join(names, ", ")));
  if (free.size() > 2) {
    std::vector<std::string> example, free_names;
    for (std::size_t i = 0; i < free.size(); ++i) {
      free_names.push_back(axes[free[i]].name);
      if (i >= 2) example.push_back(fmt::format("{}={:g}", axes[free[i]].name, 0.5 * (axes[free[i]].lo + axes[free[i]].hi)));
    }
    throw PlotError(fmt::format("{} is {}-D ({}): {} free; fix all but two with --slice, e.g. --slice {}", file, d,
                                fmt::join(names, ", "), fmt::join(free_names, ", "), fmt::join(example, ",")));
  }
  fig.dims = static_cast<int>(free.size());

  // The error estimate e(x, t) (Solution::error: the largest of the cell), NaN off the grid.
  auto error_at = [&sol, &memory_stage, t = o.time](const std::vector<double>& x) {
    try {
      return memory_stage ? sol.stage_error(*memory_stage, x, t) : sol.error(x, t);
    } catch (const rt::OutsideGrid&) {
      return kNaN;
    }
  };
  auto value_of = [&](const rt::ValueFile& f, const std::vector<double>& vals) {
    return [&f, &vals](const std::vector<double>& x) {
      try {
        return rt::interpolate(f.axes, vals, x);
      } catch (const rt::OutsideGrid&) {
        return kNaN;
      }
    };
  };

  const std::string spec = data.spec_name.empty() ? stem_of(file) : data.spec_name;
  fig.title = fmt::format("{}{}: V at t = {:g}{}{}{}", spec, data.any_bound ? " (a sound under-approximation)" : "",
                          o.time, slice_text.empty() ? "" : ", ", fmt::join(slice_text, ", "), memory_text);

  // The spec's predicates, rebuilt from the spec text the file keeps.
  std::vector<std::pair<std::string, Expr>> preds;
  try {
    const Model& model = sol.model();
    const SpecIR* s = model.find_spec(data.spec_name);
    std::vector<std::string> model_names;
    for (const auto& st : model.system.states) model_names.push_back(st.name);
    if (!s)
      fig.notes.push_back(fmt::format("predicates not drawn: the spec text in {} has no spec '{}'", file, data.spec_name));
    else if (model_names != names)
      fig.notes.push_back(fmt::format("predicates not drawn: the spec text's states ({}) are not the file's ({})",
                                      fmt::join(model_names, ", "), fmt::join(names, ", ")));
    else
      preds = spec_predicates(s->formula);
  } catch (const std::exception& e) {
    fig.notes.push_back(fmt::format("predicates not drawn: the spec text in {} does not build: {}", file,
                                    first_line(e.what())));
  }
  auto pred_of = [&](const Expr& e) {
    return [&e, t = o.time](const std::vector<double>& x) { return evaluate(e, x, t); };
  };

  // The overlay: another file on the same axes, at the same time and slice.
  const rt::ValueFile* over = nullptr;
  std::optional<std::vector<double>> over_values;
  Solution over_sol;
  if (!o.overlay.empty()) {
    try {
      over_sol = Solution::load(o.overlay, o.time != 0.0);
    } catch (const std::exception& e) {
      throw PlotError(fmt::format("--overlay: {}", e.what()));
    }
    over = &over_sol.data();
    if (names_of(over->axes) != names)
      throw PlotError(fmt::format("--overlay {}: its states are ({}), not ({}) as in {}", o.overlay,
                                  fmt::join(names_of(over->axes), ", "), fmt::join(names, ", "), file));
    over_values = values_or_null(over_sol, o.time);
    if (!over_values)
      throw PlotError(fmt::format("--overlay {}: no value stored at t = {:g}; its stored times are {}", o.overlay,
                                  o.time, join_times(over_sol.times())));
    for (std::size_t k = 0; k < d; ++k) {
      const rt::Axis& a = over->axes[k];
      if (fixed[k] && !a.periodic && (point[k] < a.lo - 1e-9 * a.spacing() || point[k] > a.hi + 1e-9 * a.spacing()))
        throw PlotError(fmt::format("--overlay {}: the slice {} = {:g} is outside its axis [{:g}, {:g}]", o.overlay,
                                    a.name, point[k], a.lo, a.hi));
    }
  }

  // Traces.
  std::vector<Trace> traces;
  for (const auto& path : o.traces) {
    try {
      traces.push_back(read_trace_csv(path));
    } catch (const std::exception& e) {
      throw PlotError(fmt::format("--trace: {}", e.what()));
    }
  }
  auto trace_column = [&](const Trace& tr, const std::string& name) -> const std::vector<double>& {
    if (!tr.find(name))
      throw PlotError(fmt::format("--trace {}: no column for the state '{}' (the columns are {})", tr.origin, name,
                                  fmt::join(tr.columns(), ", ")));
    return tr.column(name);
  };

  if (fig.dims == 2) {
    const std::size_t ax = free[0], ay = free[1];
    const rt::Axis &X = axes[ax], &Y = axes[ay];
    fig.xlabel = X.name;
    fig.ylabel = Y.name;
    fig.xlo = X.lo, fig.xhi = X.hi, fig.ylo = Y.lo, fig.yhi = Y.hi;
    fig.value = sample(node_coords(X), node_coords(Y), ax, ay, point, value_of(data, *values));
    const auto& xs = fig.value.xs;
    const auto& ys = fig.value.ys;
    const std::size_t mx = std::clamp(xs.size(), kImageMin, kImageMax);
    const std::size_t my = std::clamp(ys.size(), kImageMin, kImageMax);
    if (mx == xs.size() && my == ys.size())
      fig.image = fig.value;
    else
      fig.image = sample(uniform(X.lo, X.hi, mx), uniform(Y.lo, Y.hi, my), ax, ay, point, value_of(data, *values));
    const auto px = uniform(X.lo, X.hi, std::clamp(xs.size(), kPredMin, kPredMax));
    const auto py = uniform(Y.lo, Y.hi, std::clamp(ys.size(), kPredMin, kPredMax));
    for (const auto& [name, e] : preds) {
      Layer l{name, sample(px, py, ax, ay, point, pred_of(e)), {}, {}, false, {}, {}};
      l.crosses_zero = changes_sign(l.field.v);
      fig.preds.push_back(std::move(l));
    }
    if (over) {
      Layer l{fmt::format("V = 0, {}", stem_of(o.overlay)),
              sample(node_coords(over->axes[ax]), node_coords(over->axes[ay]), ax, ay, point,
                     value_of(*over, *over_values)),
              {}, {}, false, {}, {}};
      l.crosses_zero = changes_sign(l.field.v);
      fig.overlay = std::move(l);
    }
    for (const auto& tr : traces) {
      Layer l{stem_of(tr.origin), {}, trace_column(tr, X.name), trace_column(tr, Y.name), true, {}, {}};
      // off the slice: a fixed state more than a cell from the slice's
      // value (around a periodic axis the short way); such samples are
      // drawn faded, the segments between on and off in both
      const std::size_t n = std::min(l.x.size(), l.y.size());
      std::vector<bool> off(n, false);
      bool any = false;
      for (std::size_t k = 0; k < d; ++k) {
        if (!fixed[k] || !tr.find(names[k])) continue;
        const rt::Axis& a = axes[k];
        const auto& col = tr.column(names[k]);
        const double period = a.hi - a.lo;
        for (std::size_t i = 0; i < n && i < col.size(); ++i) {
          double gap = col[i] - point[k];
          if (a.periodic) gap = std::remainder(gap, period);
          if (std::abs(gap) > a.spacing() * (1 + 1e-9)) off[i] = true, any = true;
        }
      }
      if (any) {
        l.faded_x.assign(n, kNaN);
        l.faded_y.assign(n, kNaN);
        std::vector<double> on_x(n, kNaN), on_y(n, kNaN);
        for (std::size_t i = 0; i < n; ++i) {
          const bool next_differs = i + 1 < n && off[i + 1] != off[i], prev_differs = i > 0 && off[i - 1] != off[i];
          if (off[i] || next_differs || prev_differs) l.faded_x[i] = l.x[i], l.faded_y[i] = l.y[i];
          if (!off[i]) on_x[i] = l.x[i], on_y[i] = l.y[i];
        }
        l.x = std::move(on_x);
        l.y = std::move(on_y);
        l.label += " (faded: off the slice)";
      }
      fig.traces.push_back(std::move(l));
    }
    if (sol.has_error_estimate()) {
      Field band = sample(xs, ys, ax, ay, point, error_at);
      for (std::size_t i = 0; i < band.v.size(); ++i) band.v[i] = std::abs(fig.value.v[i]) - band.v[i];
      fig.band = std::move(band);
    }
    // The colour range: the finite values of the heat map (0 always in it).
    double lo = 0, hi = 0;
    for (double v : fig.image.v)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    for (Field* f : {&fig.value, &fig.image})
      for (double& v : f->v) v = std::isnan(v) ? lo : std::clamp(v, lo, hi);  // +-inf at the ends of the bar
    fig.vmin = lo, fig.vmax = hi;
  } else {
    const std::size_t ax = free[0];
    const rt::Axis& X = axes[ax];
    fig.xlabel = X.name;
    fig.ylabel.assign(1, 'V');  // (not = "V": GCC 12 PR 105651 warns)
    fig.x = node_coords(X);
    std::vector<double> x = point;
    auto V = value_of(data, *values);
    for (double xi : fig.x) {
      x[ax] = xi;
      fig.v.push_back(V(x));
      if (sol.has_error_estimate()) fig.e.push_back(error_at(x));
    }
    for (std::size_t i = 0; i < fig.x.size(); ++i) {
      const double a = fig.v[i];
      if (a == 0.0) fig.zeros.push_back(fig.x[i]);
      if (i + 1 < fig.x.size() && a * fig.v[i + 1] < 0)
        fig.zeros.push_back(fig.x[i] + (fig.x[i + 1] - fig.x[i]) * a / (a - fig.v[i + 1]));
    }
    const auto px = uniform(X.lo, X.hi, std::max(fig.x.size(), kPredMin1d));
    for (const auto& [name, e] : preds) {
      Layer l{name, {}, px, {}, false, {}, {}};
      auto f = pred_of(e);
      for (double xi : px) {
        x[ax] = xi;
        l.y.push_back(f(x));
      }
      l.crosses_zero = changes_sign(l.y);
      fig.preds.push_back(std::move(l));
    }
    if (over) {
      Layer l{fmt::format("V, {}", stem_of(o.overlay)), {}, node_coords(over->axes[ax]), {}, false, {}, {}};
      auto f = value_of(*over, *over_values);
      for (double xi : l.x) {
        x[ax] = xi;
        l.y.push_back(f(x));
      }
      l.crosses_zero = changes_sign(l.y);
      fig.overlay = std::move(l);
    }
    for (const auto& tr : traces) {
      // V along the trace as recorded (column V), else V(., T) at its states.
      Layer l{stem_of(tr.origin), {}, trace_column(tr, X.name), {}, true, {}, {}};
      if (tr.find("V")) {
        l.y = tr.column("V");
      } else {
        for (std::size_t i = 0; i < l.x.size(); ++i) {
          std::vector<double> xi = point;
          for (std::size_t k = 0; k < d; ++k)
            if (tr.find(names[k])) xi[k] = tr.column(names[k])[i];
          xi[ax] = l.x[i];
          l.y.push_back(V(xi));
        }
      }
      fig.traces.push_back(std::move(l));
    }
    fig.xlo = X.lo, fig.xhi = X.hi;
    // The y range: V, the predicates and the traces, 0 included, 5% margins.
    double lo = 0, hi = 0;
    auto widen = [&](const std::vector<double>& ys) {
      for (double y : ys)
        if (std::isfinite(y)) lo = std::min(lo, y), hi = std::max(hi, y);
    };
    widen(fig.v);
    for (std::size_t i = 0; i < fig.e.size(); ++i) widen({fig.v[i] - fig.e[i], fig.v[i] + fig.e[i]});
    for (const auto& l : fig.preds) widen(l.y);
    for (const auto& l : fig.traces) widen(l.y);
    if (fig.overlay) widen(fig.overlay->y);
    if (hi - lo <= 0) lo -= 1, hi += 1;
    fig.ylo = lo - 0.05 * (hi - lo);
    fig.yhi = hi + 0.05 * (hi - lo);
    fig.vmin = lo, fig.vmax = hi;
  }
  return fig;
}

}  // namespace hjc::plot
