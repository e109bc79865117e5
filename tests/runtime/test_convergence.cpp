// Stages solved to convergence (Stage::converge: an unbounded window of a
// time-invariant problem) against exact values: x' = u + d, |u| <= 1,
// |d| <= 0.5 (the controller outruns the disturbance by 0.5).
//   G[0,inf) (1 - |x|): the controller holds any x, so V = 1 - |x|.
//   F[0,inf) (0.2 - |x - 2|): every x reaches the pad, so V = 0.2.
// And what does not converge (a target that keeps rising), what may not
// be solved so (a time-dependent coefficient), the criterion's
// independence of the step size, and the window's checkpoints.

#include "bench/problems.hpp"
#include "runtime/convergence.hpp"
#include "runtime/solve_error.hpp"
#include "runtime/stage_solver.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace hjc::bench;
using namespace hjc::rt;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

namespace {

struct Line {
  Grid grid{{Axis{"x", -4, 4, 161, false}}};  // h = 0.05
  std::shared_ptr<Dynamics> dyn = std::make_shared<Dynamics>(Dynamics::zeros(1, 1, 1));
  Line() {
    dyn->g(0, 0) = Source::constant(1.0);
    dyn->dcoef(0, 0) = Source::constant(1.0);
    dyn->U.factors = {SetFactor::box(0, {-1.0}, {1.0})};
    dyn->Dset.factors = {SetFactor::box(0, {-0.5}, {0.5})};
  }
  double x(std::size_t i) const { return grid.coord(0, i); }
};

Stage converging(const Line& L, Source r, Source q, Source l, double longest, double tol = 1e-4) {
  Stage st{"forever", 0, longest, L.dyn, std::move(r), std::move(q), std::move(l), {}};
  st.converge = Stage::Convergence{tol, 1.0};
  return st;
}

TEST(Convergence, AlwaysHoldsWhatTheControllerCanHold) {
  Line L;
  const auto q = Source::field(sample(L.grid, [](auto x) { return 1 - std::fabs(x[0]); }));
  const auto res = solve_stage(L.grid, converging(L, Source::constant(-kInf), q, q, 50));
  const auto& s = res.stages[0];
  ASSERT_TRUE(s.convergence);
  double worst = 0;
  for (std::size_t i = 0; i < s.value_t0.size(); ++i)
    if (std::fabs(L.x(i)) <= 3.5) worst = std::max(worst, std::fabs(s.value_t0[i] - (1 - std::fabs(L.x(i)))));
  std::printf("[ G[0,inf) ] converged after %g, residual %.2e, largest error %.2e\n", s.convergence->time,
              s.convergence->residual, worst);
  EXPECT_LT(worst, 0.05);  // a cell at the kink x = 0
  EXPECT_LE(s.convergence->residual, 1e-4);
  EXPECT_LT(s.convergence->time, 50.0);
  EXPECT_EQ(s.convergence->residual_field.size(), L.grid.size());
  for (double r : s.convergence->residual_field) EXPECT_LE(r, 1e-4);
}

TEST(Convergence, EventuallyReachesThePadFromAnywhere) {
  Line L;
  const auto r = Source::field(sample(L.grid, [](auto x) { return 0.2 - std::fabs(x[0] - 2); }));
  const auto res = solve_stage(L.grid, converging(L, r, Source::constant(kInf), r, 60));
  const auto& s = res.stages[0];
  ASSERT_TRUE(s.convergence);
  const std::size_t at = 60;  // x = -1
  ASSERT_NEAR(L.x(at), -1.0, 1e-12);
  std::printf("[ F[0,inf) ] V(-1) = %.5f (exact 0.2), converged after %g, zero set settled at %g\n",
              s.value_t0[at], s.convergence->time, s.convergence->zero_set_time);
  EXPECT_NEAR(s.value_t0[at], 0.2, 0.01);
  // from x = -1 the pad's edge (1.8) is 2.8 away at speed 0.5: V(-1) < 0 until then
  EXPECT_GE(s.convergence->zero_set_time, 5.0);
  EXPECT_GE(s.convergence->time, s.convergence->zero_set_time);
}

TEST(Convergence, TheCriterionDoesNotDependOnTheStepSize) {
  Line L;
  const auto r = Source::field(sample(L.grid, [](auto x) { return 0.2 - std::fabs(x[0] - 2); }));
  SolverSettings fine;
  fine.cfl = 0.3;
  const auto a = solve_stage(L.grid, converging(L, r, Source::constant(kInf), r, 60)).stages[0];
  const auto b = solve_stage(L.grid, converging(L, r, Source::constant(kInf), r, 60), fine).stages[0];
  EXPECT_EQ(a.convergence->time, b.convergence->time);  // the same checkpoint: a whole number of windows
  EXPECT_EQ(a.convergence->time, std::round(a.convergence->time));
}

TEST(Convergence, ARisingTargetDoesNotConvergeAndSaysSo) {
  // r = x under a steady drift x' = 1 + u + d with u in [0, 1]: the best
  // reachable x grows by at least 0.5 per unit of time, for ever
  Line L;
  auto d = std::make_shared<Dynamics>(*L.dyn);
  d->f0[0] = Source::constant(1.0);
  d->U.factors = {SetFactor::box(0, {0.0}, {1.0})};
  const auto r = Source::field(sample(L.grid, [](auto x) { return x[0]; }));
  Stage st = converging(L, r, Source::constant(kInf), r, 5);
  st.dynamics = d;
  EXPECT_THAT([&] { solve_stage(L.grid, st); },
              ThrowsMessage<SolveError>(AllOf(HasSubstr("has not converged within 5 (the longest it may take)"),
                                              HasSubstr("above the tolerance 0.0001"))));
}

TEST(Convergence, ATighterToleranceTakesLongerOrFails) {
  Line L;
  const auto r = Source::field(sample(L.grid, [](auto x) { return 0.2 - std::fabs(x[0] - 2); }));
  const auto loose = solve_stage(L.grid, converging(L, r, Source::constant(kInf), r, 60, 1e-2)).stages[0];
  const auto tight = solve_stage(L.grid, converging(L, r, Source::constant(kInf), r, 60, 1e-6)).stages[0];
  EXPECT_LE(loose.convergence->time, tight.convergence->time);
  // negative control: a longest time below what the pad needs fails
  EXPECT_THROW(solve_stage(L.grid, converging(L, r, Source::constant(kInf), r, 3)), SolveError);
}

TEST(Convergence, WhatCannotBeSolvedSoIsRefused) {
  Line L;
  const auto q = Source::field(sample(L.grid, [](auto x) { return 1 - std::fabs(x[0]); }));
  auto d = std::make_shared<Dynamics>(*L.dyn);
  d->f0[0] = Source::time_field([](double t, std::span<double> out) { std::fill(out.begin(), out.end(), 0.1 * t); });
  Stage st = converging(L, Source::constant(-kInf), q, q, 10);
  st.dynamics = d;
  EXPECT_THAT([&] { solve_stage(L.grid, st); },
              ThrowsMessage<SolveError>(HasSubstr("cannot be solved to convergence: its dynamics depend on t")));
  Stage snap = converging(L, Source::constant(-kInf), q, q, 10);
  snap.output_times = {5};
  EXPECT_THAT([&] { solve_stage(L.grid, snap); }, ThrowsMessage<SolveError>(HasSubstr("keeps no snapshot (at t = 5)")));
  Stage wide = converging(L, Source::constant(-kInf), q, q, 10);
  wide.converge->window = 20;
  EXPECT_THAT([&] { solve_stage(L.grid, wide); },
              ThrowsMessage<SolveError>(HasSubstr("the convergence window must be in (0, 10], got 20")));
}

TEST(Convergence, WindowChangeKernel) {
  const double before[4] = {1.0, -0.5, 0.25, 0.0};
  const float now[4] = {1.0f, 0.5f, 0.25f, -0.125f};
  const WindowChange c = window_change(now, before, 0, 4);
  EXPECT_EQ(c.largest, 1.0);
  EXPECT_EQ(c.at, 1u);
  EXPECT_EQ(c.sign_changes, 2u);  // -0.5 -> 0.5 and 0 -> -0.125
  const double nan_now[1] = {std::nan("")};
  EXPECT_TRUE(std::isinf(window_change(nan_now, before, 0, 1).largest));
  EXPECT_EQ(merge(window_change(now, before, 0, 1), window_change(now, before, 1, 4)).largest, 1.0);
  EXPECT_EQ(c.banded, c.largest);  // no band: every node counts
}

// A band restricts the criterion to the nodes where |V| <= band; the
// largest change anywhere is still reported, and NaN counts inside.
TEST(Convergence, WindowChangeKernelWithABand) {
  const double before[5] = {10.0, 0.1, -0.2, 0.05, 7.0};
  const double now[5] = {12.0, 0.15, -0.1, 0.05, 7.5};
  const WindowChange c = window_change(now, before, 0, 5, 1.0);
  EXPECT_EQ(c.largest, 2.0);  // node 0, |V| = 12: outside the band
  EXPECT_EQ(c.at, 0u);
  EXPECT_NEAR(c.banded, 0.1, 1e-15);  // node 2, the largest inside
  EXPECT_EQ(c.banded_at, 2u);
  const WindowChange halves = merge(window_change(now, before, 0, 2, 1.0), window_change(now, before, 2, 5, 1.0));
  EXPECT_EQ(halves.banded, c.banded);
  EXPECT_EQ(halves.banded_at, 2u);
  EXPECT_EQ(halves.largest, 2.0);
  const double nan_now[1] = {std::nan("")};
  EXPECT_TRUE(std::isinf(window_change(nan_now, before, 0, 1, 1.0).banded));
}

}  // namespace
