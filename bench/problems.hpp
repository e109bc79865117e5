#pragma once
// The fixed benchmark problems (also usable by `hjc bench`): each builds a
// grid and one stage; sizes are fixed so figures compare across commits.

#include "runtime/grid.hpp"
#include "runtime/problem.hpp"

#include <cmath>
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

inline std::vector<double> sample(const Grid& g, const std::function<double(std::span<const double>)>& f) {
  std::vector<double> out(g.size());
  std::vector<double> x(static_cast<std::size_t>(g.dims()));
  for (std::size_t i = 0; i < g.size(); ++i) {
    g.point(i, x);
    out[i] = f(x);
  }
  return out;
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

/// 3-D: Air3D of specs/air3d.stl, 51 x 40 x 50 nodes (psi periodic), T = 2.8,
/// avoid: V = G[0, 2.8] far, i.e. q = norm(x, y) - 5, r = -inf, l = +inf.
inline BenchProblem air3d(double T = 2.8) {
  BenchProblem p{"air3d", Grid({Axis{"x", -6, 20, 51, false}, Axis{"y", -10, 10, 40, false},
                                Axis{"psi", 0, 2 * std::numbers::pi, 50, true}}),
                 {}};
  const Grid& g = p.grid;
  const double ve = 5, vp = 5;
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(3, 1, 1));
  dyn->f0[0] = Source::field(sample(g, [&](auto x) { return -ve + vp * std::cos(x[2]); }));
  dyn->f0[1] = Source::field(sample(g, [&](auto x) { return vp * std::sin(x[2]); }));
  dyn->g(0, 0) = Source::field(sample(g, [](auto x) { return x[1]; }));
  dyn->g(1, 0) = Source::field(sample(g, [](auto x) { return -x[0]; }));
  dyn->g(2, 0) = Source::constant(-1.0);
  dyn->dcoef(2, 0) = Source::constant(1.0);
  dyn->U.factors = {SetFactor::box(0, {-1.0}, {1.0})};
  dyn->Dset.factors = {SetFactor::box(0, {-1.0}, {1.0})};
  p.stage.name = "avoid";
  p.stage.t0 = 0;
  p.stage.t1 = T;
  p.stage.dynamics = dyn;
  p.stage.constraint = Source::field(sample(g, [](auto x) { return std::hypot(x[0], x[1]) - 5; }));
  p.stage.terminal = Source::constant(kInf);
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
