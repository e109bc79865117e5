#pragma once
// Small problems shared by the runtime tests.

#include "runtime/grid.hpp"
#include "runtime/problem.hpp"
#include "runtime/stage_solver.hpp"

#include <cmath>
#include <functional>
#include <memory>
#include <vector>

namespace hjc::test {

using namespace hjc::rt;

inline Grid square_grid(std::size_t n, double half) {
  return Grid({Axis{"x", -half, half, n, false}, Axis{"y", -half, half, n, false}});
}

/// values[i] = f(x) at every node.
inline std::vector<double> sample(const Grid& g, const std::function<double(std::span<const double>)>& f) {
  std::vector<double> out(g.size());
  std::vector<double> x(static_cast<std::size_t>(g.dims()));
  for (std::size_t i = 0; i < g.size(); ++i) {
    g.point(i, x);
    out[i] = f(x);
  }
  return out;
}

/// x' = u + d in n dimensions, u in ball(0, ru), d in ball(0, rd) (rd = 0: no disturbance).
inline std::shared_ptr<Dynamics> single_integrator(std::size_t n, double ru, double rd) {
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(n, ru > 0 ? n : 0, rd > 0 ? n : 0));
  if (ru > 0) {
    for (std::size_t i = 0; i < n; ++i) dyn->g(i, i) = Source::constant(1.0);
    dyn->U.factors.push_back(SetFactor::ball(0, std::vector<double>(n, 0.0), ru));
  }
  if (rd > 0) {
    for (std::size_t i = 0; i < n; ++i) dyn->dcoef(i, i) = Source::constant(1.0);
    dyn->Dset.factors.push_back(SetFactor::ball(0, std::vector<double>(n, 0.0), rd));
  }
  return dyn;
}

inline double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

}  // namespace hjc::test
