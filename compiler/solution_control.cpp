// Solution::control: the optimal control from the value's gradient. Its own
// file so that programs which only read values do not link the solver.
#include "compiler/solution.hpp"

#include "compiler/build_model.hpp"
#include "compiler/solve_plan.hpp"
#include "grammar/parse.hpp"
#include "runtime/stage_solver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hjc {

void Solution::attach_dynamics(std::shared_ptr<const rt::Dynamics> dynamics) { dynamics_ = std::move(dynamics); }

void Solution::set_dynamics_factory(std::function<std::shared_ptr<const rt::Dynamics>()> make) {
  make_dynamics_ = std::move(make);
  dynamics_.reset();
}

Eigen::VectorXd Solution::control(const std::vector<double>& x, double t) const {
  if (!dynamics_ && make_dynamics_) dynamics_ = make_dynamics_();
  if (!dynamics_ && !data_.spec_text.empty()) {
    // A loaded file: the dynamics come from the spec text it stores, on its grid.
    Model model = build_model(parse_string(data_.spec_text, data_.spec_source.empty() ? "<file>" : data_.spec_source).take());
    dynamics_ = runtime_dynamics(model.system, rt::Grid(data_.axes));
  }
  if (!dynamics_)
    throw std::logic_error("control() needs the dynamics: this solution has neither them nor a spec text");
  auto g = rt::interpolate_gradient(data_.axes, values_at(t), x);
  // The coefficients at the nearest node (they are evaluated on the grid).
  rt::Grid grid(data_.axes);
  rt::MultiIndex idx{};
  for (std::size_t k = 0; k < data_.axes.size(); ++k) {
    const auto& a = data_.axes[k];
    double s = (x[k] - a.lo) / a.spacing();
    long i = std::lround(s);
    if (a.periodic) {
      long n = static_cast<long>(a.nodes);
      i = ((i % n) + n) % n;
    } else {
      i = std::clamp<long>(i, 0, static_cast<long>(a.nodes) - 1);
    }
    idx[k] = static_cast<std::size_t>(i);
  }
  auto c = rt::coefficients_at(*dynamics_, grid, grid.flat(idx), t);
  auto u = rt::optimal_control(*dynamics_, c, g);
  return Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
}

}  // namespace hjc
