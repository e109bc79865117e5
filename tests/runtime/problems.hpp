#pragma once
// Small problems shared by the runtime tests.

#include "runtime/grid.hpp"
#include "runtime/problem.hpp"
#include "runtime/solve_error.hpp"
#include "runtime/stage_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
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

inline Grid air3d_grid(std::size_t nx, std::size_t ny, std::size_t npsi) {
  return Grid({Axis{"x", -6, 20, nx, false}, Axis{"y", -10, 10, ny, false},
               Axis{"psi", 0, 2 * std::numbers::pi, npsi, true}});
}

// Air3D: x' = -ve + vp cos psi + w y, y' = vp sin psi - w x, psi' = v - w;
// control w in [-1, 1] (maximizes), disturbance v in [-1, 1].
inline Stage air3d_stage(const Grid& g, double T) {
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(3, 1, 1));
  dyn->f0[0] = Source::field(sample(g, [](auto x) { return -5.0 + 5.0 * std::cos(x[2]); }));
  dyn->f0[1] = Source::field(sample(g, [](auto x) { return 5.0 * std::sin(x[2]); }));
  dyn->g(0, 0) = Source::field(sample(g, [](auto x) { return x[1]; }));
  dyn->g(1, 0) = Source::field(sample(g, [](auto x) { return -x[0]; }));
  dyn->g(2, 0) = Source::constant(-1.0);
  dyn->dcoef(2, 0) = Source::constant(1.0);
  dyn->U.factors = {SetFactor::box(0, {-1.0}, {1.0})};
  dyn->Dset.factors = {SetFactor::box(0, {-1.0}, {1.0})};
  Stage st;
  st.name = "air3d";
  st.t0 = 0;
  st.t1 = T;
  st.dynamics = dyn;
  st.constraint = Source::field(sample(g, [](auto x) { return std::hypot(x[0], x[1]) - 5.0; }));
  st.terminal = Source::constant(kInf);
  return st;
}

/// A CFL number of 40 over 5000 s (first-order RK, local LF) blows V up:
/// the solve must end in a SolveError that says NaN (settings: the rest).
inline void expect_blow_up_is_a_nan_error(SolverSettings set) {
  const Grid g = square_grid(21, 1.0);
  Stage st;
  st.t0 = 0;
  st.t1 = 5000.0;
  st.dynamics = single_integrator(2, 1.0, 0.0);
  st.terminal = Source::field(sample(g, [](auto x) { return std::sin(7 * x[0]) * std::cos(9 * x[1]); }));
  set.cfl = 40.0;
  set.rk_order = 1;
  set.dissipation = Dissipation::local_lf;
  try {
    solve_stage(g, st, set);
    ADD_FAILURE() << "expected a SolveError";
  } catch (const SolveError& e) {
    EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos) << e.what();
  }
}

inline double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

}  // namespace hjc::test
