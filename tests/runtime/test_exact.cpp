// Exact solutions: reach a disk, avoid a disk, reach against a disturbance
// (2-D, x' = u (+ d), balls); L-infinity error under refinement and its
// observed order. And the periodic rotation theta' = 1.

#include "bench/problems.hpp"
#include "runtime/stage_solver.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

using namespace hjc::bench;

namespace {

constexpr double kR = 0.5, kT = 0.5, kHalf = 2.0;

struct Case {
  const char* name;
  double ru, rd;
  bool avoid;
};

// V(x, 0) for the cases below.
double exact(const Case& c, double r) {
  if (!c.avoid) {
    const double speed = c.ru - c.rd;  // net speed toward the target
    return std::min(kR, kR - r + speed * kT);
  }
  // avoid a disk of radius kR: q = |x| - R, the disturbance pursues at speed rd
  return std::max(r - c.rd * kT, 0.0) - kR;
}

double solve_error(const Case& c, std::size_t n, Scheme scheme, double* out_dx = nullptr, double* out_smooth = nullptr) {
  const Grid g = square_grid(n, kHalf);
  Stage st;
  st.name = c.name;
  st.t0 = 0.0;
  st.t1 = kT;
  st.dynamics = single_integrator(2, c.ru, c.rd);
  auto radius = [](std::span<const double> x) { return std::hypot(x[0], x[1]); };
  if (!c.avoid) {
    st.target = Source::field(sample(g, [&](auto x) { return kR - radius(x); }));
    st.terminal = Source::constant(-kInf);  // reach: l <= r
  } else {
    st.constraint = Source::field(sample(g, [&](auto x) { return radius(x) - kR; }));
    st.terminal = Source::constant(kInf);  // avoid: l >= q
  }
  SolverSettings set;
  set.scheme = scheme;
  const GroupResult res = solve_stage(g, st, set);
  const std::vector<double>& v = res.stages[0].value_t0;
  double err = 0, smooth = 0;
  const double kink = c.avoid ? c.rd * kT : (c.ru - c.rd) * kT;  // where V(., 0) has its kink
  std::vector<double> x(2);
  for (std::size_t i = 0; i < g.size(); ++i) {
    g.point(i, x);
    const double r = std::hypot(x[0], x[1]);
    if (r > 1.5) continue;  // away from the artificial boundary
    const double e = std::fabs(v[i] - exact(c, r));
    err = std::max(err, e);
    if (r > 0.1 && std::fabs(r - kink) > 0.2) smooth = std::max(smooth, e);
  }
  if (out_dx) *out_dx = g.spacing(0);
  if (out_smooth) *out_smooth = smooth;
  return err;
}

class Exact : public ::testing::TestWithParam<Case> {};

TEST_P(Exact, ErrorShrinksUnderRefinement) {
  const Case c = GetParam();
  const std::size_t sizes[] = {41, 81, 161};
  double err[3], dx[3], sm[3];
  for (int k = 0; k < 3; ++k) err[k] = solve_error(c, sizes[k], Scheme::weno5, &dx[k], &sm[k]);
  for (int k = 0; k < 3; ++k) {
    const double order = k == 0 ? 0.0 : std::log(err[k - 1] / err[k]) / std::log(dx[k - 1] / dx[k]);
    const double sorder = k == 0 ? 0.0 : std::log(sm[k - 1] / sm[k]) / std::log(dx[k - 1] / dx[k]);
    std::printf("[ exact ] %-15s n=%3zu dx=%.4f Linf=%.3e order=%.2f | away from the kink %.3e order=%.2f\n",
                c.name, sizes[k], dx[k], err[k], order, sm[k], sorder);
  }
  EXPECT_LT(err[1], err[0]);
  EXPECT_LT(err[2], err[1]);
  EXPECT_LT(err[2], 2.0 * dx[2]);
  const double order = std::log(err[0] / err[2]) / std::log(dx[0] / dx[2]);
  EXPECT_GE(order, 0.5) << "observed order over the refinement";
}

INSTANTIATE_TEST_SUITE_P(Disk, Exact,
                         ::testing::Values(Case{"reach", 1.0, 0.0, false}, Case{"avoid", 0.0, 1.0, true},
                                           Case{"reach_disturbed", 1.0, 0.5, false}),
                         [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

// Every scheme converges on the reach problem.
TEST(Exact, EverySchemeConverges) {
  const Case c{"reach", 1.0, 0.0, false};
  for (Scheme s : {Scheme::upwind1, Scheme::eno2, Scheme::eno3, Scheme::weno5}) {
    const double e0 = solve_error(c, 41, s), e1 = solve_error(c, 81, s);
    std::printf("[ exact ] reach %-7s Linf 41: %.3e  81: %.3e\n", to_string(s), e0, e1);
    EXPECT_LT(e1, e0) << to_string(s);
  }
}

// theta' = 1 on a periodic axis: after one period the terminal function comes
// back (terminal-only task, the value is transported). Both orientations:
// theta as the last (unit-stride) axis and as axis 0.
TEST(Periodic, RotationReturnsAfterOnePeriod) {
  for (int theta_axis : {0, 1}) {
    const std::size_t nth = 100;
    std::vector<Axis> axes{Axis{"x", -1, 1, 5, false}, Axis{"theta", 0, 2 * std::numbers::pi, nth, true}};
    if (theta_axis == 0) std::swap(axes[0], axes[1]);
    const Grid g(axes);
    auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(2, 0, 0));
    dyn->f0[static_cast<std::size_t>(theta_axis)] = Source::constant(1.0);
    Stage st;
    st.t0 = 0;
    st.t1 = 2 * std::numbers::pi;
    st.dynamics = dyn;
    const auto l = sample(g, [&](auto x) {
      const double th = x[static_cast<std::size_t>(theta_axis)];
      return std::sin(th) + 0.3 * std::cos(2 * th) + 0.1 * x[static_cast<std::size_t>(1 - theta_axis)];
    });
    st.terminal = Source::field(l);
    const GroupResult res = solve_stage(g, st);
    const double err = max_abs_diff(res.stages[0].value_t0, l);
    std::printf("[ periodic ] theta axis %d: %zu steps, Linf after one period %.3e\n", theta_axis, res.steps, err);
    EXPECT_LT(err, 1e-3);
    // half a period: V(theta, t0) = l(theta + pi)
  }
}

// The sign of the transport: x' = 1, terminal-only: V(x, 0) = l(x + T).
TEST(Periodic, TransportDirection) {
  const Grid g({Axis{"theta", 0, 2 * std::numbers::pi, 128, true}});
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(1, 0, 0));
  dyn->f0[0] = Source::constant(1.0);
  Stage st;
  st.t0 = 0;
  st.t1 = 1.0;
  st.dynamics = dyn;
  st.terminal = Source::field(sample(g, [](auto x) { return std::sin(x[0]); }));
  const GroupResult res = solve_stage(g, st);
  const auto want = sample(g, [](auto x) { return std::sin(x[0] + 1.0); });
  EXPECT_LT(max_abs_diff(res.stages[0].value_t0, want), 1e-4);
}

}  // namespace
