// The error estimate's pieces (compiler/estimate/): the coarser grid, values
// carried from it to the finer nodes, the closing of the differences, the
// stored rounding, and the estimator on arrays whose errors are known.
#include "compiler/estimate/coarse_grid.hpp"
#include "compiler/estimate/error_estimate.hpp"
#include "compiler/estimate/morphology.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using hjc::rt::Axis;
namespace est = hjc::estimate;

/// f at every node of `axes` (row-major).
template <class F>
std::vector<double> sampled(const std::vector<Axis>& axes, F f) {
  std::vector<double> out;
  const Axis& y = axes.back();  // one axis: the same, with y = 0
  const std::size_t ny = axes.size() > 1 ? y.nodes : 1;
  for (std::size_t i = 0; i < axes.front().nodes; ++i)
    for (std::size_t j = 0; j < ny; ++j) out.push_back(f(axes.front().coord(i), axes.size() > 1 ? y.coord(j) : 0.0));
  return out;
}

}  // namespace

TEST(CoarseGrid, HalvesTheNodesSoThatOddCountsShareEveryOtherNode) {
  const std::vector<Axis> fine{{"x", -2, 2, 41, false}, {"y", 0, 1, 40, false}, {"psi", 0, 6, 50, true}};
  const auto c = est::coarse_axes(fine);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].nodes, 21u);
  EXPECT_EQ(c[1].nodes, 20u);
  EXPECT_EQ(c[2].nodes, 25u);
  EXPECT_DOUBLE_EQ(c[0].spacing(), 2 * fine[0].spacing());  // 41 -> 21: every other node
  EXPECT_DOUBLE_EQ(c[2].spacing(), 2 * fine[2].spacing());  // periodic 50 -> 25
  EXPECT_EQ(c[0].lo, -2.0);
  EXPECT_EQ(c[0].hi, 2.0);
  EXPECT_TRUE(c[2].periodic);
}

TEST(CoarseGrid, TooFewNodesForACoarserGridAreAClearError) {
  try {
    (void)est::coarse_axes(std::vector<Axis>{{"x", 0, 1, 21, false}, {"v", 0, 1, 4, false}});
    FAIL() << "4 nodes accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("axis v has 4 nodes"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("use at least 5"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)est::coarse_axes(std::vector<Axis>{{"psi", 0, 1, 7, true}}), std::invalid_argument);
  EXPECT_NO_THROW((void)est::coarse_axes(std::vector<Axis>{{"x", 0, 1, 5, false}, {"psi", 0, 1, 8, true}}));
}

// Multilinear interpolation reproduces a multilinear function exactly: on
// an odd axis (shared nodes copied), an even one (interpolated) and a
// periodic one (wrapped, here with a function periodic on it).
TEST(Prolong, ReproducesABilinearFunctionOnOddAndEvenAxes) {
  for (std::size_t n : {41u, 40u}) {
    const std::vector<Axis> fine{{"x", -2, 2, n, false}, {"y", 0, 3, 17, false}};
    const auto coarse = est::coarse_axes(fine);
    auto f = [](double x, double y) { return 1.5 + 2 * x - y + 0.25 * x * y; };
    const auto carried = est::prolong(coarse, sampled(coarse, f), fine);
    const auto exact = sampled(fine, f);
    ASSERT_EQ(carried.size(), exact.size());
    for (std::size_t i = 0; i < exact.size(); ++i) EXPECT_NEAR(carried[i], exact[i], 1e-12) << "n " << n << " node " << i;
  }
  // shared nodes are the coarse values themselves, to the last bit
  const std::vector<Axis> fine{{"x", 0, 1, 9, false}};
  const auto coarse = est::coarse_axes(fine);
  const std::vector<double> v{0.1, 0.7, -3.3, 1e-9, 5.5};
  const auto carried = est::prolong(coarse, v, fine);
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(carried[2 * i], v[i]);
  EXPECT_DOUBLE_EQ(carried[1], 0.5 * (v[0] + v[1]));
}

TEST(Prolong, WrapsAPeriodicAxis) {
  const std::vector<Axis> fine{{"psi", 0, 8, 8, true}};
  const auto coarse = est::coarse_axes(fine);  // 4 nodes at 0, 2, 4, 6
  const std::vector<double> v{1, 2, 3, 4};
  const auto carried = est::prolong(coarse, v, fine);
  const std::vector<double> want{1, 1.5, 2, 2.5, 3, 3.5, 4, 2.5};  // the last node lies between 6 and 8 = 0
  ASSERT_EQ(carried.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_DOUBLE_EQ(carried[i], want[i]) << i;
}

TEST(Morphology, ClosingFillsADipWithoutWideningWhatIsLarge) {
  const std::vector<Axis> line{{"x", 0, 1, 11, false}};
  //                      0  1  2  3  4  5  6  7  8  9  10
  std::vector<double> v{0, 0, 0, 4, 5, 0, 6, 3, 0, 0, 0};  // a zero crossing at node 5
  est::close(line, v, 1);
  const std::vector<double> want{0, 0, 0, 4, 5, 5, 6, 3, 0, 0, 0};
  EXPECT_EQ(v, want);
  std::vector<double> d{0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0};
  est::dilate(line, d, 2);
  EXPECT_EQ(d, (std::vector<double>{0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0}));
  est::erode(line, d, 1);
  EXPECT_EQ(d, (std::vector<double>{0, 0, 0, 0, 1, 1, 1, 0, 0, 0, 0}));
}

TEST(Morphology, BoxesInTwoDimensionsAndAcrossAPeriodicSeam) {
  const std::vector<Axis> grid{{"x", 0, 1, 5, false}, {"psi", 0, 1, 4, true}};
  std::vector<double> v(20, 0.0);
  v[0 * 4 + 0] = 1;  // x node 0, psi node 0
  est::dilate(grid, v, 1);
  for (std::size_t i = 0; i < 5; ++i)
    for (std::size_t j = 0; j < 4; ++j)
      EXPECT_EQ(v[i * 4 + j], i <= 1 && j != 2 ? 1.0 : 0.0) << i << "," << j;  // psi wraps: 3, 0, 1
}

// Dilation and erosion are the largest and smallest value over the box of
// nodes within the radius along every axis (periodic axes wrapped), in
// three dimensions, against the box taken node by node.
TEST(Morphology, IsTheBoxExtremumNodeByNode) {
  for (bool periodic_last : {false, true})
    for (std::size_t radius : {1u, 2u}) {
      const std::vector<Axis> grid{{"a", 0, 1, 5, false}, {"b", 0, 1, 6, true}, {"c", 0, 1, 7, periodic_last}};
      std::vector<double> v(5 * 6 * 7);
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::sin(1.7 * static_cast<double>(i * i % 97));
      auto box = [&](std::size_t i, std::size_t j, std::size_t k, bool largest) {
        double best = largest ? -1e300 : 1e300;
        const auto r = static_cast<long>(radius);
        for (long di = -r; di <= r; ++di)
          for (long dj = -r; dj <= r; ++dj)
            for (long dk = -r; dk <= r; ++dk) {
              const long a = static_cast<long>(i) + di, b = (static_cast<long>(j) + dj + 6) % 6;
              long c = static_cast<long>(k) + dk;
              if (periodic_last) c = (c + 7) % 7;
              if (a < 0 || a >= 5 || c < 0 || c >= 7) continue;
              const double x = v[(static_cast<std::size_t>(a) * 6 + static_cast<std::size_t>(b)) * 7 + static_cast<std::size_t>(c)];
              best = largest ? std::max(best, x) : std::min(best, x);
            }
        return best;
      };
      std::vector<double> up = v, down = v;
      est::dilate(grid, up, radius);
      est::erode(grid, down, radius);
      for (std::size_t i = 0; i < 5; ++i)
        for (std::size_t j = 0; j < 6; ++j)
          for (std::size_t k = 0; k < 7; ++k) {
            EXPECT_EQ(up[(i * 6 + j) * 7 + k], box(i, j, k, true)) << i << j << k << " r " << radius;
            EXPECT_EQ(down[(i * 6 + j) * 7 + k], box(i, j, k, false)) << i << j << k << " r " << radius;
          }
    }
}

TEST(StoredError, RoundsUpToAFloatOfEightSignificantBits) {
  for (double e : {1e-12, 3.3e-7, 0.1, 0.18066, 1.0, 2.5, 1234.567, 3e30}) {
    const double s = est::stored_error(e);
    EXPECT_GE(s, e);
    EXPECT_LE(s, e * (1 + std::ldexp(1.0, 1 - est::kStoredBits))) << e;
    EXPECT_EQ(static_cast<double>(static_cast<float>(s)), s) << e;  // exactly a float32
    const std::uint32_t bits = std::bit_cast<std::uint32_t>(static_cast<float>(s));
    EXPECT_EQ(bits & ((1u << (24 - est::kStoredBits)) - 1), 0u) << e;  // the low mantissa bits are zero
  }
  EXPECT_EQ(est::stored_error(0.0), 0.0);
  EXPECT_EQ(est::stored_error(0.25), 0.25);  // already such a float
  EXPECT_EQ(est::stored_error(1e300), static_cast<double>(std::numeric_limits<float>::max()));
}

// A fine array that differs from the coarse one by a known amount away
// from the edges: e is kSafety times the difference (Richardson, order 1),
// whatever its sign; the floor covers what is equal.
TEST(EstimateError, IsTheSafetyFactorTimesTheDifferenceAwayFromTheEdges) {
  const std::vector<Axis> grid{{"x", 0, 1, 31, false}, {"y", 0, 1, 31, false}};
  const auto fine = sampled(grid, [](double x, double y) { return std::sin(3 * x) * y - 2; });  // falls toward y = 0
  std::vector<double> coarse = fine;
  for (std::size_t i = 0; i < coarse.size(); ++i) coarse[i] += (i % 2 ? 0.01 : -0.01);  // a difference of either sign
  const auto e = hjc::estimate::estimate_error(grid, fine, coarse, hjc::rt::Precision::float64);
  for (std::size_t i = 10; i < 21; ++i)
    for (std::size_t j = 10; j < 21; ++j) {
      const double got = e[i * 31 + j];
      EXPECT_GE(got, est::kSafety * 0.01 * (1 - 1e-12));
      EXPECT_LE(got, est::kSafety * 0.01 * (1 + 1e-2));
    }
  const auto same = hjc::estimate::estimate_error(grid, fine, fine, hjc::rt::Precision::float64);
  const double floor = est::kRoundingUlps * std::numeric_limits<double>::epsilon() * 2.0;  // max |V| < 2.0 + ...
  for (std::size_t i = 10; i < 21; ++i) EXPECT_LE(same[i * 31 + 15], 2 * floor);
  for (double x : same) EXPECT_GT(x, 0.0);
}

// V rising toward an edge: within kEdgeNodes of it e is at least kEdgeRise
// times the rise over one node there, fading linearly; V falling toward an
// edge adds nothing.
TEST(EstimateError, RisesNearAnEdgeThatVRisesToward) {
  const std::vector<Axis> grid{{"x", 0, 30, 31, false}};  // one node a unit
  const auto up = sampled(grid, [](double x, double) { return 0.5 * x; });  // rises 0.5 a node toward x = 30
  const auto e = hjc::estimate::estimate_error(grid, up, up, hjc::rt::Precision::float64);
  EXPECT_NEAR(e[30], est::kEdgeRise * 0.5, 1e-2);             // at the edge
  EXPECT_NEAR(e[27], est::kEdgeRise * 0.5 * 0.5, 1e-2);       // 3 of 6 nodes in: half
  EXPECT_LT(e[20], 1e-12);                                    // beyond 6 nodes: the floor only
  EXPECT_LT(e[0], 1e-12);                                     // V falls toward x = 0: nothing
}

TEST(EstimateError, TheFloorFollowsThePrecisionVWasComputedIn) {
  const std::vector<Axis> grid{{"x", 0, 1, 21, false}};
  const std::vector<double> v(21, -8.0);
  const double single = hjc::estimate::estimate_error(grid, v, v, hjc::rt::Precision::float32)[10];
  const double dbl = hjc::estimate::estimate_error(grid, v, v, hjc::rt::Precision::float64)[10];
  EXPECT_GE(single, est::kRoundingUlps * std::numeric_limits<float>::epsilon() * 8.0);
  EXPECT_GE(dbl, est::kRoundingUlps * std::numeric_limits<double>::epsilon() * 8.0);
  EXPECT_GT(single, 1e6 * dbl);
}
