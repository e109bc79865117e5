// Coefficients of one axis (Source::axis_field) against the same
// coefficients as whole-grid fields: V bitwise the same, in both precisions,
// both dissipations, any thread count, for axes inside the block plan's
// blocks (k > m: spread once) and across them (k <= m: spread per block);
// the pointwise coefficients (simulate, controllers) the same; and bad axis
// fields refused. A negative control shows the comparison can fail.

#include "bench/problems.hpp"
#include "runtime/blocks.hpp"
#include "runtime/pointwise.hpp"
#include "runtime/solve_error.hpp"
#include "runtime/stage_solver.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace hjc::bench;
using namespace hjc::rt;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

namespace {

// One axis's values of f, and the whole-grid field of the same values.
std::vector<double> along(const Grid& g, int axis, double (*f)(double)) {
  std::vector<double> v(g.extent(axis));
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = f(g.coord(axis, i));
  return v;
}

Source spread(const Grid& g, int axis, const std::vector<double>& values) {
  std::vector<double> all(g.size());
  for (std::size_t i = 0; i < all.size(); ++i)
    all[i] = values[g.multi(i)[static_cast<std::size_t>(axis)]];
  return Source::field(std::move(all));
}

// Air3D-like dynamics on (x, y, theta): every coefficient of one axis, on
// each of the three axes, some of them twice.
std::shared_ptr<Dynamics> dynamics(const Grid& g, bool as_axis_fields, bool perturb = false) {
  auto d = std::make_shared<Dynamics>(Dynamics::zeros(3, 2, 1));
  auto coef = [&](int axis, double (*f)(double)) {
    std::vector<double> v = along(g, axis, f);
    if (perturb) v[v.size() / 2] += 1e-5;  // one value, a few ulps of a float
    return as_axis_fields ? Source::axis_field(axis, v) : spread(g, axis, v);
  };
  d->f0[0] = coef(2, [](double th) { return -1 + std::cos(th); });
  d->f0[1] = coef(2, [](double th) { return std::sin(th); });
  d->g(0, 0) = coef(1, [](double y) { return y; });
  d->g(1, 0) = coef(0, [](double x) { return -x; });
  d->g(2, 0) = Source::constant(1.0);
  d->g(2, 1) = coef(0, [](double x) { return 0.5 + 0.25 * x * x; });
  d->g(0, 1) = coef(2, [](double th) { return 0.2 * std::cos(2 * th); });
  d->dcoef(2, 0) = coef(1, [](double y) { return 1 + 0.1 * y; });
  d->U.factors = {SetFactor::box(0, {-1.0}, {1.0}), SetFactor::box(1, {-0.5}, {0.5})};
  d->Dset.factors = {SetFactor::box(0, {-1.0}, {1.0})};
  return d;
}

Grid grid3(std::size_t nx) {
  return Grid({Axis{"x", -5, 5, nx, false}, Axis{"y", -5, 5, 17, false}, Axis{"theta", -M_PI, M_PI, 16, true}});
}

std::vector<double> solve(const Grid& g, bool as_axis_fields, const SolverSettings& s, bool perturb = false) {
  const Source target = Source::field(sample(g, [](auto x) { return std::hypot(x[0], x[1]) - 1.5; }));
  Stage st{"avoid", 0, 0.8, dynamics(g, as_axis_fields, perturb), Source::constant(-kInf), target, target, {}};
  return solve_stage(g, st, s).stages[0].value_t0;
}

struct Case {
  Precision precision;
  Dissipation dissipation;
  int threads;
};

class AxisFields : public ::testing::TestWithParam<Case> {};

TEST_P(AxisFields, SolveAsTheWholeGridFieldsDo) {
  const Case c = GetParam();
  SolverSettings s;
  s.precision = c.precision;
  s.dissipation = c.dissipation;
  s.threads = c.threads;
  const Grid g = grid3(21);
  const BlockPlan plan(g);
  ASSERT_EQ(plan.m, 0);  // x across blocks (spread per block), y and theta inside them
  const auto whole = solve(g, false, s);
  const auto axes = solve(g, true, s);
  EXPECT_TRUE(bitwise_equal(whole, axes));
  // negative control: one coefficient value a little off changes V
  EXPECT_FALSE(bitwise_equal(whole, solve(g, true, s, /*perturb=*/true)));
}

INSTANTIATE_TEST_SUITE_P(Both, AxisFields,
                         ::testing::Values(Case{Precision::float64, Dissipation::global_lf, 1},
                                           Case{Precision::float64, Dissipation::local_lf, 2},
                                           Case{Precision::float32, Dissipation::global_lf, 2},
                                           Case{Precision::float32, Dissipation::local_lf, 1}));

TEST(AxisFieldsBlocks, AnAxisInsideTheBlocksAndOneAcross) {
  // 3 x 300 x 16 nodes: y and theta's stride 4800 > 4096, so m = 1 and y is
  // across blocks too; theta inside them
  const Grid g({Axis{"x", -5, 5, 3, false}, Axis{"y", -5, 5, 300, false}, Axis{"theta", -M_PI, M_PI, 16, true}});
  ASSERT_EQ(BlockPlan(g).m, 1);
  SolverSettings s;
  s.threads = 2;
  EXPECT_TRUE(bitwise_equal(solve(g, false, s), solve(g, true, s)));
}

TEST(AxisFieldsPointwise, CoefficientsAtNodesAndPointsAreTheFields) {
  const Grid g = grid3(9);
  const auto whole = dynamics(g, false), axes = dynamics(g, true);
  for (std::size_t node : {std::size_t{0}, std::size_t{77}, g.size() - 1}) {
    const AffineCoefficients a = coefficients_at(*whole, g, node, 0.0), b = coefficients_at(*axes, g, node, 0.0);
    EXPECT_EQ(a.f0, b.f0);
    EXPECT_EQ(a.G, b.G);
    EXPECT_EQ(a.D, b.D);
  }
  const std::vector<double> x{0.3, -1.7, 2.9};
  const AffineCoefficients a = coefficients_at_point(*whole, g, x, 0.0), b = coefficients_at_point(*axes, g, x, 0.0);
  for (std::size_t i = 0; i < a.G.size(); ++i) EXPECT_NEAR(a.G[i], b.G[i], 1e-14) << i;
  for (std::size_t i = 0; i < a.f0.size(); ++i) EXPECT_NEAR(a.f0[i], b.f0[i], 1e-14) << i;
}

TEST(AxisFieldsErrors, WrongSizeAxisAndNonFiniteValuesAreRefused) {
  const Grid g = grid3(9);
  auto solve_with = [&](Source c) {
    auto d = dynamics(g, true);
    d->f0[0] = std::move(c);
    Stage st{"s", 0, 0.1, d, Source::constant(-kInf), Source::constant(1.0), Source::constant(1.0), {}};
    return solve_stage(g, st);
  };
  EXPECT_THAT([&] { solve_with(Source::axis_field(1, std::vector<double>(5, 1.0))); },
              ThrowsMessage<SolveError>(HasSubstr("f0[0] has 5 values, axis 1 17 nodes")));
  EXPECT_THAT([&] { solve_with(Source::axis_field(3, std::vector<double>(16, 1.0))); },
              ThrowsMessage<SolveError>(HasSubstr("f0[0] varies along axis 3, the grid has 3")));
  std::vector<double> bad(17, 1.0);
  bad[4] = std::nan("");
  EXPECT_THAT([&] { solve_with(Source::axis_field(1, bad)); },
              ThrowsMessage<SolveError>(HasSubstr("f0[0] is nan at y=-2.5 (node 4 of 17 along y)")));
  // a tube is never an axis field
  auto d = dynamics(g, true);
  Stage st{"s", 0, 0.1, d, Source::axis_field(0, std::vector<double>(9, 1.0)), Source::constant(1.0),
           Source::constant(1.0), {}};
  EXPECT_THAT([&] { solve_stage(g, st); }, ThrowsMessage<SolveError>(HasSubstr("target r cannot vary along one axis")));
}

}  // namespace
