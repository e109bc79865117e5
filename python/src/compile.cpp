// hjc.compile: hjc::compile (what `hjc compile` does) with the CLI's
// settings as keyword arguments. The solve runs without the GIL; Python is
// called back only to report progress and to poll for a stop:
//  - stop polling (every 50 ms at most, between time steps, from the
//    solve's progress hook): PyErr_CheckSignals(), so Ctrl-C in the main
//    thread raises KeyboardInterrupt, and the `stop` callable when given
//    (hjc.Cancelled);
//  - progress: `progress(p)` with an hjc.Progress at most every 0.1 s and at
//    the end of every stage, or (progress=None) one line per stage on
//    sys.stderr, or nothing (quiet=True).
// A Python exception raised in a callback stops the solve and is re-raised.
// A stopped or failed compile writes no file.
#include "bindings.hpp"

#include <fmt/format.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>

namespace hjc::py {

namespace {

using Clock = std::chrono::steady_clock;

/// What the callbacks share with the compile call (touched with the GIL held,
/// except the atomics and the poll clock under `mutex`).
struct CallbackState {
  pyb::object progress;  // None: lines on sys.stderr
  pyb::object stop;      // None or a callable
  bool quiet = false;
  int rk = 3;
  std::mutex mutex;
  Clock::time_point last_poll{};
  Clock::time_point last_report{};
  std::atomic<bool> failed{false};     // a callback raised: stop
  std::atomic<bool> cancelled{false};  // stop() returned True
  std::exception_ptr error;            // the Python exception to re-raise
};

std::string rate_text(double per_second) {
  if (per_second >= 1e9) return fmt::format("{:.2f}G", per_second / 1e9);
  if (per_second >= 1e6) return fmt::format("{:.1f}M", per_second / 1e6);
  if (per_second >= 1e3) return fmt::format("{:.1f}k", per_second / 1e3);
  return fmt::format("{:.0f}", per_second);
}

/// Runs `f` with the GIL; a Python exception it raises is kept for later.
template <typename F>
void with_gil(CallbackState& st, F&& f) {
  pyb::gil_scoped_acquire gil;
  try {
    f();
  } catch (...) {
    if (!st.error) st.error = std::current_exception();
    st.failed = true;
  }
}

bool stop_requested(CallbackState& st) {
  if (st.failed || st.cancelled) return true;
  {
    std::lock_guard lock(st.mutex);
    const auto now = Clock::now();
    if (now - st.last_poll < std::chrono::milliseconds(50)) return false;
    st.last_poll = now;
  }
  with_gil(st, [&] {
    if (PyErr_CheckSignals() != 0) throw pyb::error_already_set();
    if (!st.stop.is_none() && pyb::bool_(st.stop())) st.cancelled = true;
  });
  return st.failed || st.cancelled;
}

void report(CallbackState& st, const SolveProgress& p) {
  if (st.quiet || st.failed) return;
  if (!p.stage_done) {
    if (st.progress.is_none()) return;  // stderr gets one line per stage
    std::lock_guard lock(st.mutex);
    const auto now = Clock::now();
    if (now - st.last_report < std::chrono::milliseconds(100)) return;
    st.last_report = now;
  }
  with_gil(st, [&] {
    if (!st.progress.is_none()) {
      st.progress(p);
      return;
    }
    const double updates = static_cast<double>(p.nodes) * static_cast<double>(p.steps) * st.rk *
                           static_cast<double>(p.group_size);
    const std::string line = fmt::format(
        "{}stage {}/{} t in [{:g}, {:g}]{}: {} steps, {:.2f}s, {} node updates/s\n",
        p.coarse ? "coarser grid (error estimate): " : "", p.stage + 1, p.stages, p.t0, p.t1,
        p.group_size > 1 ? fmt::format(" ({} in lockstep)", p.group_size) : "", p.steps, p.stage_seconds,
        rate_text(p.stage_seconds > 0 ? updates / p.stage_seconds : 0.0));
    pyb::module_::import("sys").attr("stderr").attr("write")(line);
  });
}

void set_nodes(SolveOptions& o, const pyb::handle& nodes) {
  if (nodes.is_none()) return;
  if (pyb::isinstance<pyb::dict>(nodes)) {
    for (auto item : nodes.cast<pyb::dict>()) {
      const long n = item.second.cast<long>();
      if (n < 2) throw pyb::value_error(fmt::format("nodes: {} for axis {} is not a node count >= 2", n,
                                                    pyb::str(item.first).cast<std::string>()));
      o.axis_nodes[item.first.cast<std::string>()] = static_cast<std::size_t>(n);
    }
    return;
  }
  if (pyb::isinstance<pyb::bool_>(nodes) || !pyb::isinstance<pyb::int_>(nodes))
    throw pyb::type_error("nodes must be an int (every axis) or a dict {axis: int}");
  const long n = nodes.cast<long>();
  if (n < 2) throw pyb::value_error(fmt::format("nodes: {} is not a node count >= 2", n));
  o.nodes = static_cast<std::size_t>(n);
}

void set_max_memory(SolveOptions& o, const pyb::handle& size) {
  if (size.is_none()) return;
  if (pyb::isinstance<pyb::str>(size)) {
    const auto text = size.cast<std::string>();
    const auto b = rt::parse_byte_size(text);
    if (!b || *b == 0) throw pyb::value_error(fmt::format("max_memory: '{}' is not a size (e.g. 512M, 8G)", text));
    o.max_memory_bytes = *b;
    return;
  }
  const long long b = size.cast<long long>();
  if (b <= 0) throw pyb::value_error("max_memory must be a number of bytes > 0 or a size such as '8G'");
  o.max_memory_bytes = static_cast<std::uint64_t>(b);
}

pyb::object compile_py(const pyb::handle& path, const std::optional<std::string>& spec, const pyb::handle& output,
                       int threads, const std::optional<std::string>& scheme, const std::optional<int>& rk,
                       const std::optional<double>& cfl, const pyb::handle& nodes, const pyb::handle& max_memory,
                       const std::optional<double>& every, const std::optional<std::string>& store_precision,
                       const std::optional<std::string>& precision, const std::optional<std::string>& bound,
                       const std::optional<int>& clock_samples, const std::optional<bool>& error_estimate,
                       const pyb::handle& converge, bool quiet, pyb::object progress, pyb::object stop) {
  CompileRequest request;
  request.spec_file = fspath(path);
  if (spec) request.spec = *spec;
  // output: None/False no file; True where `hjc compile` writes it; a path.
  if (output.is_none() || (pyb::isinstance<pyb::bool_>(output) && !output.cast<bool>())) {
    request.write_file = false;
  } else if (!pyb::isinstance<pyb::bool_>(output)) {
    request.output = fspath(output);
  }
  if (threads < 0) throw pyb::value_error("threads must be >= 0 (0: the spec's setting, else every core)");
  request.solve.threads = threads;
  if (scheme) request.solve.scheme = rt::parse_scheme(*scheme);
  request.solve.rk_order = rk;
  request.solve.cfl = cfl;
  set_nodes(request.solve, nodes);
  set_max_memory(request.solve, max_memory);
  request.solve.output_every = every;
  if (store_precision) {
    if (*store_precision != "single" && *store_precision != "double")
      throw pyb::value_error("store_precision must be 'single' or 'double', not '" + *store_precision + "'");
    request.solve.single_precision = *store_precision == "single";
  }
  if (precision) {
    if (*precision != "single" && *precision != "double")
      throw pyb::value_error("precision must be 'single' or 'double', not '" + *precision + "'");
    request.solve.precision = rt::parse_precision(*precision);
  }
  if (bound) {
    if (*bound != "under") throw pyb::value_error("bound must be 'under' or None, not '" + *bound + "'");
    request.plan.bound_under = true;
  }
  request.plan.clock_samples = clock_samples_of(clock_samples);
  request.solve.error_estimate = error_estimate;
  if (!converge.is_none()) {  // {tolerance, window, max_time, band}: the solve block's converge settings
    if (!pyb::isinstance<pyb::dict>(converge)) throw pyb::type_error("converge must be a dict or None");
    for (auto item : converge.cast<pyb::dict>()) {
      const std::string key = pyb::str(item.first).cast<std::string>();
      const double v = item.second.cast<double>();
      if (key == "tolerance") request.solve.converge_tolerance = v;
      else if (key == "window") request.solve.converge_window = v;
      else if (key == "max_time") request.solve.converge_max_time = v;
      else if (key == "band") request.solve.converge_band = v;
      else throw pyb::value_error("converge: unknown key '" + key + "' (tolerance, window, max_time, band)");
    }
  }
  if (!progress.is_none() && !PyCallable_Check(progress.ptr())) throw pyb::type_error("progress must be callable");
  if (!stop.is_none() && !PyCallable_Check(stop.ptr())) throw pyb::type_error("stop must be callable");

  CallbackState st;
  st.progress = std::move(progress);
  st.stop = std::move(stop);
  st.quiet = quiet;
  request.before_solve = [&st](const Compiled& c) {
    st.rk = c.settings.solver.rk_order;
    with_gil(st, [&] { warn(c.warnings, c.model.source.get()); });
  };
  request.solve.progress = [&st](const SolveProgress& p) { report(st, p); };
  request.solve.stop_requested = [&st] { return stop_requested(st); };

  std::optional<Compiled> done;
  std::exception_ptr failure;
  {
    pyb::gil_scoped_release nogil;
    try {
      done.emplace(compile(request));
      if (request.write_file) {
        // the snapshots went to the file as they were computed: read them
        // back, so that the Solution answers at every stored time
        Solution loaded = Solution::load(done->output_path);
        loaded.stats = done->solution.stats;
        loaded.set_model(std::make_shared<const Model>(done->model));
        loaded.set_plan(std::make_shared<const Plan>(done->plan));
        done->solution = std::move(loaded);
      }
    } catch (...) {
      failure = std::current_exception();
    }
  }
  if (st.error) std::rethrow_exception(st.error);  // KeyboardInterrupt, or a callback's exception
  if (st.cancelled) {
    PyErr_SetString(cancelled_type().ptr(), "compile stopped: the stop callable returned True; no file was written");
    throw pyb::error_already_set();
  }
  if (failure) std::rethrow_exception(failure);
  auto sol = std::make_shared<Solution>(std::move(done->solution));
  pyb::object o = pyb::cast(sol);
  o.attr("path") = request.write_file ? pyb::object(pyb::str(done->output_path)) : pyb::object(pyb::none());
  return o;
}

}  // namespace

void bind_compile(pyb::module_& m) {
  pyb::class_<SolveProgress>(m, "Progress", "What a running compile reports (hjc.compile's progress callback).")
      .def_readonly("stage", &SolveProgress::stage, "0-based index of the running stage")
      .def_readonly("stages", &SolveProgress::stages)
      .def_readonly("group_size", &SolveProgress::group_size, "stages integrated in lockstep with it")
      .def_readonly("t", &SolveProgress::t, "current time (runs from t1 down to t0)")
      .def_readonly("t0", &SolveProgress::t0)
      .def_readonly("t1", &SolveProgress::t1)
      .def_readonly("steps", &SolveProgress::steps, "steps of this stage so far")
      .def_readonly("total_steps", &SolveProgress::total_steps)
      .def_readonly("elapsed_seconds", &SolveProgress::elapsed_seconds)
      .def_readonly("nodes", &SolveProgress::nodes)
      .def_readonly("fraction_done", &SolveProgress::fraction_done, "of the whole solve, by simulated time")
      .def_readonly("stage_done", &SolveProgress::stage_done, "the stage just finished")
      .def_readonly("stage_seconds", &SolveProgress::stage_seconds, "wall time of the finished stage")
      .def_readonly("coarse", &SolveProgress::coarse,
                    "the error estimate's solve on the coarser grid (before the main one)")
      .def("__repr__", [](const SolveProgress& p) {
        return fmt::format("<hjc.Progress stage {}/{} t = {:g} in [{:g}, {:g}], {} steps, {:.0f}% done{}>",
                           p.stage + 1, p.stages, p.t, p.t0, p.t1, p.steps, 100 * p.fraction_done,
                           p.stage_done ? ", stage done" : "");
      });

  m.def("compile", &compile_py, pyb::arg("path"), pyb::arg("spec") = pyb::none(), pyb::kw_only(),
        pyb::arg("output") = pyb::none(), pyb::arg("threads") = 0, pyb::arg("scheme") = pyb::none(),
        pyb::arg("rk") = pyb::none(), pyb::arg("cfl") = pyb::none(), pyb::arg("nodes") = pyb::none(),
        pyb::arg("max_memory") = pyb::none(), pyb::arg("every") = pyb::none(),
        pyb::arg("store_precision") = pyb::none(), pyb::arg("precision") = pyb::none(), pyb::arg("bound") = pyb::none(),
        pyb::arg("clock_samples") = pyb::none(), pyb::arg("error_estimate") = pyb::none(),
        pyb::arg("converge") = pyb::none(), pyb::arg("quiet") = false,
        pyb::arg("progress") = pyb::none(), pyb::arg("stop") = pyb::none(),
        R"(Compiles spec `spec` (default: the file's only one) of the .stl file `path` into its value function,
as `hjc compile` does, and returns the Solution. The settings are the CLI's and override the spec's
`solve` block:
  output: None (default) writes no file; a path writes the .h5 there; True writes where
          `hjc compile` would (the solve block's `output`, else next to the spec)
  threads (0: the spec's, else every core), scheme ('weno5', 'eno3', 'eno2', 'upwind1'), rk (1, 2, 3),
  cfl (in (0, 1]), nodes (int for every axis, or {axis: int}), max_memory (bytes, or '8G'),
  every (snapshot step), precision ('single', 'double': what V is computed in), store_precision
  ('single', 'double'; default: precision's), bound ('under'), clock_samples (hand-over times per
  window of a nested target beside a running G, 1 to 4096; docs/exactness.md), error_estimate
  (True: also solve on a grid with half the nodes per axis and keep each node's error estimate,
  Solution.error; `--error-estimate`), converge (a dict with any of tolerance, window, max_time,
  band: how the stages of unbounded windows [a, inf) converge; docs/convergence.md)
  quiet: no progress; progress: a callable given an hjc.Progress (at most every 0.1 s and at the end
  of every stage) instead of the one line per stage on sys.stderr
  stop: a callable polled while solving; True stops it (hjc.Cancelled)
The GIL is released while solving; Ctrl-C raises KeyboardInterrupt within about a second. Raises
hjc.DiagnosticError (the spec), ValueError (a setting), hjc.SolveError (memory, NaN).)");
}

}  // namespace hjc::py
