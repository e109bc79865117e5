#include "behaviour/simulate.hpp"

#include "runtime/input_set.hpp"
#include "runtime/problem.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hjc {

namespace {

/// splitmix64: a small, fully specified generator (draws are the same on
/// every platform and standard library).
struct Random {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {
    double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
};

Eigen::VectorXd draw(const rt::InputSet& set, Random& rng) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(set.dim()));
  for (const auto& f : set.factors) {
    const auto n = f.dim();
    if (f.kind == rt::SetFactor::Kind::box) {
      for (std::size_t i = 0; i < n; ++i)
        d[static_cast<Eigen::Index>(f.offset + i)] = f.lo[i] + (f.hi[i] - f.lo[i]) * rng.uniform();
    } else {
      // Uniform in the ball: a uniform direction, radius rho * U^(1/n).
      std::vector<double> g(n);
      double norm = 0.0;
      do {
        norm = 0.0;
        for (auto& v : g) {
          v = rng.normal();
          norm += v * v;
        }
      } while (norm == 0.0);
      const double r = f.radius * std::pow(rng.uniform(), 1.0 / static_cast<double>(n)) / std::sqrt(norm);
      for (std::size_t i = 0; i < n; ++i) d[static_cast<Eigen::Index>(f.offset + i)] = f.center[i] + r * g[i];
    }
  }
  return d;
}

/// Whether d lies in the set (up to rounding).
std::string outside(const rt::InputSet& set, const Eigen::VectorXd& d) {
  for (const auto& f : set.factors) {
    if (f.kind == rt::SetFactor::Kind::box) {
      for (std::size_t i = 0; i < f.dim(); ++i) {
        const double v = d[static_cast<Eigen::Index>(f.offset + i)];
        const double tol = 1e-9 * std::max(1.0, std::abs(f.hi[i]) + std::abs(f.lo[i]));
        if (!(v >= f.lo[i] - tol && v <= f.hi[i] + tol))
          return fmt::format("d[{}] = {} is outside [{}, {}]", f.offset + i, v, f.lo[i], f.hi[i]);
      }
    } else {
      double s = 0.0;
      for (std::size_t i = 0; i < f.dim(); ++i) {
        const double e = d[static_cast<Eigen::Index>(f.offset + i)] - f.center[i];
        s += e * e;
      }
      if (!(std::sqrt(s) <= f.radius * (1.0 + 1e-9) + 1e-12))
        return fmt::format("d[{}..{}] is {} from the ball's centre, beyond its radius {}", f.offset,
                           f.offset + f.dim() - 1, std::sqrt(s), f.radius);
    }
  }
  return "";
}

bool contains_zero(const rt::InputSet& set) {
  return outside(set, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(set.dim()))).empty();
}

/// max over the grid of |value| of a coefficient source at time t.
double source_bound(const rt::Source& s, const rt::Grid& grid, double t) {
  switch (s.kind) {
    case rt::Source::Kind::constant:
      return std::abs(s.value);
    case rt::Source::Kind::field:
    case rt::Source::Kind::axis_field: {
      double m = 0.0;
      for (double v : *s.data) m = std::max(m, std::abs(v));
      return m;
    }
    case rt::Source::Kind::time_field: {
      std::vector<double> out(grid.size());
      s.callback(t, out);
      double m = 0.0;
      for (double v : out) m = std::max(m, std::abs(v));
      return m;
    }
    default:
      return 0.0;
  }
}

/// max over the set of |s_j| for each component j.
std::vector<double> component_bounds(const rt::InputSet& set) {
  std::vector<double> b(set.dim(), 0.0);
  for (const auto& f : set.factors)
    for (std::size_t i = 0; i < f.dim(); ++i)
      b[f.offset + i] = f.kind == rt::SetFactor::Kind::box ? std::max(std::abs(f.lo[i]), std::abs(f.hi[i]))
                                                           : std::abs(f.center[i]) + f.radius;
  return b;
}

}  // namespace

DisturbancePolicy DisturbancePolicy::parse(const std::string& text) {
  DisturbancePolicy p;
  if (text == "worst") return p;
  if (text == "zero") {
    p.kind = Kind::zero;
    return p;
  }
  if (text == "random" || text.rfind("random:", 0) == 0) {
    p.kind = Kind::random;
    if (text.size() > 7) {
      const std::string s = text.substr(7);
      std::size_t used = 0;
      unsigned long long v = 0;
      try {
        v = std::stoull(s, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != s.size() || s.empty() || s[0] == '-')
        throw std::invalid_argument(fmt::format("--disturbance {}: the seed '{}' is not a whole number", text, s));
      p.seed = v;
    }
    return p;
  }
  if (text.size() > 4 && text.substr(text.size() - 4) == ".csv") {
    p.kind = Kind::file;
    p.file = read_trace_csv(text);
    return p;
  }
  throw std::invalid_argument(
      fmt::format("--disturbance {}: expected worst, zero, random[:SEED] or a FILE.csv", text));
}

std::string DisturbancePolicy::describe() const {
  switch (kind) {
    case Kind::worst: return "worst";
    case Kind::zero: return "zero";
    case Kind::random: return fmt::format("random:{}", seed);
    case Kind::file: return file.origin;
  }
  return "";
}

std::vector<std::string> trace_columns(const Solution& solution) {
  std::vector<std::string> cols{"t"};
  for (const auto& a : solution.axes()) cols.push_back(a.name);
  const auto& dyn = solution.dynamics();
  for (std::size_t j = 0; j < dyn.nu; ++j) cols.push_back(fmt::format("u[{}]", j));
  for (std::size_t k = 0; k < dyn.nd; ++k) cols.push_back(fmt::format("d[{}]", k));
  cols.push_back("V");
  cols.push_back("stage");
  return cols;
}

double cfl_step(const PlanController& controller) {
  const Solution& sol = controller.solution();
  const rt::Dynamics& dyn = sol.dynamics();
  const rt::Grid grid(sol.axes());
  double cfl = 0.75;
  auto settings = nlohmann::json::parse(sol.data().settings_json, nullptr, false);
  if (settings.is_object() && settings.contains("cfl") && settings["cfl"].is_number()) cfl = settings["cfl"].get<double>();
  const auto ub = component_bounds(dyn.U), db = component_bounds(dyn.Dset);
  std::vector<double> times;
  const auto& bp = controller.breakpoints();
  for (std::size_t i = 0; i < bp.size(); ++i) {
    times.push_back(bp[i]);
    if (i + 1 < bp.size()) times.push_back(0.5 * (bp[i] + bp[i + 1]));
  }
  double rate = 0.0;  // max over times of sum_i alpha_i / h_i
  for (double t : times) {
    double sum = 0.0;
    for (std::size_t i = 0; i < dyn.n; ++i) {
      double alpha = source_bound(dyn.f0[i], grid, t);
      for (std::size_t j = 0; j < dyn.nu; ++j) alpha += source_bound(dyn.G[i * dyn.nu + j], grid, t) * ub[j];
      for (std::size_t k = 0; k < dyn.nd; ++k) alpha += source_bound(dyn.D[i * dyn.nd + k], grid, t) * db[k];
      sum += alpha / sol.axes()[i].spacing();
    }
    rate = std::max(rate, sum);
  }
  const double span = std::max(controller.horizon(), 1e-12);
  return rate > 0.0 ? std::min(cfl / rate, span) : span / 100.0;
}

namespace {

/// The start inside the grid's box (periodic axes: any finite value).
void check_start(const std::vector<rt::Axis>& axes, const std::vector<double>& x0) {
  if (x0.size() != axes.size())
    throw std::invalid_argument(fmt::format("the start needs {} coordinates, not {}", axes.size(), x0.size()));
  for (std::size_t k = 0; k < axes.size(); ++k)
    if (!std::isfinite(x0[k]) || (!axes[k].periodic && (x0[k] < axes[k].lo || x0[k] > axes[k].hi)))
      throw std::invalid_argument(fmt::format("the start {} = {} is outside the grid's [{}, {}]", axes[k].name, x0[k],
                                              axes[k].lo, axes[k].hi));
}

/// Sample times: uniform steps of at most dt between the breakpoints.
std::vector<double> sample_times(const std::vector<double>& bp, double dt) {
  std::vector<double> times{0.0};
  if (!(dt > 0.0)) return times;  // the zero horizon: the start alone
  for (std::size_t i = 0; i + 1 < bp.size(); ++i) {
    const double a = bp[i], b = bp[i + 1];
    const auto n = static_cast<std::size_t>(std::ceil((b - a) / dt - 1e-9));
    for (std::size_t s = 1; s <= std::max<std::size_t>(n, 1); ++s)
      times.push_back(s == std::max<std::size_t>(n, 1) ? b : a + (b - a) * static_cast<double>(s) / static_cast<double>(n));
  }
  return times;
}

/// The disturbance of a policy, step by step (its file's columns checked up front).
class DisturbanceSource {
 public:
  DisturbanceSource(const PlanController& controller, const DisturbancePolicy& dp, const rt::Dynamics& dyn)
      : controller_(controller), dp_(dp), dyn_(dyn), rng_{dp.seed}, nd_(static_cast<Eigen::Index>(dyn.nd)) {
    if (dp.kind == DisturbancePolicy::Kind::zero && !contains_zero(dyn.Dset))
      throw std::invalid_argument("--disturbance zero: d = 0 is not in the disturbance set; use worst or random");
    if (dp.kind != DisturbancePolicy::Kind::file) return;
    for (std::size_t k = 0; k < dyn.nd; ++k) {
      auto c = dp.file.find(fmt::format("d[{}]", k));
      if (!c)
        throw TraceError(fmt::format("{}: no column 'd[{}]' (the disturbance has {} components, d[0] ... d[{}])",
                                     dp.file.origin, k, dyn.nd, dyn.nd - 1));
      dcols_.push_back(*c);
    }
    if (dp.file.time().front() > 1e-9)
      throw TraceError(fmt::format("{}: the disturbance starts at t = {}, after the simulation's t = 0",
                                   dp.file.origin, dp.file.time().front()));
  }

  Eigen::VectorXd at(const ControlMode& mode, const std::vector<double>& x, double t, const Eigen::VectorXd& u,
                     double h) {
    switch (dp_.kind) {
      case DisturbancePolicy::Kind::worst: return controller_.worst_disturbance(mode, x, t, u, h);
      case DisturbancePolicy::Kind::zero: return Eigen::VectorXd::Zero(nd_);
      case DisturbancePolicy::Kind::random: return draw(dyn_.Dset, rng_);
      case DisturbancePolicy::Kind::file: return from_file(t);
    }
    return Eigen::VectorXd::Zero(nd_);
  }

 private:
  Eigen::VectorXd from_file(double t) const {
    const auto& ft = dp_.file.time();
    std::size_t i = static_cast<std::size_t>(std::upper_bound(ft.begin(), ft.end(), t + 1e-12) - ft.begin());
    i = i == 0 ? 0 : i - 1;
    Eigen::VectorXd d(nd_);
    for (Eigen::Index k = 0; k < nd_; ++k) d[k] = dp_.file.column(dcols_[static_cast<std::size_t>(k)])[i];
    if (auto why = outside(dyn_.Dset, d); !why.empty())
      throw TraceError(fmt::format("{}: at t = {}: {}", dp_.file.origin, ft[i], why));
    return d;
  }

  const PlanController& controller_;
  const DisturbancePolicy& dp_;
  const rt::Dynamics& dyn_;
  Random rng_;
  Eigen::Index nd_;
  std::vector<std::size_t> dcols_;
};

/// RK4 over [t, t + h] with u and d held; `t_next` names the time in the
/// error when the state stops being finite.
void rk4_step(const Solution& sol, std::vector<double>& x, const Eigen::VectorXd& u, const Eigen::VectorXd& d,
              double t, double h, double t_next) {
  auto f = [&](const std::vector<double>& y, double ty) { return sol.velocity(y, u, d, ty); };
  auto shifted = [&](const Eigen::VectorXd& k, double c) {
    std::vector<double> y = x;
    for (std::size_t i = 0; i < y.size(); ++i) y[i] += c * k[static_cast<Eigen::Index>(i)];
    return y;
  };
  const Eigen::VectorXd k1 = f(x, t);
  const Eigen::VectorXd k2 = f(shifted(k1, h / 2), t + h / 2);
  const Eigen::VectorXd k3 = f(shifted(k2, h / 2), t + h / 2);
  const Eigen::VectorXd k4 = f(shifted(k3, h), t + h);
  const auto& axes = sol.axes();
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    x[i] += h / 6.0 * (k1[ii] + 2.0 * k2[ii] + 2.0 * k3[ii] + k4[ii]);
    if (!std::isfinite(x[i]))
      throw std::invalid_argument(fmt::format("the state {} is not finite at t = {} (the dynamics gave NaN or inf)",
                                              axes[i].name, t_next));
  }
}

bool inside_box(const std::vector<rt::Axis>& axes, const std::vector<double>& y) {
  for (std::size_t k = 0; k < axes.size(); ++k)
    if (!axes[k].periodic && (y[k] < axes[k].lo - 1e-12 || y[k] > axes[k].hi + 1e-12)) return false;
  return true;
}

/// The step: the CFL step, or the user's when shorter (a longer one is cut
/// to it, with a warning); refused when the trace would be too long.
void choose_step(const PlanController& controller, const SimulationOptions& options, Simulation& out) {
  const double cfl = cfl_step(controller);
  out.dt = cfl;
  if (options.dt > 0.0 && options.dt <= cfl) out.dt = options.dt;
  if (options.dt > cfl)  // an Euler step over several cells: the trace would not follow what V guarantees
    out.warnings.push_back(fmt::format("--dt {:g} is longer than the grid's CFL step {:.4g}: the steps are cut to it "
                                       "(a longer Euler step can cross cells the value function tells apart)",
                                       options.dt, cfl));
  if (!(out.dt > 0.0) || !std::isfinite(out.dt)) throw std::invalid_argument(fmt::format("--dt {}: must be positive", out.dt));
  {
    const auto& bp = controller.breakpoints();
    const double span = bp.empty() ? 0.0 : bp.back() - bp.front();
    const double samples = span / out.dt + static_cast<double>(bp.size());
    if (!(samples <= kMaxTraceSamples))
      throw std::invalid_argument(fmt::format("--dt {:g} gives {:.3g} samples over the horizon {:g}, more than the {:g} "
                                              "a trace may hold; use a larger --dt (the CFL step is {:.4g})",
                                              out.dt, samples, span, kMaxTraceSamples, cfl));
  }
}

}  // namespace

Simulation simulate(const PlanController& controller, const std::vector<double>& x0, const SimulationOptions& options) {
  const Solution& sol = controller.solution();
  const auto& axes = sol.axes();
  const rt::Dynamics& dyn = sol.dynamics();
  check_start(axes, x0);
  DisturbanceSource disturbance(controller, options.disturbance, dyn);

  Simulation out;
  if (options.dt != 0.0 && (!(options.dt > 0.0) || !std::isfinite(options.dt)))
    throw std::invalid_argument(fmt::format("--dt {}: must be a positive number", options.dt));
  // a state formula (no time): V is its predicate's value at the start and
  // the trace is that one sample; there is no step to choose
  if (!std::isfinite(controller.horizon()))
    throw std::invalid_argument(fmt::format("spec '{}' has an unbounded window [a, inf): say how long to simulate "
                                            "(--duration T)", controller.plan().spec));
  if (controller.horizon() > 0.0) choose_step(controller, options, out);
  out.value_at_start = sol.value(x0, 0.0);
  out.trace = Trace(trace_columns(sol));
  const std::vector<double> times = sample_times(controller.breakpoints(), out.dt);

  ControlMode mode = controller.start(x0, &out.choice);
  std::vector<double> x = x0;
  std::vector<double> row;
  for (std::size_t s = 0; s < times.size(); ++s) {
    const double t = times[s];
    controller.advance(mode, x, t, &out.events);
    Eigen::VectorXd u = controller.control(mode, x, t);
    const double h = s + 1 < times.size() ? times[s + 1] - t : 0.0;
    Eigen::VectorXd d = disturbance.at(mode, x, t, u, h);
    auto acting = controller.acting(mode, x, t);
    row.assign(1, t);
    row.insert(row.end(), x.begin(), x.end());
    for (Eigen::Index j = 0; j < u.size(); ++j) row.push_back(u[j]);
    for (Eigen::Index k = 0; k < d.size(); ++k) row.push_back(d[k]);
    row.push_back(acting ? controller.task_value(*acting, x, t) : std::numeric_limits<double>::quiet_NaN());
    row.push_back(acting ? static_cast<double>(acting->stage + 1) : 0.0);
    out.trace.append(row);
    if (s + 1 == times.size()) break;
    rk4_step(sol, x, u, d, t, h, times[s + 1]);
    if (!out.left_grid && !inside_box(axes, x)) {
      out.left_grid = true;
      out.events.push_back({times[s + 1], "the state left the grid's box; V beyond it is the edge's minus the distance (the controller steers back)"});
    }
  }
  return out;
}

}  // namespace hjc
