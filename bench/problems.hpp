#pragma once
// The fixed problems of the benchmarks (hjc-bench, `hjc bench`) and the
// runtime tests (tests/runtime): each builds a grid and one stage straight
// on the runtime, without a spec. The benchmark sizes are fixed so that
// figures compare across commits; the tests' builders take their sizes.

#include "runtime/grid.hpp"
#include "runtime/problem.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <numbers>
#include <span>
#include <string>
#include <vector>

namespace hjc::bench {

using namespace hjc::rt;

struct BenchProblem {
  std::string name;
  Grid grid;
  Stage stage;
};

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

/// max_i |a[i] - b[i]|.
inline double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

/// The same bits (NaNs included), not only the same values.
inline bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

/// [-half, half]^2 with n nodes an axis (x, y).
inline Grid square_grid(std::size_t n, double half) {
  return Grid({Axis{"x", -half, half, n, false}, Axis{"y", -half, half, n, false}});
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

/// Air3D's box: x in [-6, 20], y in [-10, 10], psi in [0, 2 pi) (periodic).
inline Grid air3d_grid(std::size_t nx, std::size_t ny, std::size_t npsi) {
  return Grid({Axis{"x", -6, 20, nx, false}, Axis{"y", -10, 10, ny, false},
               Axis{"psi", 0, 2 * std::numbers::pi, npsi, true}});
}

/// Air3D (specs/air3d.stl): x' = -ve + vp cos psi + w y, y' = vp sin psi - w x,
/// psi' = v - w with ve = vp = 5; control w in [-1, 1] (maximizes),
/// disturbance v in [-1, 1]. Avoid over [0, T]: V = G[0, T] far, i.e.
/// q = norm(x, y) - 5, r = -inf, l = +inf.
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

/// A problem that blows up: a CFL number of 40 over 5000 s (first-order RK,
/// local LF; `set` is given those, its other settings are kept) on a 21 x 21
/// square with a wildly varying terminal value. Its solve must end in a
/// SolveError that says NaN.
inline BenchProblem blow_up(SolverSettings& set) {
  BenchProblem p{"blow_up", square_grid(21, 1.0), {}};
  p.stage.t0 = 0;
  p.stage.t1 = 5000.0;
  p.stage.dynamics = single_integrator(2, 1.0, 0.0);
  p.stage.terminal = Source::field(sample(p.grid, [](auto x) { return std::sin(7 * x[0]) * std::cos(9 * x[1]); }));
  set.cfl = 40.0;
  set.rk_order = 1;
  set.dissipation = Dissipation::local_lf;
  return p;
}

/// 2-D: the drone of specs/drone.stl (Example 1) (x' = u + d, u in ball(0, 1),
/// d in box([-1.1,-1.1],[2,2])), reach-avoid (in_range U pad) | G in_range,
/// 201 x 201 nodes, T = 1 (a slice of the 10 s problem).
inline BenchProblem drone2d(std::size_t n = 201, double T = 1.0) {
  BenchProblem p{"drone2d", Grid({Axis{"px", -12, 12, n, false}, Axis{"py", -12, 12, n, false}}), {}};
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(2, 2, 2));
  dyn->g(0, 0) = dyn->g(1, 1) = Source::constant(1.0);
  dyn->dcoef(0, 0) = dyn->dcoef(1, 1) = Source::constant(1.0);
  dyn->U.factors = {SetFactor::ball(0, {0.0, 0.0}, 1.0)};
  dyn->Dset.factors = {SetFactor::box(0, {-1.1, -1.1}, {2.0, 2.0})};
  const Grid& g = p.grid;
  auto pad = sample(g, [](auto x) {  // an L: union of two boxes, as a (non-exact) signed distance
    auto box = [&](double x0, double y0, double x1, double y1) {
      return std::min(std::min(x[0] - x0, x1 - x[0]), std::min(x[1] - y0, y1 - x[1]));
    };
    return std::max(box(-1, 5, 6, 6), box(5, -1, 6, 6));
  });
  auto range = sample(g, [](auto x) { return 9 - std::hypot(x[0], x[1]); });
  p.stage.name = "comm_or_land";
  p.stage.t0 = 0;
  p.stage.t1 = T;
  p.stage.dynamics = dyn;
  p.stage.target = Source::field(pad);
  p.stage.constraint = Source::field(range);
  p.stage.terminal = Source::field(range);
  return p;
}

/// 3-D: Air3D (air3d_stage) on 51 x 40 x 50 nodes, T = 2.8.
inline BenchProblem air3d(double T = 2.8) {
  BenchProblem p{"air3d", air3d_grid(51, 40, 50), {}};
  p.stage = air3d_stage(p.grid, T);
  p.stage.name = "avoid";
  return p;
}

/// 4-D: two robots (specs/warehouse.stl, Example 2 dynamics): x' = (uA, uB) + d,
/// uA in ball(0, 1), uB in ball(0, 0.5), d in ball(0, 0.2) (4-D);
/// reach-avoid q U rA on 41 x 21 x 41 x 21 nodes, T = 1 (18 steps: setup amortized).
inline BenchProblem robots4d(double T = 1.0) {
  BenchProblem p{"robots4d", Grid({Axis{"ax", 0, 20, 41, false}, Axis{"ay", 0, 4, 21, false},
                                   Axis{"bx", 0, 20, 41, false}, Axis{"by", 0, 4, 21, false}}),
                 {}};
  const Grid& g = p.grid;
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(4, 4, 4));
  for (std::size_t i = 0; i < 4; ++i) {
    dyn->g(i, i) = Source::constant(1.0);
    dyn->dcoef(i, i) = Source::constant(1.0);
  }
  dyn->U.factors = {SetFactor::ball(0, {0.0, 0.0}, 1.0), SetFactor::ball(2, {0.0, 0.0}, 0.5)};
  dyn->Dset.factors = {SetFactor::ball(0, {0.0, 0.0, 0.0, 0.0}, 0.2)};
  p.stage.name = "either";
  p.stage.t0 = 0;
  p.stage.t1 = T;
  p.stage.dynamics = dyn;
  p.stage.target = Source::field(sample(g, [](auto x) { return 1.0 - std::hypot(x[0] - 19.5, x[1] - 2); }));
  p.stage.constraint = Source::field(sample(g, [](auto x) {
    return std::min({x[1] - 0.5, 3.5 - x[1], x[3] - 0.5, 3.5 - x[3], std::hypot(x[0] - x[2], x[1] - x[3]) - 0.5});
  }));
  p.stage.terminal = Source::constant(-kInf);
  return p;
}

}  // namespace hjc::bench
