#include "behaviour/controller.hpp"

#include "compiler/model/model.hpp"
#include "compiler/plan/planner.hpp"
#include "runtime/input_set.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

namespace hjc {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double time_tolerance(double t) { return 1e-9 * std::max(1.0, std::abs(t)); }

std::string stage_label(std::size_t k) { return fmt::format("stage {}", k + 1); }

/// Every stage_value node of e: (stage, at).
void stage_refs(const Expr& e, std::vector<std::pair<std::size_t, std::optional<double>>>& out) {
  if (e->op == Op::stage_value) out.emplace_back(e->index, e->at);
  for (const auto& a : e->args) stage_refs(a, out);
  for (const auto& p : e->pieces) stage_refs(p.value, out);
}

}  // namespace

PlanController::PlanController(const Solution& solution, double duration)
    : solution_(solution), plan_(solution.plan()) {
  if (duration < 0.0 || !std::isfinite(duration))
    throw std::invalid_argument(fmt::format("duration {}: must be a finite number >= 0", duration));
  for (auto& st : plan_.stages)
    if (st.converge) st.t1 = kInfinity;  // the limit holds at every t >= t0
  const SpecIR* spec = solution_.model().find_spec(plan_.spec);
  horizon_ = spec ? hjc::horizon(spec->formula) : 0.0;
  for (const auto& st : plan_.stages) horizon_ = std::max(horizon_, st.solve_once ? 0.0 : st.t1);
  if (duration > 0.0) {
    horizon_ = duration;
  } else if (!std::isfinite(horizon_)) {
    // an unbounded window: as long as its stages took to converge (past
    // that, a longer game changed V by no more than the tolerance)
    horizon_ = 0.0;
    const auto& stored = solution_.data().stages;
    for (std::size_t k = 0; k < plan_.stages.size(); ++k) {
      const PlanStage& st = plan_.stages[k];
      if (!st.solve_once) horizon_ = std::max(horizon_, st.converge ? st.t0 : st.t1);
      if (st.converge && !st.solve_once && k < stored.size() && stored[k].converged)
        horizon_ = std::max(horizon_, st.t0 + stored[k].converged->time);
      // a recurrence: the solve time its value at clock 0 took to converge
      if (st.recur && k < stored.size() && stored[k].converged)
        horizon_ = std::max(horizon_, stored[k].converged->time);
    }
  }
  breakpoints_ = {0.0};
  if (std::isfinite(horizon_)) breakpoints_.push_back(horizon_);
  for (const auto& st : plan_.stages)
    if (!st.solve_once)
      for (double b : {st.t0, st.t1})
        if (b >= 0.0 && b <= horizon_ && std::isfinite(b)) breakpoints_.push_back(b);
  std::sort(breakpoints_.begin(), breakpoints_.end());
  breakpoints_.erase(std::unique(breakpoints_.begin(), breakpoints_.end(),
                                 [](double a, double b) { return std::abs(a - b) <= time_tolerance(b); }),
                     breakpoints_.end());
}

double PlanController::stage_time(const ControlTask& task, double t) const {
  const auto& st = plan_.stages[task.stage];
  return std::clamp(t - task.start, st.t0, st.t1);
}

std::vector<double> PlanController::inside(const std::vector<double>& x) const {
  std::vector<double> y = x;
  const auto& axes = solution_.axes();
  for (std::size_t k = 0; k < axes.size() && k < y.size(); ++k)
    if (!axes[k].periodic) y[k] = std::clamp(y[k], axes[k].lo, axes[k].hi);
  return y;
}

namespace {

/// Outside the grid's box V is not known; it is extended as V at the nearest
/// point of the box minus L times the distance to it, L = 1 + |grad V|_1
/// there: leaving the box is worse than anything at its edge, and the
/// gradient's outward components become inward ones that dominate the rest.
double outside_slope(const Eigen::VectorXd& g) { return 1.0 + g.lpNorm<1>(); }

}  // namespace

double PlanController::task_value(const ControlTask& task, const std::vector<double>& x, double t) const {
  const auto y = inside(x);
  const double v = solution_.stage_value(task.stage, y, stage_time(task, t));
  double dist2 = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) dist2 += (x[k] - y[k]) * (x[k] - y[k]);
  if (dist2 == 0.0) return v;
  return v - outside_slope(solution_.stage_gradient(task.stage, y, stage_time(task, t))) * std::sqrt(dist2);
}

Eigen::VectorXd PlanController::task_gradient(const ControlTask& task, const std::vector<double>& x, double t) const {
  const auto y = inside(x);
  Eigen::VectorXd g = solution_.stage_gradient(task.stage, y, stage_time(task, t));
  double dist2 = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) dist2 += (x[k] - y[k]) * (x[k] - y[k]);
  if (dist2 == 0.0) return g;
  const double L = outside_slope(g), dist = std::sqrt(dist2);
  for (std::size_t k = 0; k < x.size(); ++k)
    if (x[k] != y[k]) g[static_cast<Eigen::Index>(k)] = -L * (x[k] - y[k]) / dist;
  return g;
}

double PlanController::evaluate_in(const Expr& e, const std::vector<double>& x, double tau,
                                   const std::vector<std::size_t>& drop) const {
  const auto y = inside(x);
  std::function<double(std::size_t, std::optional<double>)> stage = [&](std::size_t j, std::optional<double> at) {
    if (std::find(drop.begin(), drop.end(), j) != drop.end()) return -kInfinity;
    const auto& sj = plan_.stages[j];
    return solution_.stage_value(j, y, std::clamp(at ? *at : tau, sj.t0, sj.t1));
  };
  return evaluate(e, x, tau, {}, {}, &stage);
}

PlanController::Claim PlanController::claimed(const PlanStage& st, const std::vector<double>& x, double tau) const {
  // each memory state the target reads, alone; what is left without any of them is a claim that ends the spec
  Claim best{std::nullopt, evaluate_in(st.target, x, tau, st.handover)};
  for (std::size_t j : st.handover) {
    std::vector<std::size_t> others;
    for (std::size_t k : st.handover)
      if (k != j) others.push_back(k);
    const double v = evaluate_in(st.target, x, tau, others);
    if (v > best.value) best = {j, v};
  }
  return best;
}

double PlanController::handover_start(const ControlTask& from, std::size_t to, double t) const {
  std::vector<std::pair<std::size_t, std::optional<double>>> refs;
  stage_refs(plan_.stages[from.stage].target, refs);
  for (const auto& [j, at] : refs)
    if (j == to) return at ? t - *at : from.start;
  return from.start;
}

bool PlanController::to_downstream(const ControlTask& task, const std::vector<double>& x,
                                   std::vector<ControlTask>& next, std::string& said) const {
  const PlanStage& st = plan_.stages[task.stage];
  if (st.downstream) {
    const double with = evaluate_in(st.terminal, x, st.t1);
    const double without = evaluate_in(st.terminal, x, st.t1, {*st.downstream});
    if (with > without || (with == without && !std::isfinite(without))) {
      next.push_back({*st.downstream, task.start});
      said = fmt::format("end of {}'s slice: goes on with {}", stage_label(task.stage), stage_label(*st.downstream));
      return true;
    }
  }
  said = fmt::format("end of {}'s slice: the terminal value decides (l = {:.4g})", stage_label(task.stage),
                     evaluate_in(st.terminal, x, st.t1));
  return false;
}

ControlMode PlanController::start(const std::vector<double>& x0, std::string* choice) const {
  struct Branch {
    double value = 0.0;
    std::vector<ControlTask> tasks;
  };
  std::vector<std::string> choices;
  std::function<Branch(const Expr&)> walk = [&](const Expr& e) -> Branch {
    switch (e->op) {
      case Op::named:
        return walk(e->args[0]);
      case Op::stage_value: {
        const double at = e->at.value_or(0.0);
        return {solution_.stage_value(e->index, inside(x0), at), {ControlTask{e->index, 0.0 - at}}};
      }
      case Op::max: {
        std::vector<Branch> bs;
        for (const auto& a : e->args) bs.push_back(walk(a));
        std::size_t best = 0;
        for (std::size_t i = 1; i < bs.size(); ++i)
          if (bs[i].value > bs[best].value) best = i;
        std::size_t with_tasks = 0;
        for (const auto& b : bs) with_tasks += !b.tasks.empty();
        if (with_tasks >= 2 || (with_tasks == 1 && bs[best].tasks.empty())) {
          std::vector<std::string> others;
          for (std::size_t i = 0; i < bs.size(); ++i)
            if (i != best) others.push_back(fmt::format("{} = {:.4g}", to_string(e->args[i]), bs[i].value));
          choices.push_back(fmt::format("commits to {} = {:.4g} (the largest at the start; over {})",
                                        to_string(e->args[best]), bs[best].value, fmt::join(others, ", ")));
        }
        return bs[best];
      }
      case Op::min: {
        Branch out{kInfinity, {}};
        for (const auto& a : e->args) {
          Branch b = walk(a);
          out.value = std::min(out.value, b.value);
          out.tasks.insert(out.tasks.end(), b.tasks.begin(), b.tasks.end());
        }
        return out;
      }
      default: {
        std::vector<std::pair<std::size_t, std::optional<double>>> refs;
        stage_refs(e, refs);
        Branch b;
        for (const auto& [j, at] : refs) b.tasks.push_back({j, 0.0 - at.value_or(0.0)});
        b.value = evaluate_in(e, x0, 0.0);
        return b;
      }
    }
  };
  Branch b = walk(plan_.answer);
  if (choice) *choice = fmt::format("{}", fmt::join(choices, "; "));
  ControlMode m;
  m.tasks = std::move(b.tasks);
  return m;
}

bool PlanController::recurrence_visit(const ControlTask& task, const std::vector<double>& x, double tau) const {
  const PlanStage& st = plan_.stages[task.stage];
  if (tau >= st.t1 - time_tolerance(tau)) return true;
  const auto y = inside(x);
  const double v = solution_.stage_value(task.stage, y, tau);
  const Eigen::VectorXd g = solution_.stage_gradient(task.stage, y, tau);
  double delta = 1e-9;
  for (std::size_t k = 0; k < solution_.axes().size(); ++k)
    delta += 0.5 * std::abs(g[static_cast<Eigen::Index>(k)]) * solution_.axes()[k].spacing();
  return evaluate_in(st.target, x, tau) >= v - delta;
}

void PlanController::advance(ControlMode& mode, const std::vector<double>& x, double t,
                             std::vector<ControlEvent>* events) const {
  auto say = [&](std::string text) {
    if (events) events->push_back({t, std::move(text)});
  };
  const auto& axes = solution_.axes();
  for (int round = 0; round < 32; ++round) {
    bool changed = false;
    std::vector<ControlTask> next;
    for (const ControlTask& task : mode.tasks) {
      const PlanStage& st = plan_.stages[task.stage];
      const double tau_raw = t - task.start;
      const double tol = time_tolerance(tau_raw);
      const double tau = std::clamp(tau_raw, st.t0, st.t1);
      if (task.finished) {
        if (tau_raw < st.t1 - tol) next.push_back(task);
        continue;
      }
      if (st.recur) {
        // A recurrence follows its clock c = tau: a visit (p, with V at clock 0 still to come, worth what V
        // promises) restarts it, and so does c = T, where only a visit is left (docs/recurrence.md)
        if (tau_raw > tol && recurrence_visit(task, x, tau)) {
          if (tau_raw >= (st.t1 - st.t0) / static_cast<double>(std::max<std::size_t>(st.clock_steps, 1)) - tol)
            say(fmt::format("visit after {:.4g} s of {} (clock limit {:g}): the clock restarts", tau_raw,
                            stage_label(task.stage), st.t1));
          next.push_back({task.stage, t});
          changed = true;
        } else {
          next.push_back(task);
        }
        continue;
      }
      // The target: stopping now is worth what V promises.
      if (!st.target.is_constant(-kInfinity) && tau_raw >= st.t0 - tol && tau_raw <= st.t1 + tol) {
        const auto y = inside(x);
        const double v = solution_.stage_value(task.stage, y, tau);
        const Eigen::VectorXd g = solution_.stage_gradient(task.stage, y, tau);
        double delta = 1e-9;
        for (std::size_t k = 0; k < axes.size(); ++k) delta += 0.5 * std::abs(g[static_cast<Eigen::Index>(k)]) * axes[k].spacing();
        const double r = evaluate_in(st.target, x, tau);
        const double q = evaluate_in(st.constraint, x, tau);
        if (std::min(r, q) > 0.0 && std::min(r, q) >= v - delta && std::isfinite(v)) {
          changed = true;
          if (st.memory_of) {
            const MemoryInfo& mi = plan_.memories[*st.memory_of];
            const Claim c = claimed(st, x, tau);
            const std::string from = memory_label(mi, st.memory);
            if (!c.to) {
              say(fmt::format("reached the target of {} (r = {:.4g}, V = {:.4g}): memory {} -> done, its task is done",
                              stage_label(task.stage), r, v, from));
              ControlTask done = task;
              done.finished = true;
              next.push_back(done);
            } else {
              const PlanStage& to = plan_.stages[*c.to];
              next.push_back({*c.to, handover_start(task, *c.to, t)});
              say(fmt::format("reached the target of {} (r = {:.4g}, V = {:.4g}): memory {} -> {}, goes on with {}",
                              stage_label(task.stage), r, v, from, memory_label(mi, to.memory), stage_label(*c.to)));
            }
          } else if (st.handover.empty()) {
            say(fmt::format("reached the target of {} (r = {:.4g}, V = {:.4g}): its task is done", stage_label(task.stage), r, v));
            ControlTask done = task;
            done.finished = true;
            next.push_back(done);
          } else {
            std::vector<std::string> to;
            for (std::size_t j : st.handover) {
              next.push_back({j, handover_start(task, j, t)});
              to.push_back(stage_label(j));
            }
            say(fmt::format("reached the target of {} (r = {:.4g}, V = {:.4g}): hands over to {}", stage_label(task.stage),
                            r, v, fmt::join(to, ", ")));
          }
          continue;
        }
      }
      // The end of the slice: the terminal function takes over.
      if (tau_raw >= st.t1 - tol) {
        changed = true;
        std::string said;
        to_downstream(task, x, next, said);
        say(std::move(said));
        continue;
      }
      next.push_back(task);
    }
    mode.tasks = std::move(next);
    if (!changed) return;
  }
}

std::optional<ControlTask> PlanController::acting(const ControlMode& mode, const std::vector<double>& x,
                                                  double t) const {
  std::optional<ControlTask> best;
  double best_v = 0.0;
  for (bool finished : {false, true}) {
    for (const auto& task : mode.tasks) {
      if (task.finished != finished) continue;
      double v = task_value(task, x, t);
      if (!best || v < best_v) best = task, best_v = v;
    }
    if (best) return best;
  }
  return best;
}

Eigen::VectorXd PlanController::control(const ControlMode& mode, const std::vector<double>& x, double t) const {
  auto task = acting(mode, x, t);
  if (!task) return solution_.control_for(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(x.size())), x, t);
  return solution_.control_for(task_gradient(*task, x, t), x, t);
}

Eigen::VectorXd PlanController::disturbance(const ControlMode& mode, const std::vector<double>& x, double t) const {
  auto task = acting(mode, x, t);
  if (!task) return solution_.disturbance_for(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(x.size())), x, t);
  return solution_.disturbance_for(task_gradient(*task, x, t), x, t);
}

namespace {

/// Extreme points of one factor (box vertices up to 2^6, else the centre
/// with each coordinate at its ends; a ball's +-axis points and, in 2-D, 16
/// points of its circle).
std::vector<std::vector<double>> extreme_points(const rt::SetFactor& f) {
  std::vector<std::vector<double>> pts;
  const std::size_t n = f.dim();
  if (f.kind == rt::SetFactor::Kind::box) {
    if (n <= 6) {
      for (std::size_t mask = 0; mask < (std::size_t{1} << n); ++mask) {
        std::vector<double> p(n);
        for (std::size_t i = 0; i < n; ++i) p[i] = (mask >> i & 1) ? f.hi[i] : f.lo[i];
        pts.push_back(p);
      }
    } else {
      for (std::size_t i = 0; i < n; ++i)
        for (double end : {f.lo[i], f.hi[i]}) {
          std::vector<double> p(n);
          for (std::size_t k = 0; k < n; ++k) p[k] = 0.5 * (f.lo[k] + f.hi[k]);
          p[i] = end;
          pts.push_back(p);
        }
    }
  } else {
    for (std::size_t i = 0; i < n; ++i)
      for (double sgn : {-1.0, 1.0}) {
        std::vector<double> p = f.center;
        p[i] += sgn * f.radius;
        pts.push_back(p);
      }
    if (n == 2)
      for (int k = 0; k < 16; ++k) {
        const double a = 2.0 * M_PI * (k + 0.5) / 16.0;
        pts.push_back({f.center[0] + f.radius * std::cos(a), f.center[1] + f.radius * std::sin(a)});
      }
  }
  return pts;
}

}  // namespace

Eigen::VectorXd PlanController::worst_disturbance(const ControlMode& mode, const std::vector<double>& x, double t,
                                                  const Eigen::VectorXd& u, double h) const {
  const Eigen::VectorXd base = disturbance(mode, x, t);
  auto task = acting(mode, x, t);
  if (!task || base.size() == 0 || !(h > 0.0)) return base;
  auto next_value = [&](const Eigen::VectorXd& d) {
    const Eigen::VectorXd v = solution_.velocity(x, u, d, t);
    std::vector<double> y = x;
    for (std::size_t i = 0; i < y.size(); ++i) y[i] += h * v[static_cast<Eigen::Index>(i)];
    return task_value(*task, y, t + h);
  };
  Eigen::VectorXd best = base;
  double best_v = next_value(base);
  for (const auto& f : solution_.dynamics().Dset.factors)
    for (const auto& p : extreme_points(f)) {
      Eigen::VectorXd d = base;
      for (std::size_t i = 0; i < p.size(); ++i) d[static_cast<Eigen::Index>(f.offset + i)] = p[i];
      const double v = next_value(d);
      if (v < best_v) best = d, best_v = v;
    }
  return best;
}

double PlanController::value(const ControlMode& mode, const std::vector<double>& x, double t) const {
  auto task = acting(mode, x, t);
  return task ? task_value(*task, x, t) : kNaN;
}

}  // namespace hjc
