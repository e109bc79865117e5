// runtime/interpolate: multilinear values and gradients, periodic wrap, errors outside the grid.
#include "runtime/interpolate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

using hjc::rt::Axis;

namespace {

double coord(const Axis& a, std::size_t i) {
  const double h = a.periodic ? (a.hi - a.lo) / static_cast<double>(a.nodes) : (a.hi - a.lo) / static_cast<double>(a.nodes - 1);
  return a.lo + static_cast<double>(i) * h;
}

std::vector<double> sample(const std::vector<Axis>& axes, double (*f)(double, double)) {
  std::vector<double> v;
  for (std::size_t i = 0; i < axes[0].nodes; ++i)
    for (std::size_t j = 0; j < axes[1].nodes; ++j) v.push_back(f(coord(axes[0], i), coord(axes[1], j)));
  return v;
}

}  // namespace

TEST(Interpolate, ExactOnBilinearFunctions) {
  std::vector<Axis> axes{{"x", -1, 1, 5, false}, {"y", 0, 3, 4, false}};
  auto f = [](double x, double y) { return 2 * x - 3 * y + 0.5 * x * y + 1; };
  auto v = sample(axes, +f);
  for (double x : {-1.0, -0.3, 0.0, 0.77, 1.0})
    for (double y : {0.0, 0.4, 1.5, 2.99, 3.0}) {
      std::vector<double> p{x, y};
      EXPECT_NEAR(hjc::rt::interpolate(axes, v, p), f(x, y), 1e-12) << x << "," << y;
    }
}

TEST(Interpolate, GradientOfLinearFunctionIsExact) {
  std::vector<Axis> axes{{"x", -1, 1, 5, false}, {"y", 0, 3, 4, false}};
  auto f = [](double x, double y) { return 2 * x - 3 * y + 1; };
  auto v = sample(axes, +f);
  for (double x : {-1.0, -0.3, 1.0}) {
    std::vector<double> p{x, 2.2};
    auto g = hjc::rt::interpolate_gradient(axes, v, p);
    ASSERT_EQ(g.size(), 2u);
    EXPECT_NEAR(g[0], 2.0, 1e-12);
    EXPECT_NEAR(g[1], -3.0, 1e-12);
  }
}

TEST(Interpolate, GradientConvergesOnSmoothFunctions) {
  double err_coarse = 0, err_fine = 0;
  for (std::size_t n : {21u, 41u}) {
    std::vector<Axis> axes{{"x", 0, 2, n, false}, {"y", 0, 2, n, false}};
    auto v = sample(axes, [](double x, double y) { return std::sin(x) * std::cos(y); });
    std::vector<double> p{0.73, 1.21};
    auto g = hjc::rt::interpolate_gradient(axes, v, p);
    double e = std::abs(g[0] - std::cos(0.73) * std::cos(1.21)) + std::abs(g[1] + std::sin(0.73) * std::sin(1.21));
    (n == 21 ? err_coarse : err_fine) = e;
  }
  EXPECT_LT(err_fine, err_coarse / 3.0);  // second order, not first
}

TEST(Interpolate, PeriodicAxisWraps) {
  const double two_pi = 2 * std::numbers::pi;
  std::vector<Axis> axes{{"psi", 0, two_pi, 64, true}};
  std::vector<double> v;
  for (std::size_t i = 0; i < 64; ++i) v.push_back(std::cos(coord(axes[0], i)));
  for (double x : {0.1, two_pi - 0.05, two_pi, 7.0, -0.4, 3 * two_pi + 1.0}) {
    std::vector<double> p{x};
    EXPECT_NEAR(hjc::rt::interpolate(axes, v, p), std::cos(x), 2e-3) << x;
    EXPECT_NEAR(hjc::rt::interpolate_gradient(axes, v, p)[0], -std::sin(x), 5e-3) << x;
  }
}

TEST(Interpolate, OutsideTheGridIsAnErrorNamingTheAxis) {
  std::vector<Axis> axes{{"x", -6, 6, 13, false}};
  std::vector<double> v(13, 1.0);
  std::vector<double> p{6.5};
  try {
    (void)hjc::rt::interpolate(axes, v, p);
    FAIL() << "no error";
  } catch (const hjc::rt::OutsideGrid& e) {
    EXPECT_NE(std::string(e.what()).find("x = 6.5 is outside the grid"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[-6, 6]"), std::string::npos) << e.what();
  }
  std::vector<double> nan{std::nan("")};
  EXPECT_THROW((void)hjc::rt::interpolate(axes, v, nan), hjc::rt::OutsideGrid);
  std::vector<double> edge{6.0};  // the upper bound itself is inside
  EXPECT_DOUBLE_EQ(hjc::rt::interpolate(axes, v, edge), 1.0);
  std::vector<double> two{0.0, 0.0};
  EXPECT_THROW((void)hjc::rt::interpolate(axes, v, two), std::invalid_argument);
}

TEST(Interpolate, InfiniteValuesAtUnusedCornersDoNotPoison) {
  std::vector<Axis> axes{{"x", 0, 2, 3, false}};
  std::vector<double> v{1.0, 2.0, INFINITY};
  std::vector<double> p{1.0};
  EXPECT_DOUBLE_EQ(hjc::rt::interpolate(axes, v, p), 2.0);
}
