// What comes after the value function (behaviour/), from Python: the calls
// `hjc simulate`, `hjc certify` and `hjc monitor` make, with numpy arrays in
// and out.
//   hjc.PlanController: hjc::PlanController (the feedback that follows the
//       plan's stages and hand-overs) with the mode it needs kept in the
//       object: start(x0), then control(x, t) / disturbance(x, t) forward in
//       time, each applying the hand-overs due at (x, t) first;
//   hjc.simulate -> hjc.Simulation: hjc::simulate (RK4, inputs held over each
//       step, the plan's breakpoints) and the spec's robustness on the trace,
//       as `hjc simulate`;
//   hjc.certify -> hjc.Certificate: hjc::certify with the monitor, as
//       `hjc certify` (its threads run without the GIL; Ctrl-C and `stop`
//       are polled between samples);
//   hjc.monitor: hjc::robustness of a spec on a trace (a CSV, a dict of
//       arrays, (t, X), a Simulation), as `hjc monitor`.
// Nothing is reimplemented here: the bindings convert arguments and results.
// A Solution's lazy parts (its model, plan and dynamics) are built while the
// GIL is held, before any call that releases it.
#include "bindings.hpp"

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hjc::py {

namespace {

using Array = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>;

/// The Python PlanController: the C++ controller (stateless) and the mode of
/// the one closed loop it follows.
struct Controller {
  std::shared_ptr<const Solution> solution;
  std::unique_ptr<PlanController> controller;
  ControlMode mode;
  bool started = false;
  bool advanced = false;       // advance() ran at (last_x, last_t)
  double last_t = 0.0;
  std::vector<double> last_x;
  std::vector<ControlEvent> events;
  std::string choice;
};

/// Builds the solution's lazy parts (with the GIL held) and its controller.
std::unique_ptr<PlanController> controller_for(const Solution& sol, double duration = 0.0) {
  (void)sol.model();
  (void)sol.dynamics();
  (void)sol.plan();
  return std::make_unique<PlanController>(sol, duration);
}

/// The controller needs every stage's time history: refuse a Solution that
/// holds V(., 0) only, saying where the rest is (the C++ message would ask
/// for a compile with more snapshots).
std::shared_ptr<Controller> make_controller(std::shared_ptr<const Solution> sol, double duration = 0.0) {
  if (!stages_in_memory(*sol))
    not_in_memory(fmt::format("the plan's stages of {} (the controller follows them)", sol->spec_name()),
                  path_of(pyb::cast(std::const_pointer_cast<Solution>(sol))));
  auto c = std::make_shared<Controller>();
  c->controller = controller_for(*sol, duration);
  c->solution = std::move(sol);
  return c;
}

/// hjc.simulate / hjc.certify take a Solution or a PlanController (whose
/// C++ controller is reused; its Python mode is left alone).
struct Driven {
  std::shared_ptr<const Solution> solution;
  std::shared_ptr<Controller> controller;
};

Driven driven(const pyb::handle& obj, const char* call) {
  if (pyb::isinstance<Controller>(obj)) {
    auto c = obj.cast<std::shared_ptr<Controller>>();
    return {c->solution, c};
  }
  if (pyb::isinstance<Solution>(obj)) {
    auto s = obj.cast<std::shared_ptr<Solution>>();
    return {s, make_controller(s)};
  }
  throw pyb::type_error(fmt::format("{}: expected an hjc.Solution or an hjc.PlanController, not {}", call,
                                    pyb::str(obj.get_type().attr("__name__")).cast<std::string>()));
}

/// One state: a (d,) array-like in axis order, or a dict {axis: value}.
std::vector<double> state_of(const Solution& sol, const pyb::handle& x, const char* what) {
  if (pyb::isinstance<pyb::dict>(x)) {
    std::map<std::string, double> coords;
    for (auto item : x.cast<pyb::dict>()) coords[pyb::str(item.first).cast<std::string>()] = item.second.cast<double>();
    return sol.point(coords);
  }
  Array a = Array::ensure(x);
  if (!a) throw pyb::type_error(fmt::format("{} must be a sequence of numbers or a dict {{axis: value}}", what));
  const std::size_t d = sol.axes().size();
  if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != d)
    throw pyb::value_error(fmt::format("{} must be a ({},) array (axes {}) or a dict {{axis: value}}, not of shape {}",
                                       what, d, fmt::join(sol.axis_names(), ", "), shape_text(a)));
  return {a.data(), a.data() + d};
}

double time_of(double t) {
  if (!std::isfinite(t)) throw pyb::value_error(fmt::format("t = {} is not a finite number", t));
  return t;
}

pyb::array_t<double> vector_array(const Eigen::VectorXd& v) {
  pyb::array_t<double> out(static_cast<pyb::ssize_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out.mutable_data()[i] = v[i];
  return out;
}

pyb::list events_list(const std::vector<ControlEvent>& events, std::size_t from = 0) {
  pyb::list out;
  for (std::size_t i = from; i < events.size(); ++i) {
    pyb::dict e;
    e["t"] = events[i].t;
    e["text"] = events[i].text;
    out.append(e);
  }
  return out;
}

// --- traces from Python ------------------------------------------------------

/// A Trace from named 1-D columns ("t" first); `origin` names it in messages.
Trace trace_from_columns(const std::vector<std::string>& names, const std::vector<Array>& cols,
                         const std::string& origin) {
  if (names.empty() || names[0] != "t")
    throw TraceError(fmt::format("{}: no 't' column (the sample times); the columns are {}", origin,
                                 fmt::join(names, ", ")));
  std::size_t n = 0;
  for (std::size_t k = 0; k < cols.size(); ++k) {
    if (cols[k].ndim() != 1)
      throw TraceError(fmt::format("{}: column '{}' must be a 1-D array, not of shape {}", origin, names[k],
                                   shape_text(cols[k])));
    const auto len = static_cast<std::size_t>(cols[k].shape(0));
    if (k == 0) n = len;
    if (len != n)
      throw TraceError(fmt::format("{}: column '{}' has {} samples, but 't' has {}", origin, names[k], len, n));
  }
  if (n == 0) throw TraceError(fmt::format("{}: the trace has no samples", origin));
  Trace tr(names);
  tr.origin = origin;
  std::vector<double> row(names.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < cols.size(); ++k) row[k] = cols[k].data()[i];
    try {
      tr.append(row);
    } catch (const TraceError& e) {
      throw TraceError(fmt::format("{}: sample {}: {}", origin, i, e.what()));
    }
  }
  return tr;
}

Array column_of(const pyb::handle& v, const std::string& origin, const std::string& name) {
  Array a = Array::ensure(v);
  if (!a) throw TraceError(fmt::format("{}: column '{}' is not an array of numbers", origin, name));
  return a;
}

/// {"t": ..., name: ...}: "t" first, the other columns in the dict's order.
Trace trace_from_dict(const pyb::dict& d, const std::string& origin) {
  std::vector<std::string> names{"t"};
  std::vector<Array> cols;
  bool has_t = false;
  for (auto item : d)
    if (pyb::str(item.first).cast<std::string>() == "t") {
      cols.push_back(column_of(item.second, origin, "t"));
      has_t = true;
    }
  std::vector<std::string> all;
  for (auto item : d) all.push_back(pyb::str(item.first).cast<std::string>());
  if (!has_t)
    throw TraceError(fmt::format("{}: no 't' column (the sample times); the columns are {}", origin,
                                 fmt::join(all, ", ")));
  for (auto item : d) {
    const std::string name = pyb::str(item.first).cast<std::string>();
    if (name == "t") continue;
    names.push_back(name);
    cols.push_back(column_of(item.second, origin, name));
  }
  return trace_from_columns(names, cols, origin);
}

/// (t, X): n times and an (n, k) array (a (n,) array when k = 1) whose
/// columns are `names`.
Trace trace_from_pair(const pyb::handle& t, const pyb::handle& x, const std::vector<std::string>& names,
                      const std::string& origin, const std::string& what) {
  Array ta = column_of(t, origin, "t");
  Array xa = Array::ensure(x);
  if (!xa) throw TraceError(fmt::format("{}: {} is not an array of numbers", origin, what));
  const std::size_t k = names.size();
  const bool one = xa.ndim() == 1 && k == 1;
  if (!one && !(xa.ndim() == 2 && static_cast<std::size_t>(xa.shape(1)) == k))
    throw TraceError(fmt::format("{}: {} must be an (n, {}) array (columns {}), not of shape {}", origin, what, k,
                                 fmt::join(names, ", "), shape_text(xa)));
  const auto n = static_cast<std::size_t>(xa.shape(0));
  std::vector<std::string> cols_names{"t"};
  cols_names.insert(cols_names.end(), names.begin(), names.end());
  std::vector<Array> cols{ta};
  for (std::size_t j = 0; j < k; ++j) {
    Array c(static_cast<pyb::ssize_t>(n));
    for (std::size_t i = 0; i < n; ++i) c.mutable_data()[i] = xa.data()[i * k + j];
    cols.push_back(c);
  }
  return trace_from_columns(cols_names, cols, origin);
}

// --- hjc.Simulation --------------------------------------------------------

struct SimulationResult {
  Simulation sim;
  double robustness = 0.0;
  std::string spec, disturbance;
  std::vector<std::string> axes;
  std::vector<double> x0;
  pyb::object t, x, u, d, value, stage;
  pyb::dict trace;  // column -> 1-D array
};

pyb::array readonly(pyb::array a) {
  a.attr("flags").attr("writeable") = false;
  return a;
}

/// Columns [first, first + width) of the trace as an (n, width) array.
pyb::array columns_array(const Trace& tr, std::size_t first, std::size_t width) {
  const std::size_t n = tr.samples();
  pyb::array_t<double> out(std::vector<pyb::ssize_t>{static_cast<pyb::ssize_t>(n), static_cast<pyb::ssize_t>(width)});
  double* o = out.mutable_data();
  for (std::size_t j = 0; j < width; ++j) {
    const auto& c = tr.column(first + j);
    for (std::size_t i = 0; i < n; ++i) o[i * width + j] = c[i];
  }
  return readonly(out);
}

pyb::array column_array(const Trace& tr, std::size_t c) {
  const auto& v = tr.column(c);
  pyb::array_t<double> out(static_cast<pyb::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return readonly(out);
}

std::shared_ptr<SimulationResult> simulation_result(Simulation sim, double rob, const Solution& sol,
                                                    const SimulationOptions& opts, const std::vector<double>& x0) {
  auto r = std::make_shared<SimulationResult>();
  r->robustness = rob;
  r->spec = sol.spec_name();
  r->disturbance = opts.disturbance.describe();
  r->axes = sol.axis_names();
  r->x0 = x0;
  const Trace& tr = sim.trace;
  const std::size_t n = sol.axes().size(), nu = sol.dynamics().nu, nd = sol.dynamics().nd;
  // columns: t, the states, u[i], d[k], V, stage (trace_columns)
  r->t = column_array(tr, 0);
  r->x = columns_array(tr, 1, n);
  r->u = columns_array(tr, 1 + n, nu);
  r->d = columns_array(tr, 1 + n + nu, nd);
  r->value = column_array(tr, 1 + n + nu + nd);
  {
    const auto& st = tr.column(2 + n + nu + nd);
    pyb::array_t<long> s(static_cast<pyb::ssize_t>(st.size()));
    for (std::size_t i = 0; i < st.size(); ++i) s.mutable_data()[i] = static_cast<long>(st[i]);
    r->stage = readonly(s);
  }
  for (std::size_t c = 0; c < tr.columns().size(); ++c) r->trace[pyb::str(tr.columns()[c])] = column_array(tr, c);
  r->sim = std::move(sim);
  return r;
}

/// disturbance=: the CLI's words ("worst", "zero", "random", "random:SEED",
/// "FILE.csv"), an os.PathLike CSV, {"t": ..., "d[0]": ...} or (t, D).
DisturbancePolicy disturbance_of(const Solution& sol, const pyb::handle& d) {
  DisturbancePolicy p;
  if (pyb::isinstance<pyb::str>(d)) {
    const std::string text = d.cast<std::string>();
    check_no_nul(text, "disturbance");
    try {
      return DisturbancePolicy::parse(text);
    } catch (const std::invalid_argument& e) {
      std::string m = e.what();
      if (m.rfind("--disturbance ", 0) == 0) m = "disturbance=" + m.substr(14);
      throw pyb::value_error(m + " (or an os.PathLike CSV, a dict of arrays {'t': ..., 'd[0]': ...}, or (t, D))");
    }
  }
  p.kind = DisturbancePolicy::Kind::file;
  if (pyb::hasattr(d, "__fspath__")) {
    p.file = read_trace_csv(fspath(d));
    return p;
  }
  std::vector<std::string> names;
  for (std::size_t k = 0; k < sol.dynamics().nd; ++k) names.push_back(fmt::format("d[{}]", k));
  if (pyb::isinstance<pyb::dict>(d)) {
    p.file = trace_from_dict(d.cast<pyb::dict>(), "disturbance");
    return p;
  }
  if ((pyb::isinstance<pyb::tuple>(d) || pyb::isinstance<pyb::list>(d)) && pyb::len(d) == 2) {
    auto seq = pyb::reinterpret_borrow<pyb::sequence>(d);
    p.file = trace_from_pair(seq[0], seq[1], names, "disturbance", "D");
    return p;
  }
  throw pyb::type_error(
      "disturbance must be 'worst', 'zero', 'random[:SEED]', a CSV path, a dict of arrays {'t': ..., 'd[0]': ...} "
      "or a pair (t, D)");
}

pyb::object simulate_py(const pyb::handle& target, const pyb::handle& x0, const pyb::handle& disturbance,
                        const std::optional<double>& dt, const pyb::handle& output) {
  Driven dr = driven(target, "simulate");
  const Solution& sol = *dr.solution;
  SimulationOptions opts;
  if (dt) {
    if (!(*dt > 0.0) || !std::isfinite(*dt))
      throw pyb::value_error(fmt::format("dt must be a positive step, not {}", *dt));
    opts.dt = *dt;
  }
  const std::vector<double> x = state_of(sol, x0, "x0");
  opts.disturbance = disturbance_of(sol, disturbance);
  const std::string out = output.is_none() ? std::string() : fspath(output);
  const PlanController& controller = *dr.controller->controller;
  Simulation sim;
  double rob = 0.0;
  {
    pyb::gil_scoped_release nogil;
    sim = simulate(controller, x, opts);
    rob = robustness(sol.model(), sol.spec_name(), sim.trace);
    if (!out.empty()) write_trace_csv(out, sim.trace);
  }
  return pyb::cast(simulation_result(std::move(sim), rob, sol, opts, x));
}

// --- hjc.Certificate -------------------------------------------------------

struct CertificateResult {
  Certificate c;
  double margin = 0.0;
  bool error_margin = false;  // each state's error estimate was its margin
  std::uint64_t seed = 1;
  std::size_t random = 3;
  std::size_t requested = 0;
  double dt = 0.0;
  std::string spec;
  std::vector<std::string> axes;
};

/// What certify's callbacks share with the call (touched with the GIL held).
struct CertifyCallbacks {
  pyb::object progress, stop;
  bool failed = false, cancelled = false;
  std::exception_ptr error;
};

template <typename F>
void with_gil(CertifyCallbacks& cb, F&& f) {
  pyb::gil_scoped_acquire gil;
  try {
    f();
  } catch (...) {
    if (!cb.error) cb.error = std::current_exception();
    cb.failed = true;
  }
}

pyb::object certify_py(const pyb::handle& target, long samples, const std::optional<double>& margin_given,
                       std::uint64_t seed, long random, const std::optional<double>& dt, int threads, long keep,
                       pyb::object progress, pyb::object stop) {
  if (samples < 1) throw pyb::value_error(fmt::format("samples: needs at least 1, not {}", samples));
  const double margin = margin_given.value_or(0.0);
  if (!(margin >= 0.0) || !std::isfinite(margin))
    throw pyb::value_error(fmt::format("margin must be a number >= 0, not {}", margin));
  if (random < 0) throw pyb::value_error(fmt::format("random: {} is negative", random));
  if (threads < 0) throw pyb::value_error(fmt::format("threads: {} is negative (0: every core)", threads));
  if (keep < 0) throw pyb::value_error(fmt::format("keep: {} is negative", keep));
  if (dt && (!(*dt > 0.0) || !std::isfinite(*dt)))
    throw pyb::value_error(fmt::format("dt must be a positive step, not {}", *dt));
  if (!progress.is_none() && !PyCallable_Check(progress.ptr())) throw pyb::type_error("progress must be callable");
  if (!stop.is_none() && !PyCallable_Check(stop.ptr())) throw pyb::type_error("stop must be callable");
  Driven dr = driven(target, "certify");
  const Solution& sol = *dr.solution;
  const PlanController& controller = *dr.controller->controller;

  CertifyOptions opts;
  opts.samples = static_cast<std::size_t>(samples);
  opts.margin = margin;
  opts.error_margin = !margin_given && sol.has_error_estimate();  // as `hjc certify` without --margin
  opts.seed = seed;
  opts.random_disturbances = static_cast<std::size_t>(random);
  opts.dt = dt.value_or(0.0);
  opts.threads = threads;
  opts.keep = static_cast<std::size_t>(keep);
  CertifyCallbacks cb;
  cb.progress = std::move(progress);
  cb.stop = std::move(stop);
  opts.progress = [&cb](std::size_t done, std::size_t total) {
    if (cb.progress.is_none() || cb.failed) return;
    with_gil(cb, [&] { cb.progress(done, total); });
  };
  opts.stop_requested = [&cb] {
    if (cb.failed || cb.cancelled) return true;
    with_gil(cb, [&] {
      if (PyErr_CheckSignals() != 0) throw pyb::error_already_set();
      if (!cb.stop.is_none() && pyb::bool_(cb.stop())) cb.cancelled = true;
    });
    return cb.failed || cb.cancelled;
  };
  const Model& model = sol.model();
  const std::string spec = sol.spec_name();
  auto r = std::make_shared<CertificateResult>();
  {
    pyb::gil_scoped_release nogil;
    r->c = certify(controller, [&](const Trace& tr) { return robustness(model, spec, tr); }, opts);
    r->dt = opts.dt > 0.0 ? opts.dt : cfl_step(controller);
  }
  if (cb.error) std::rethrow_exception(cb.error);  // KeyboardInterrupt, or a callback's exception
  r->margin = margin;
  r->error_margin = opts.error_margin;
  r->seed = seed;
  r->random = opts.random_disturbances;
  r->requested = opts.samples;
  r->spec = spec;
  r->axes = sol.axis_names();
  return pyb::cast(r);
}

// --- hjc.monitor -----------------------------------------------------------

double monitor_py(const pyb::handle& source, const pyb::handle& trace, const std::optional<std::string>& spec,
                  double time) {
  std::shared_ptr<const Model> model;
  std::shared_ptr<const Solution> keep;
  std::string name;
  if (pyb::isinstance<Solution>(source)) {
    keep = source.cast<std::shared_ptr<Solution>>();
    model = std::shared_ptr<const Model>(keep, &keep->model());  // aliasing: the Solution owns its model
    name = spec.value_or(keep->spec_name());
  } else {
    model = model_of(source);
    name = spec ? *spec : default_spec(*model);
  }
  const SpecIR& s = spec_named(*model, name);
  const std::vector<std::string> states = state_names(model->system);
  Trace tr;
  if (pyb::isinstance<SimulationResult>(trace)) {
    tr = trace.cast<std::shared_ptr<SimulationResult>>()->sim.trace;
  } else if (pyb::isinstance<pyb::str>(trace) || pyb::hasattr(trace, "__fspath__")) {
    tr = read_trace_csv(fspath(trace));
  } else if (pyb::isinstance<pyb::dict>(trace)) {
    tr = trace_from_dict(trace.cast<pyb::dict>(), "trace");
  } else if ((pyb::isinstance<pyb::tuple>(trace) || pyb::isinstance<pyb::list>(trace)) && pyb::len(trace) == 2) {
    auto seq = pyb::reinterpret_borrow<pyb::sequence>(trace);
    tr = trace_from_pair(seq[0], seq[1], states, "trace", "X");
  } else {
    throw pyb::type_error(
        "trace must be a CSV path, a dict of arrays {'t': ..., state: ...}, a pair (t, X) with X (n, d) in the "
        "system's state order, or an hjc.Simulation");
  }
  pyb::gil_scoped_release nogil;
  return robustness(s.formula, states, tr, time);
}

std::string point_text(const std::vector<std::string>& axes, const std::vector<double>& x) {
  std::vector<std::string> parts;
  for (std::size_t k = 0; k < x.size() && k < axes.size(); ++k) parts.push_back(fmt::format("{} = {:g}", axes[k], x[k]));
  return fmt::format("{}", fmt::join(parts, ", "));
}

// --- hjc.PlanController ----------------------------------------------------

/// Starts the loop at x0 (t = 0): the mode, the choice at a max; forgets
/// the events.
pyb::object start(Controller& c, const std::vector<double>& x0) {
  c.choice.clear();
  c.events.clear();
  c.mode = c.controller->start(x0, &c.choice);
  c.started = true;
  c.advanced = false;
  c.last_t = 0.0;
  c.last_x = x0;
  return c.choice.empty() ? pyb::object(pyb::none()) : pyb::object(pyb::str(c.choice));
}

/// The hand-overs due at (x, t), once per (x, t); the first call starts the loop at x.
void step_to(Controller& c, const std::vector<double>& x, double t) {
  time_of(t);
  if (!c.started) start(c, x);
  if (t < c.last_t - 1e-12)
    throw pyb::value_error(fmt::format("t = {:g} is before t = {:g}, the latest time the controller was asked "
                                       "about: it follows the plan forward in time (start(x0) starts over)",
                                       t, c.last_t));
  if (c.advanced && t == c.last_t && x == c.last_x) return;
  c.controller->advance(c.mode, x, t, &c.events);
  c.advanced = true;
  c.last_t = t;
  c.last_x = x;
}

}  // namespace

void bind_behaviour(pyb::module_& m) {
  pyb::class_<Controller, std::shared_ptr<Controller>>(
      m, "PlanController",
      R"(The optimal feedback of a compiled spec across its plan (behaviour/controller.hpp, docs/simulate.md):
u*(x, t) of the stage the plan says acts, with the hand-overs hjc simulate makes: the commitment to a
branch of a max at the start, targets reached (a nested target, the W of reach-always-avoid, a memory
state's task achieved), slice ends. It follows one closed loop: start(x0), then control(x, t) (and
disturbance, value) at times that do not go back; each call first applies the hand-overs due at
(x, t). The first call starts the loop at its x when start() was not called.

    ctl = hjc.PlanController(sol)
    ctl.start([3.0, 3.0])
    u = ctl.control(x, t)           # (nu,): the control to hold over the next step
    ctl.events                       # [{'t': ..., 'text': ...}, ...]: the hand-overs so far)")
      .def(pyb::init([](std::shared_ptr<Solution> sol, double duration) {
             return make_controller(std::move(sol), duration);
           }),
           pyb::arg("solution"), pyb::arg("duration") = 0.0,
           "Re-plans the spec `solution` was compiled from (a loaded file's spec text) and checks the plan "
           "against its stages; ValueError when they differ or the solution has no spec. `duration` > 0: "
           "follow the plan on [0, duration] (for a spec with an unbounded window the default is its finite "
           "part plus the time its stages took to converge).")
      .def_property_readonly("solution", [](const Controller& c) { return std::const_pointer_cast<Solution>(c.solution); })
      .def_property_readonly("plan", [](const Controller& c) { return std::make_shared<Plan>(c.controller->plan()); },
                             "The plan followed (a copy).")
      .def_property_readonly("horizon", [](const Controller& c) { return c.controller->horizon(); },
                             "The spec's horizon (or the duration asked for): where the closed loop ends.")
      .def_property_readonly(
          "breakpoints",
          [](const Controller& c) { return pyb::array_t<double>(pyb::cast(c.controller->breakpoints())); },
          "Every time a stage starts or ends, in [0, horizon].")
      .def(
          "start",
          [](Controller& c, const pyb::handle& x0) { return start(c, state_of(*c.solution, x0, "x0")); },
          pyb::arg("x0"),
          "Starts the closed loop at x0 (t = 0; a (d,) array or {axis: value}), forgetting any earlier one. "
          "Returns the sentence saying which branch of a max the controller committed to, or None.")
      .def(
          "advance",
          [](Controller& c, const pyb::handle& x, double t) {
            const std::size_t before = c.started ? c.events.size() : 0;
            step_to(c, state_of(*c.solution, x, "x"), t);
            return events_list(c.events, before);
          },
          pyb::arg("x"), pyb::arg("t"), "Applies the hand-overs due at (x, t); returns the events they made.")
      .def(
          "control",
          [](Controller& c, const pyb::handle& x, double t) {
            const auto xs = state_of(*c.solution, x, "x");
            step_to(c, xs, t);
            return vector_array(c.controller->control(c.mode, xs, t));
          },
          pyb::arg("x"), pyb::arg("t"),
          "u*(x, t) of the acting stage, after the hand-overs due at (x, t): a (nu,) array (the centre of U "
          "once nothing is left to achieve).")
      .def(
          "disturbance",
          [](Controller& c, const pyb::handle& x, double t) {
            const auto xs = state_of(*c.solution, x, "x");
            step_to(c, xs, t);
            return vector_array(c.controller->disturbance(c.mode, xs, t));
          },
          pyb::arg("x"), pyb::arg("t"), "d*(x, t), the worst disturbance of the acting stage: a (nd,) array.")
      .def(
          "worst_disturbance",
          [](Controller& c, const pyb::handle& x, double t, const Array& u, double h) {
            const auto xs = state_of(*c.solution, x, "x");
            const std::size_t nu = c.solution->dynamics().nu;
            if (u.ndim() != 1 || static_cast<std::size_t>(u.shape(0)) != nu)
              throw pyb::value_error(fmt::format("u must be a ({},) array, not of shape {}", nu, shape_text(u)));
            step_to(c, xs, t);
            const Eigen::VectorXd uv = Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(nu));
            return vector_array(c.controller->worst_disturbance(c.mode, xs, t, uv, h));
          },
          pyb::arg("x"), pyb::arg("t"), pyb::arg("u"), pyb::arg("h"),
          "The worst case for a loop that holds u over the next step h (what hjc simulate's 'worst' uses): "
          "among d*(x, t) and D's extreme points, the one whose Euler step has the smallest V at t + h.")
      .def(
          "value",
          [](Controller& c, const pyb::handle& x, double t) {
            const auto xs = state_of(*c.solution, x, "x");
            step_to(c, xs, t);
            return c.controller->value(c.mode, xs, t);
          },
          pyb::arg("x"), pyb::arg("t"), "V of the acting stage at (x, t); NaN when none runs.")
      .def_property_readonly(
          "tasks",
          [](const Controller& c) {
            pyb::list out;
            for (const auto& task : c.mode.tasks) {
              pyb::dict d;
              d["stage"] = task.stage;
              d["start"] = task.start;
              d["finished"] = task.finished;
              out.append(d);
            }
            return out;
          },
          "The stages followed now: stage (0-based, solve order), start (its clock: tau = t - start), finished.")
      .def_property_readonly("events", [](const Controller& c) { return events_list(c.events); },
                             "The hand-overs since start(): a list of {'t': float, 'text': str}.")
      .def_property_readonly(
          "choice",
          [](const Controller& c) { return c.choice.empty() ? pyb::object(pyb::none()) : pyb::object(pyb::str(c.choice)); },
          "The branch of a max committed to at the start (None: none to choose).")
      .def_property_readonly("started", [](const Controller& c) { return c.started; })
      .def_property_readonly("done", [](const Controller& c) { return c.started && c.mode.tasks.empty(); },
                             "True once nothing is left to achieve (succeeded, or ended).")
      .def("__repr__", [](const Controller& c) {
        return fmt::format("<hjc.PlanController {}: {} stage{}, horizon {:g}; {}>", c.solution->spec_name(),
                           c.controller->plan().stages.size(), c.controller->plan().stages.size() == 1 ? "" : "s",
                           c.controller->horizon(),
                           !c.started ? std::string("not started")
                                      : fmt::format("at t = {:g}, {} task{}, {} event{}", c.last_t,
                                                    c.mode.tasks.size(), c.mode.tasks.size() == 1 ? "" : "s",
                                                    c.events.size(), c.events.size() == 1 ? "" : "s"));
      });

  pyb::class_<SimulationResult, std::shared_ptr<SimulationResult>>(
      m, "Simulation",
      "A closed loop from hjc.simulate: the trace as arrays (t, x, u, d, value, stage), its events, and the "
      "spec's robustness on it.")
      .def_property_readonly("t", [](const SimulationResult& r) { return r.t; }, "Sample times, (n,).")
      .def_property_readonly("x", [](const SimulationResult& r) { return r.x; }, "The states, (n, d) (axis order).")
      .def_property_readonly("u", [](const SimulationResult& r) { return r.u; },
                             "The control held from each sample to the next, (n, nu).")
      .def_property_readonly("d", [](const SimulationResult& r) { return r.d; }, "The disturbance, (n, nd).")
      .def_property_readonly("value", [](const SimulationResult& r) { return r.value; },
                             "V of the acting stage at each sample, (n,) (NaN when none acts).")
      .def_property_readonly("stage", [](const SimulationResult& r) { return r.stage; },
                             "The acting stage at each sample, (n,) ints: its number in `hjc plan` (1-based); 0 "
                             "when none acts.")
      .def_property_readonly("trace", [](const SimulationResult& r) { return r.trace; },
                             "Every column by name, as the CSV holds it (t, the states, u[i], d[k], V, stage): "
                             "what hjc.monitor takes.")
      .def_property_readonly("columns", [](const SimulationResult& r) { return r.sim.trace.columns(); })
      .def_property_readonly("events", [](const SimulationResult& r) { return events_list(r.sim.events); },
                             "Hand-overs (and leaving the grid), in time order: a list of {'t': float, 'text': str}.")
      .def_property_readonly(
          "choice",
          [](const SimulationResult& r) {
            return r.sim.choice.empty() ? pyb::object(pyb::none()) : pyb::object(pyb::str(r.sim.choice));
          },
          "The branch of a max the controller committed to at the start (None: none to choose).")
      .def_property_readonly("robustness", [](const SimulationResult& r) { return r.robustness; },
                             "The spec's robustness on the trace at t = 0 (hjc.monitor).")
      .def_property_readonly("satisfied", [](const SimulationResult& r) { return r.robustness > 0.0; })
      .def_property_readonly("value_at_start", [](const SimulationResult& r) { return r.sim.value_at_start; },
                             "The answer V(x0, 0).")
      .def_property_readonly("dt", [](const SimulationResult& r) { return r.sim.dt; }, "The step used.")
      .def_property_readonly("left_grid", [](const SimulationResult& r) { return r.sim.left_grid; },
                             "The state left the grid's box (V beyond it: the edge's minus the distance).")
      .def_property_readonly("spec", [](const SimulationResult& r) { return r.spec; })
      .def_property_readonly("disturbance", [](const SimulationResult& r) { return r.disturbance; },
                             "The disturbance policy, as hjc simulate names it ('worst', 'random:7', a file).")
      .def_property_readonly("axes", [](const SimulationResult& r) { return r.axes; })
      .def(
          "to_csv",
          [](const SimulationResult& r, const pyb::handle& path) -> pyb::object {
            if (path.is_none()) return pyb::str(to_csv(r.sim.trace));
            const std::string p = fspath(path);
            {
              pyb::gil_scoped_release nogil;
              write_trace_csv(p, r.sim.trace);
            }
            return pyb::none();
          },
          pyb::arg("path") = pyb::none(),
          "The trace CSV of `hjc simulate -o` (docs/traces.md): written to `path` atomically, or returned as text "
          "when path is None.")
      .def("__len__", [](const SimulationResult& r) { return r.sim.trace.samples(); })
      .def("__repr__", [](const SimulationResult& r) {
        const auto& ts = r.sim.trace.time();
        return fmt::format("<hjc.Simulation {} from {}: {} samples to t = {:g}, disturbance {}, {} event{}; "
                           "robustness {:.4g} ({})>",
                           r.spec, point_text(r.axes, r.x0), ts.size(), ts.empty() ? 0.0 : ts.back(), r.disturbance,
                           r.sim.events.size(), r.sim.events.size() == 1 ? "" : "s", r.robustness,
                           r.robustness > 0 ? "satisfied" : r.robustness < 0 ? "violated" : "on the boundary");
      });

  pyb::class_<CertificateResult, std::shared_ptr<CertificateResult>>(
      m, "Certificate",
      "What hjc.certify found: of the random starts with V > margin, how many every trace satisfied; of those "
      "with V < -margin, how many the worst case falsified; the counterexamples.")
      .def_property_readonly("samples", [](const CertificateResult& r) { return r.c.samples; },
                             "Initial states run (fewer than asked when stopped).")
      .def_property_readonly("positive", [](const CertificateResult& r) { return r.c.positive; }, "States with V > margin.")
      .def_property_readonly("satisfied", [](const CertificateResult& r) { return r.c.satisfied; },
                             "Of the positive, those every trace satisfied.")
      .def_property_readonly("negative", [](const CertificateResult& r) { return r.c.negative; }, "States with V < -margin.")
      .def_property_readonly("falsified", [](const CertificateResult& r) { return r.c.falsified; },
                             "Of the negative, those the worst case violated.")
      .def_property_readonly("undecided", [](const CertificateResult& r) { return r.c.uncertain; },
                             "States with |V| <= margin (not counted): with the error estimate as the margin, "
                             "those whose sign is uncertain at this resolution.")
      .def_property_readonly("traces", [](const CertificateResult& r) { return r.c.traces; })
      .def_property_readonly("passed",
                             [](const CertificateResult& r) {
                               return r.c.satisfied == r.c.positive && r.c.falsified == r.c.negative;
                             },
                             "No trace contradicted V's sign.")
      .def_property_readonly(
          "counterexamples",
          [](const CertificateResult& r) {
            pyb::list out;
            for (const auto& ce : r.c.counterexamples) {
              pyb::dict d;
              d["state"] = pyb::array_t<double>(pyb::cast(ce.state));
              pyb::dict point;
              for (std::size_t k = 0; k < ce.state.size() && k < r.axes.size(); ++k) point[pyb::str(r.axes[k])] = ce.state[k];
              d["point"] = point;
              d["value"] = ce.value;
              d["disturbance"] = ce.disturbance;
              d["robustness"] = ce.robustness;
              d["claimed_satisfiable"] = ce.claimed_satisfiable;
              d["margin"] = ce.margin;
              d["claim"] = r.error_margin ? (ce.claimed_satisfiable ? "V > e" : "V < -e")
                                          : (ce.claimed_satisfiable ? "V > margin" : "V < -margin");
              out.append(d);
            }
            return out;
          },
          "The traces that contradict V (at most `keep`), the worst first: violations of V > margin, then "
          "satisfactions of V < -margin; each {'state', 'point', 'value', 'disturbance', 'robustness', "
          "'claimed_satisfiable', 'margin' (the margin at the state: e there with error_margin), 'claim'}.")
      .def_property_readonly(
          "failing",
          [](const CertificateResult& r) {
            const std::size_t k = r.c.counterexamples.size(), d = r.axes.size();
            pyb::array_t<double> out(std::vector<pyb::ssize_t>{static_cast<pyb::ssize_t>(k), static_cast<pyb::ssize_t>(d)});
            for (std::size_t i = 0; i < k; ++i)
              for (std::size_t j = 0; j < d; ++j) out.mutable_data()[i * d + j] = r.c.counterexamples[i].state[j];
            return out;
          },
          "The counterexamples' initial states, a (k, d) array (axis order).")
      .def_property_readonly("seconds", [](const CertificateResult& r) { return r.c.seconds; })
      .def_property_readonly("stopped", [](const CertificateResult& r) { return r.c.stopped; },
                             "The stop callable ended it early: the counts cover the samples that ran.")
      .def_property_readonly("margin", [](const CertificateResult& r) { return r.margin; },
                             "The fixed margin (0 when error_margin)")
      .def_property_readonly("error_margin", [](const CertificateResult& r) { return r.error_margin; },
                             "Each state's error estimate e was its margin (a Solution with an error estimate "
                             "and no margin given).")
      .def_property_readonly("seed", [](const CertificateResult& r) { return r.seed; })
      .def_property_readonly("random", [](const CertificateResult& r) { return r.random; },
                             "Random disturbances per state, besides the worst case.")
      .def_property_readonly("dt", [](const CertificateResult& r) { return r.dt; }, "The simulation step used.")
      .def_property_readonly("spec", [](const CertificateResult& r) { return r.spec; })
      .def("__repr__", [](const CertificateResult& r) {
        const std::string bar = r.error_margin ? std::string("e") : fmt::format("{:g}", r.margin);
        return fmt::format("<hjc.Certificate {}: {} samples{}; V > {}: {} of {} satisfied; V < -{}: {} of {} "
                           "falsified; {} counterexample{}>",
                           r.spec, r.c.samples, r.c.stopped ? fmt::format(" (stopped, of {})", r.requested) : "",
                           bar, r.c.satisfied, r.c.positive, bar, r.c.falsified, r.c.negative,
                           r.c.counterexamples.size(), r.c.counterexamples.size() == 1 ? "" : "s");
      });

  m.def("simulate", &simulate_py, pyb::arg("solution"), pyb::arg("x0"), pyb::kw_only(),
        pyb::arg("disturbance") = "worst", pyb::arg("dt") = pyb::none(), pyb::arg("output") = pyb::none(),
        R"(The closed loop of a compiled spec from x0, as `hjc simulate` runs it (behaviour/simulate.hpp,
docs/simulate.md): the plan-following controller (hjc.PlanController) from t = 0 to the spec's
horizon, the control and disturbance chosen at each sample and held over the step, the state
integrated with RK4; steps uniform between the plan's breakpoints. Returns an hjc.Simulation: the
trace as arrays (t, x, u, d, value, stage), the events (hand-overs) and the spec's robustness.
  solution: an hjc.Solution, or an hjc.PlanController (reused: no re-planning)
  x0: the start, a (d,) array in axis order or {axis: value} (`--from`), inside the grid's box
  disturbance (`--disturbance`): 'worst' (default: the worst case for a held control), 'zero',
    'random' / 'random:SEED' (uniform in D, held for each step), or a recorded one: a CSV path
    (columns t, d[0], ...), a dict of arrays {'t': ..., 'd[0]': ...} or a pair (t, D) with D (n, nd),
    each held from its sample to the next
  dt (`--dt`): the step; None: the grid's CFL step
  output (`-o`): also write the trace CSV there
The loop runs without the GIL. Raises ValueError (a start outside the grid, a bad option),
hjc.TraceError (a recorded disturbance that misses a column, leaves D or starts after 0).)");

  m.def("certify", &certify_py, pyb::arg("solution"), pyb::kw_only(), pyb::arg("samples") = 200,
        pyb::arg("margin") = pyb::none(), pyb::arg("seed") = 1, pyb::arg("random") = 3, pyb::arg("dt") = pyb::none(),
        pyb::arg("threads") = 0, pyb::arg("keep") = 10, pyb::arg("progress") = pyb::none(),
        pyb::arg("stop") = pyb::none(),
        R"(Monte-Carlo certification of a compiled value against its spec, as `hjc certify`
(behaviour/certify.hpp): `samples` initial states uniform on the grid's box; from each, the
closed loop under the worst case and `random` random disturbances, each trace monitored. States
with V > margin count as satisfied when every trace satisfies the spec, states with V < -margin as
falsified when the worst case violates it. The draws depend on `seed` and the sample only (any
`threads` gives the same answer). Returns an hjc.Certificate (counts, counterexamples, failing).
  solution: an hjc.Solution or an hjc.PlanController
  samples (`--samples`, 200), margin (`--margin`; None: each state's error estimate e when the
  Solution has one, else 0), seed (`--seed`, 1), random (`--random`, 3),
  dt (`--dt`; None: the CFL step), threads (`--threads`; 0: every core), keep: counterexamples
  listed (10)
  progress: a callable given (done, total) about every 0.1 s; stop: a callable polled as often,
  True ends it early (the Certificate says stopped and covers what ran)
The samples run without the GIL on their own threads; Ctrl-C raises KeyboardInterrupt.)");

  m.def("monitor", &monitor_py, pyb::arg("model"), pyb::arg("trace"), pyb::arg("spec") = pyb::none(),
        pyb::kw_only(), pyb::arg("time") = 0.0,
        R"(The STL robustness of spec `spec` on a sampled trace, as `hjc monitor` computes it
(behaviour/monitor.hpp, docs/monitor.md): > 0 the trace meets the spec with that margin, < 0 it
misses it. Dense time: the state is linear between samples, every window taken exactly. Needs no
plan, so specs the planner refuses work too. An unbounded window [a, inf) runs to the trace's end,
its last sample held past it (finite-trace robustness, docs/monitor.md).
  model: a Model, SpecFile, path or spec text (as hjc.check takes), or a Solution (its spec)
  trace: a dict of 1-D arrays {'t': ..., 'px': ..., ...} (a column per state the predicates use),
    a pair (t, X) with X (n, d) in the system's state order, a CSV path, or an hjc.Simulation
  spec: the spec's name (default: the file's only one; a Solution's own)
  time (`--time`): the time the robustness is taken at (0)
Raises hjc.TraceError (a missing column, times that do not increase, a trace that does not cover
the spec's horizon: its bounded windows outside unbounded ones), ValueError (an unknown spec),
hjc.DiagnosticError (the spec text).)");
}

}  // namespace hjc::py
