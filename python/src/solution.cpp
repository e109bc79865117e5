// hjc.Solution and hjc.load: the value function, evaluated at many points at
// once (numpy in, numpy out), its grid, and zero-copy read-only views of the
// stored snapshots. Every evaluation is hjc::Solution's own (multilinear in
// x, linear in t between snapshots), one row at a time, without the GIL.
// A loaded Solution builds its model and dynamics on first use (mutable
// members): control / disturbance / velocity ask for dynamics() while they
// hold the GIL, so threads evaluating one Solution at once only read.
#include "bindings.hpp"

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <optional>
#include <variant>

namespace hjc::py {

namespace {

using Points = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>;

/// (n, d) or (d,) points of `sol`'s grid; `single` is true for (d,).
struct PointRows {
  const double* data = nullptr;
  std::size_t n = 0, d = 0;
  bool single = false;
};

PointRows rows_of(const Solution& sol, const Points& pts, const char* what = "points") {
  const std::size_t d = sol.axes().size();
  PointRows r;
  r.d = d;
  r.data = pts.data();
  if (pts.ndim() == 1 && static_cast<std::size_t>(pts.shape(0)) == d) {
    r.n = 1;
    r.single = true;
  } else if (pts.ndim() == 2 && static_cast<std::size_t>(pts.shape(1)) == d) {
    r.n = static_cast<std::size_t>(pts.shape(0));
  } else {
    throw pyb::value_error(fmt::format("{} must be an (n, {}) array (axes {}), not of shape {}", what, d,
                                       fmt::join(sol.axis_names(), ", "), shape_text(pts)));
  }
  return r;
}

/// Calls f(row, x) for every row without the GIL; an OutsideGrid names the row.
template <typename F>
void for_rows(const PointRows& r, F&& f) {
  pyb::gil_scoped_release nogil;
  std::vector<double> x(r.d);
  for (std::size_t i = 0; i < r.n; ++i) {
    for (std::size_t k = 0; k < r.d; ++k) x[k] = r.data[i * r.d + k];
    try {
      f(i, x);
    } catch (const rt::OutsideGrid& e) {
      throw rt::OutsideGrid(r.single ? std::string(e.what()) : fmt::format("points[{}]: {}", i, e.what()));
    }
  }
}

/// The `memory` keyword of value / gradient (`hjc eval --memory`): None (the
/// spec's value), a comma-separated str ("" is the empty set) or an iterable
/// of task names -> the memory state's label "{a, b}" (ValueError for a
/// name that is not a task, or a spec without a memory).
std::optional<std::string> memory_label_of(const Solution& sol, const pyb::handle& memory) {
  if (memory.is_none()) return std::nullopt;
  std::vector<std::string> names;
  auto trim = [](std::string v) {
    const auto a = v.find_first_not_of(" \t"), b = v.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : v.substr(a, b - a + 1);
  };
  if (pyb::isinstance<pyb::str>(memory)) {
    const std::string text = memory.cast<std::string>();
    if (!trim(text).empty())
      for (std::size_t pos = 0;;) {
        const std::size_t c = text.find(',', pos);
        names.push_back(trim(text.substr(pos, c == std::string::npos ? std::string::npos : c - pos)));
        if (c == std::string::npos) break;
        pos = c + 1;
      }
  } else {
    try {
      for (auto item : pyb::iter(memory)) names.push_back(pyb::cast<std::string>(item));
    } catch (const pyb::error_already_set&) {
      throw pyb::type_error("memory must be None, a str of task names (comma-separated) or an iterable of them");
    } catch (const pyb::cast_error&) {
      throw pyb::type_error("memory must be None, a str of task names (comma-separated) or an iterable of them");
    }
  }
  return sol.memory_label(names);
}

/// The stage holding memory state `label`'s value at t; none when the set
/// already satisfies the spec (V = +inf there); ValueError when neither.
std::optional<std::size_t> memory_stage(const Solution& sol, const std::string& label, double t) {
  if (auto k = sol.memory_stage_at(label, t)) return k;
  if (sol.memory_done(label)) return std::nullopt;
  throw pyb::value_error(fmt::format("no value of memory state {} is stored at t = {:g} (a task it lacks can no "
                                     "longer be achieved then, or one it holds not yet)",
                                     label, t));
}

/// ValueError unless the solution holds an error estimate.
void require_error_estimate(const Solution& sol) {
  if (!sol.has_error_estimate())
    throw pyb::value_error("this Solution has no error estimate: compile with error_estimate=True (`hjc compile "
                           "--error-estimate`, or `error estimate` in the spec's solve block)");
}

/// V (or, `error`, its error estimate e) at every row; a float for one (d,) point.
pyb::object scalars_at(const Solution& sol, const Points& pts, double t, const pyb::object& memory, bool error) {
  const PointRows r = rows_of(sol, pts);
  const auto label = memory_label_of(sol, memory);
  std::optional<std::size_t> stage;
  if (label) stage = memory_stage(sol, *label, t);
  pyb::array_t<double> out(static_cast<pyb::ssize_t>(r.n));
  double* o = out.mutable_data();
  for_rows(r, [&](std::size_t i, const std::vector<double>& x) {
    if (!label)
      o[i] = error ? sol.error(x, t) : sol.value(x, t);
    else if (stage)
      o[i] = error ? sol.stage_error(*stage, x, t) : sol.stage_value(*stage, x, t);
    else  // the set already satisfies the spec: V = +inf, exactly
      o[i] = error ? 0.0 : std::numeric_limits<double>::infinity();
  });
  if (r.single) return pyb::float_(o[0]);
  return out;
}

pyb::object values_at(const Solution& sol, const Points& pts, double t, const pyb::object& memory, bool with_error) {
  if (!with_error) return scalars_at(sol, pts, t, memory, false);
  require_error_estimate(sol);
  return pyb::make_tuple(scalars_at(sol, pts, t, memory, false), scalars_at(sol, pts, t, memory, true));
}

pyb::object errors_at(const Solution& sol, const Points& pts, double t, const pyb::object& memory) {
  require_error_estimate(sol);
  return scalars_at(sol, pts, t, memory, true);
}

/// Rows of a vector-valued function (gradient, control, ...): (n, width) or (width,).
template <typename F>
pyb::object vectors_at(const Solution& sol, const Points& pts, std::size_t width, F&& f) {
  const PointRows r = rows_of(sol, pts);
  pyb::array_t<double> out(std::vector<pyb::ssize_t>{static_cast<pyb::ssize_t>(r.n), static_cast<pyb::ssize_t>(width)});
  double* o = out.mutable_data();
  for_rows(r, [&](std::size_t i, const std::vector<double>& x) {
    const Eigen::VectorXd v = f(x);
    for (std::size_t k = 0; k < width; ++k) o[i * width + k] = v(static_cast<Eigen::Index>(k));
  });
  if (r.single) return out.reshape({static_cast<pyb::ssize_t>(width)});
  return out;
}

std::size_t node_count(const Solution& sol) {
  std::size_t n = 1;
  for (const auto& a : sol.axes()) n *= a.nodes;
  return n;
}

/// The stored array to view: the answer's snapshot at `time`, or stage k's
/// (`path`: the Solution's file, for messages).
const std::vector<double>& snapshot(const Solution& sol, const std::optional<std::variant<long, std::string>>& stage,
                                    double time, const std::string& path) {
  const auto& data = sol.data();
  auto times_text = [](const std::vector<double>& ts) {
    std::vector<std::string> s;
    for (double t : ts) s.push_back(fmt::format("{:g}", t));
    return fmt::format("{}", fmt::join(s, ", "));
  };
  if (!stage) {
    if (const auto* v = data.values_at(time)) {
      if (v->size() != node_count(sol)) not_in_memory(fmt::format("the answer at t = {:g}", time), path);
      return *v;
    }
    if (!stages_in_memory(sol)) not_in_memory(fmt::format("the answer at t = {:g}", time), path);
    throw pyb::value_error(fmt::format(
        "no stored snapshot of the answer at t = {:g} (stored: {}); value(points, t) interpolates between them", time,
        times_text(sol.times())));
  }
  std::size_t k = 0;
  if (std::holds_alternative<std::string>(*stage)) {
    const auto& name = std::get<std::string>(*stage);
    std::vector<std::string> known;
    bool found = false;
    for (std::size_t i = 0; i < data.stages.size(); ++i) {
      known.push_back(data.stages[i].name);
      if (data.stages[i].name == name && !found) {
        k = i;
        found = true;
      }
    }
    if (!found) throw pyb::key_error(fmt::format("no stage named '{}' (the stages: {})", name, fmt::join(known, ", ")));
  } else {
    long i = std::get<long>(*stage);
    const long n = static_cast<long>(data.stages.size());
    if (i < 0) i += n;
    if (i < 0 || i >= n) throw pyb::index_error(fmt::format("stage {} of {} stages", std::get<long>(*stage), n));
    k = static_cast<std::size_t>(i);
  }
  const auto& st = data.stages[k];
  std::vector<double> ts;
  for (const auto& s : st.snapshots) {
    if (std::abs(s.time - time) <= 1e-9) {
      // hjc.load(path, with_stages=False) keeps the snapshot times, not their values
      if (s.values.size() != node_count(sol)) not_in_memory(fmt::format("stage {} ({}) at t = {:g}", k, st.name, time), path);
      return s.values;
    }
    ts.push_back(s.time);
  }
  throw pyb::value_error(fmt::format("stage {} ({}) stores no snapshot at t = {:g} (stored: {})", k, st.name, time,
                                     ts.empty() ? std::string("none; the file was loaded without stages") : times_text(ts)));
}

pyb::dict stats_dict(const SolveStats& s) {
  pyb::dict d;
  d["stages"] = s.stages;
  d["steps"] = s.steps;
  d["node_updates"] = s.node_updates;
  d["wall_seconds"] = s.wall_seconds;
  d["peak_memory_bytes"] = s.peak_memory_bytes;
  return d;
}

}  // namespace

bool stages_in_memory(const Solution& sol) {
  for (const auto& st : sol.data().stages)
    for (const auto& s : st.snapshots)
      if (s.values.size() != node_count(sol)) return false;
  return true;
}

void not_in_memory(const std::string& what, const std::string& path) {
  throw pyb::value_error(fmt::format(
      "{} has no values in memory: this Solution holds V(., 0) only (hjc.load(path, with_stages=False), or a "
      "compile that wrote its snapshots to the file as it went); {} reads them",
      what, path.empty() ? std::string("hjc.load(path)") : fmt::format("hjc.load('{}')", path)));
}

std::string path_of(const pyb::handle& solution) {
  if (pyb::hasattr(solution, "path") && pyb::isinstance<pyb::str>(solution.attr("path")))
    return solution.attr("path").cast<std::string>();
  return {};
}

void bind_solution(pyb::module_& m) {
  pyb::class_<Solution, std::shared_ptr<Solution>>(m, "Solution", pyb::dynamic_attr(),
                                                   "The value function V(x, t) of a compiled spec (hjc.compile, "
                                                   "hjc.load). Points are rows in the grid's axis order "
                                                   "(Solution.axes).")
      .def("value", &values_at, pyb::arg("points"), pyb::arg("t") = 0.0, pyb::kw_only(),
           pyb::arg("memory") = pyb::none(), pyb::arg("with_error") = false,
           "V at every row of an (n, d) array (a float for one (d,) point), at time t: t = 0 is the answer "
           "V(., 0); other times interpolate linearly between the stored snapshots. Multilinear in x; raises "
           "hjc.OutsideGrid for a point outside the grid.\n\n"
           "memory (a conjunction of reach tasks, docs/memory.md; `hjc eval --memory`): the tasks already "
           "achieved, as a list of task names or a comma-separated str ('' or [] is the empty set): V of that "
           "memory state instead of the spec's value; +inf where that set already satisfies the spec. "
           "ValueError for a name that is not a task, or a spec without a memory.\n\n"
           "with_error=True: the pair (V, e), e the error estimate of each value (error()); ValueError when "
           "the Solution has none.")
      .def("error", &errors_at, pyb::arg("points"), pyb::arg("t") = 0.0, pyb::kw_only(),
           pyb::arg("memory") = pyb::none(),
           "The error estimate e >= 0 of value(points, t) at every row (a float for one point): the largest e "
           "of the grid cell holding the point, the larger of two snapshots' between them (docs/accuracy.md). "
           "|V| <= e: the sign of V is uncertain at this resolution. ValueError when the Solution has no error "
           "estimate (compile with error_estimate=True).")
      .def_property_readonly(
          "error_estimate",
          [](const Solution& s) -> pyb::object {
            if (!s.has_error_estimate()) return pyb::none();
            pyb::dict d;
            d["method"] = s.data().error->method;
            d["order"] = s.data().error->order;
            return d;
          },
          "None, or how the error estimate was made: {'method': ..., 'order': p} (e ~ h^p).")
      .def(
          "gradient",
          [](const Solution& s, const Points& p, double t, const pyb::object& memory) {
            const auto label = memory_label_of(s, memory);
            std::optional<std::size_t> stage;
            if (label) stage = memory_stage(s, *label, t);
            return vectors_at(s, p, s.axes().size(), [&](const std::vector<double>& x) -> Eigen::VectorXd {
              if (!label) return s.gradient(x, t);
              if (stage) return s.stage_gradient(*stage, x, t);
              return Eigen::VectorXd::Zero(static_cast<Eigen::Index>(x.size()));
            });
          },
          pyb::arg("points"), pyb::arg("t") = 0.0, pyb::kw_only(), pyb::arg("memory") = pyb::none(),
          "grad_x V at every row: an (n, d) array (memory: as value()'s; zero where the set satisfies the spec).")
      .def(
          "control",
          [](const Solution& s, const Points& p, double t) {
            return vectors_at(s, p, s.dynamics().nu, [&](const std::vector<double>& x) { return s.control(x, t); });
          },
          pyb::arg("points"), pyb::arg("t") = 0.0,
          "The optimal control u*(x, t) at every row: an (n, nu) array (the stage of the plan acting at t).")
      .def(
          "disturbance",
          [](const Solution& s, const Points& p, double t) {
            return vectors_at(s, p, s.dynamics().nd,
                              [&](const std::vector<double>& x) { return s.disturbance(x, t); });
          },
          pyb::arg("points"), pyb::arg("t") = 0.0, "The worst disturbance d*(x, t) at every row: (n, nd).")
      .def(
          "velocity",
          [](const Solution& s, const Points& p, const Points& u, const Points& d, double t) {
            const PointRows r = rows_of(s, p);
            const auto& dyn = s.dynamics();
            auto width_ok = [&](const Points& a, std::size_t w) {
              return (r.single && a.ndim() == 1 && static_cast<std::size_t>(a.shape(0)) == w) ||
                     (a.ndim() == 2 && static_cast<std::size_t>(a.shape(0)) == r.n &&
                      static_cast<std::size_t>(a.shape(1)) == w);
            };
            if (!width_ok(u, dyn.nu))
              throw pyb::value_error(fmt::format("u must be an ({}, {}) array (one row a point), not of shape {}",
                                                 r.n, dyn.nu, shape_text(u)));
            if (!width_ok(d, dyn.nd))
              throw pyb::value_error(fmt::format("d must be an ({}, {}) array (one row a point), not of shape {}",
                                                 r.n, dyn.nd, shape_text(d)));
            const double* up = u.data();
            const double* dp = d.data();
            std::size_t row = 0;
            return vectors_at(s, p, s.axes().size(), [&](const std::vector<double>& x) {
              const Eigen::VectorXd ui = Eigen::Map<const Eigen::VectorXd>(up + row * dyn.nu, static_cast<Eigen::Index>(dyn.nu));
              const Eigen::VectorXd di = Eigen::Map<const Eigen::VectorXd>(dp + row * dyn.nd, static_cast<Eigen::Index>(dyn.nd));
              ++row;
              return s.velocity(x, ui, di, t);
            });
          },
          pyb::arg("points"), pyb::arg("u"), pyb::arg("d"), pyb::arg("t") = 0.0,
          "x' = f0 + G u + D d at every row (u: (n, nu), d: (n, nd)): an (n, d) array.")
      .def_property_readonly("axes", &Solution::axis_names, "The axis (state) names, in point order.")
      .def_property_readonly(
          "grid",
          [](const Solution& s) {
            pyb::tuple out(s.axes().size());
            for (std::size_t k = 0; k < s.axes().size(); ++k) {
              const auto& a = s.axes()[k];
              pyb::array_t<double> c(static_cast<pyb::ssize_t>(a.nodes));
              double* p = c.mutable_data();
              for (std::size_t i = 0; i < a.nodes; ++i) p[i] = a.coord(i);
              out[k] = c;
            }
            return out;
          },
          "The node coordinates of every axis, a tuple of 1-D arrays (np.meshgrid(*grid, indexing='ij') "
          "matches values()); a periodic axis omits its upper end.")
      .def_property_readonly(
          "shape",
          [](const Solution& s) {
            std::vector<std::size_t> n;
            for (const auto& a : s.axes()) n.push_back(a.nodes);
            return pyb::tuple(pyb::cast(n));
          },
          "Nodes per axis.")
      .def_property_readonly(
          "times", [](const Solution& s) { return pyb::array_t<double>(pyb::cast(s.times())); },
          "Every time at which a value is stored (0 included).")
      .def(
          "values",
          [](pyb::object self, const std::optional<std::variant<long, std::string>>& stage, double time) {
            const auto& sol = self.cast<const Solution&>();
            const std::vector<double>& v = snapshot(sol, stage, time, path_of(self));
            std::vector<pyb::ssize_t> shape, strides;
            for (const auto& a : sol.axes()) shape.push_back(static_cast<pyb::ssize_t>(a.nodes));
            strides.assign(shape.size(), static_cast<pyb::ssize_t>(sizeof(double)));
            for (std::size_t k = shape.size(); k-- > 1;) strides[k - 1] = strides[k] * shape[k];
            pyb::array_t<double> view(shape, strides, v.data(), self);
            view.attr("flags").attr("writeable") = false;
            return view;
          },
          pyb::arg("stage") = pyb::none(), pyb::arg("time") = 0.0,
          "A read-only view (no copy; its base is this Solution) of a stored value array, shaped like the grid: "
          "the answer's V(., time) (stage=None), or stage `stage`'s (index in solve order, or name) at its own "
          "time `time`. Only stored snapshot times (Solution.times, Solution.stages) are views; value() "
          "interpolates between them.")
      .def_property_readonly(
          "stages",
          [](const Solution& s) {
            pyb::list out;
            for (const auto& st : s.data().stages) {
              pyb::dict d;
              d["name"] = st.name;
              d["description"] = st.description;
              d["t0"] = st.t0;
              d["t1"] = st.t1;
              d["bound"] = st.bound;
              d["answer_chain"] = st.answer_chain;
              if (st.converged) {  // a stage of an unbounded window: t1 is inf
                pyb::dict c;
                c["converged_after"] = st.converged->time;
                c["residual"] = st.converged->residual;
                c["largest_change"] = st.converged->largest_change;
                c["zero_set_settled_after"] = st.converged->zero_set_time;
                c["tolerance"] = st.converged->tolerance;
                c["window"] = st.converged->window;
                c["band"] = st.converged->band;
                if (!st.residual.empty()) {  // the change over the last window at each node, shaped as the grid
                  std::vector<pyb::ssize_t> shape;
                  for (const auto& a : s.axes()) shape.push_back(static_cast<pyb::ssize_t>(a.nodes));
                  pyb::array_t<double> r(shape);
                  std::copy(st.residual.begin(), st.residual.end(), r.mutable_data());
                  c["residual_at_nodes"] = r;
                }
                d["converged"] = c;
              } else {
                d["converged"] = pyb::none();
              }
              std::vector<double> ts;
              for (const auto& snap : st.snapshots) ts.push_back(snap.time);
              d["times"] = pyb::array_t<double>(pyb::cast(ts));
              out.append(d);
            }
            return out;
          },
          "Every stage in solve order: name, description, slice t0..t1, bound, answer_chain, snapshot times, "
          "and `converged` (a dict: converged_after, residual, largest_change, zero_set_settled_after, "
          "tolerance, window, band, residual_at_nodes: the change over the last window, shaped as the grid) "
          "for a stage of an unbounded window [t0, inf), else None.")
      .def_property_readonly("spec_name", &Solution::spec_name)
      .def_property_readonly("is_bound", &Solution::is_bound, "True when V is a sound under-approximation.")
      .def_property_readonly("spec_text", [](const Solution& s) { return s.data().spec_text; })
      .def_property_readonly("plan_json", [](const Solution& s) { return s.data().plan_json; })
      .def_property_readonly("settings_json", [](const Solution& s) { return s.data().settings_json; })
      .def_property_readonly("hjc_version", [](const Solution& s) { return s.data().hjc_version; })
      .def_property_readonly("stats", [](const Solution& s) { return stats_dict(s.stats); },
                             "What the solve cost (zeros for a loaded file).")
      .def(
          "save",
          [](const Solution& s, const pyb::handle& path) {
            const std::string p = fspath(path);
            pyb::gil_scoped_release nogil;
            s.save(p);
          },
          pyb::arg("path"), "Writes the .h5 value file (the same as hjc compile's), atomically.")
      .def("__repr__", [](const Solution& s) {
        std::vector<std::string> axes;
        for (const auto& a : s.axes())
          axes.push_back(fmt::format("{} in [{:g}, {:g}] nodes {}{}", a.name, a.lo, a.hi, a.nodes,
                                     a.periodic ? " periodic" : ""));
        return fmt::format("<hjc.Solution {}: {}; {} stage{}, {} stored times{}>", s.spec_name(),
                           fmt::join(axes, ", "), s.data().stages.size(), s.data().stages.size() == 1 ? "" : "s",
                           s.times().size(), s.is_bound() ? ", a sound under-approximation" : "");
      });

  m.def(
      "load",
      [](const pyb::handle& path, bool with_stages) {
        const std::string p = fspath(path);
        std::shared_ptr<Solution> sol;
        {
          pyb::gil_scoped_release nogil;
          sol = std::make_shared<Solution>(Solution::load(p, with_stages));
        }
        pyb::object o = pyb::cast(sol);
        o.attr("path") = p;
        return o;
      },
      pyb::arg("path"), pyb::arg("with_stages") = true,
      "Reads a .h5 value file (hjc compile's, Solution.save's). with_stages=False reads V(., 0) only "
      "(faster for a large file): values(stage=...) and V at other times then raise ValueError.");
}

}  // namespace hjc::py
