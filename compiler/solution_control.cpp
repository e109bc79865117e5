// Solution's dynamics: the coefficients at a point, the optimal control and
// the worst disturbance for a gradient. Its own file so that programs which
// only read values do not link the solver.
#include "compiler/solution.hpp"

#include "compiler/build/build_model.hpp"
#include "compiler/model/model.hpp"
#include "compiler/lower/solve_plan.hpp"
#include "compiler/plan/planner.hpp"
#include "grammar/parse.hpp"
#include "runtime/input_set.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hjc {

namespace {

Eigen::VectorXd to_eigen(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

/// M^T p for M row-major n x m.
std::vector<double> transpose_times(const std::vector<double>& M, std::size_t n, std::size_t m,
                                    const Eigen::VectorXd& p) {
  std::vector<double> c(m, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < m; ++j) c[j] += M[i * m + j] * p[static_cast<Eigen::Index>(i)];
  return c;
}

/// A loaded file's plan: its model planned again with the options the
/// stored plan JSON records, its slices checked against the stored stages.
Plan replan(const Solution& sol) {
  const auto& d = sol.data();
  PlanOptions opts;
  if (!d.plan_json.empty()) {
    auto j = nlohmann::json::parse(d.plan_json, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.value("bound", false)) opts.bound_under = true;
    if (j.is_object() && j.contains("clock_samples") && j["clock_samples"].is_number_unsigned() &&
        j["clock_samples"].get<std::size_t>() > 0)
      opts.clock_samples = j["clock_samples"].get<std::size_t>();
    // a memory of more tasks than the default limit was compiled with a raised one
    if (j.is_object() && j.contains("memories") && j["memories"].is_array())
      for (const auto& mem : j["memories"])
        if (mem.is_object() && mem.contains("tasks") && mem["tasks"].is_array())
          opts.max_memory_tasks = std::max(opts.max_memory_tasks, mem["tasks"].size());
  }
  Plan p = hjc::plan(sol.model(), d.spec_name, opts);
  bool same = p.stages.size() == d.stages.size();
  for (std::size_t k = 0; same && k < p.stages.size(); ++k)
    same = std::abs(p.stages[k].t0 - d.stages[k].t0) <= 1e-9 &&
           (!p.stages[k].recur || p.stages[k].recur_horizon || d.stages[k].converged.has_value()) &&
           (p.stages[k].converge ? d.stages[k].converged.has_value()  // [t0, inf): the file's t1 is inf
                                 : std::abs(p.stages[k].t1 - d.stages[k].t1) <= 1e-9);
  if (!same)
    throw std::invalid_argument(fmt::format(
        "the plan of `{}` in this hjc ({} stages) does not match the {} stages stored in the file; recompile the "
        "spec with this hjc",
        d.spec_name, p.stages.size(), d.stages.size()));
  return p;
}

}  // namespace

void Solution::attach_dynamics(std::shared_ptr<const rt::Dynamics> dynamics) {
  dynamics_ = std::move(dynamics);
  attached_ = dynamics_ != nullptr;
}

void Solution::set_model(std::shared_ptr<const Model> model) {
  model_ = std::move(model);
  if (!attached_) dynamics_.reset();
}

const Model& Solution::model() const {
  if (!model_ && !data_.spec_text.empty()) {
    // A loaded file: the model comes from the spec text it stores.
    model_ = std::make_shared<const Model>(
        build_model(parse_string(data_.spec_text, data_.spec_source.empty() ? "<file>" : data_.spec_source).take()));
  }
  if (!model_) throw std::logic_error("this solution has no model: it was neither solved from a spec nor loaded from a file with one");
  return *model_;
}

void Solution::set_plan(std::shared_ptr<const Plan> plan) { plan_ = std::move(plan); }

const Plan& Solution::plan() const {
  if (!plan_) plan_ = std::make_shared<const Plan>(replan(*this));
  return *plan_;
}

const rt::Dynamics& Solution::dynamics() const {
  if (!dynamics_) {
    if (!model_ && data_.spec_text.empty())
      throw std::logic_error("control() needs the dynamics: this solution has neither them nor a spec text");
    dynamics_ = runtime_dynamics(model().system, rt::Grid(data_.axes));
  }
  return *dynamics_;
}

rt::AffineCoefficients Solution::coefficients(const std::vector<double>& x, double t) const {
  const rt::Dynamics& dyn = dynamics();
  if (x.size() != dyn.n)
    throw std::invalid_argument(fmt::format("a point needs {} coordinates, not {}", dyn.n, x.size()));
  if (attached_) return rt::coefficients_at_point(dyn, rt::Grid(data_.axes), x, t);
  const System& sys = model().system;
  rt::AffineCoefficients c;
  c.f0.resize(sys.f0.size());
  c.G.resize(sys.G.size());
  c.D.resize(sys.D.size());
  for (std::size_t i = 0; i < sys.f0.size(); ++i) c.f0[i] = evaluate(sys.f0[i], x, t);
  for (std::size_t i = 0; i < sys.G.size(); ++i) c.G[i] = evaluate(sys.G[i], x, t);
  for (std::size_t i = 0; i < sys.D.size(); ++i) c.D[i] = evaluate(sys.D[i], x, t);
  return c;
}

Eigen::VectorXd Solution::control_for(const Eigen::VectorXd& grad, const std::vector<double>& x, double t) const {
  const rt::Dynamics& dyn = dynamics();
  auto c = coefficients(x, t);
  return to_eigen(rt::argmax(dyn.U, transpose_times(c.G, dyn.n, dyn.nu, grad)));
}

Eigen::VectorXd Solution::disturbance_for(const Eigen::VectorXd& grad, const std::vector<double>& x,
                                          double t) const {
  const rt::Dynamics& dyn = dynamics();
  auto c = coefficients(x, t);
  return to_eigen(rt::argmin(dyn.Dset, transpose_times(c.D, dyn.n, dyn.nd, grad)));
}

namespace {
std::size_t acting_stage(const Solution& s, double t) {
  if (auto k = s.answer_stage_at(t)) return *k;
  throw std::invalid_argument(fmt::format(
      "no single stage acts at t = {}: the answer is {} (use behaviour/controller.hpp's PlanController, which "
      "commits to one branch)",
      t, s.data().stages.empty() ? "a state formula" : "a combination of separately solved values"));
}
}  // namespace

Eigen::VectorXd Solution::control(const std::vector<double>& x, double t) const {
  (void)dynamics();  // says so first when there are no dynamics
  return control_for(stage_gradient(acting_stage(*this, t), x, t), x, t);
}

Eigen::VectorXd Solution::disturbance(const std::vector<double>& x, double t) const {
  (void)dynamics();
  return disturbance_for(stage_gradient(acting_stage(*this, t), x, t), x, t);
}

Eigen::VectorXd Solution::velocity(const std::vector<double>& x, const Eigen::VectorXd& u, const Eigen::VectorXd& d,
                                   double t) const {
  const rt::Dynamics& dyn = dynamics();
  auto c = coefficients(x, t);
  Eigen::VectorXd v(static_cast<Eigen::Index>(dyn.n));
  for (std::size_t i = 0; i < dyn.n; ++i) {
    double s = c.f0[i];
    for (std::size_t j = 0; j < dyn.nu; ++j) s += c.G[i * dyn.nu + j] * u[static_cast<Eigen::Index>(j)];
    for (std::size_t k = 0; k < dyn.nd; ++k) s += c.D[i * dyn.nd + k] * d[static_cast<Eigen::Index>(k)];
    v[static_cast<Eigen::Index>(i)] = s;
  }
  return v;
}

}  // namespace hjc
