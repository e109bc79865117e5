// The error estimate's pieces (compiler/estimate/): the coarser grid, values
// carried from it to the finer nodes, the closing of the differences, the
// order observed from three grids, the stored rounding, and the estimator
// on arrays whose errors are known.
#include "compiler/estimate/coarse_grid.hpp"
#include "compiler/estimate/coarse_solve.hpp"
#include "compiler/estimate/error_estimate.hpp"
#include "compiler/estimate/morphology.hpp"
#include "compiler/estimate/observed_order.hpp"
#include "compiler/estimate/slab_estimate.hpp"
#include "runtime/parallel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

// The third grid (the order observed) is dropped where an axis of it is
// narrower than the scheme's stencil, which would read values extrapolated
// past both ends at every node: 41 x 21 nodes give 21 x 11 and 11 x 6, and
// weno5 reads 7, so there is none (order 1); eno2 reads 5, so it keeps it;
// 41 x 25 give 11 x 7 under weno5, enough.
TEST(CoarseGrid, NoThirdGridNarrowerThanTheSchemesStencil) {
  hjc::ResolvedSettings s;
  s.axes = {{"x", 0, 1, 41, false}, {"y", 0, 1, 21, false}};
  s.solver.threads = 2;
  s.solver.scheme = hjc::rt::Scheme::weno5;
  EXPECT_FALSE(est::coarser_settings(s));
  s.solver.scheme = hjc::rt::Scheme::eno2;
  const auto eno2 = est::coarser_settings(s);
  ASSERT_TRUE(eno2);
  EXPECT_EQ(eno2->axes[1].nodes, 6u);
  EXPECT_EQ(eno2->solver.threads, 1);
  s.solver.scheme = hjc::rt::Scheme::weno5;
  s.axes[1].nodes = 25;
  const auto weno5 = est::coarser_settings(s);
  ASSERT_TRUE(weno5);
  EXPECT_EQ(weno5->axes[0].nodes, 11u);
  EXPECT_EQ(weno5->axes[1].nodes, 7u);
  EXPECT_EQ(est::coarse_settings(s).axes[1].nodes, 13u);
}

// A coarser grid of fewer than kOneThreadNodes nodes solves on one thread;
// a larger one on the compile's threads; the third grid always on one.
TEST(CoarseGrid, ASmallCoarserGridSolvesOnOneThread) {
  hjc::ResolvedSettings s;
  s.solver.threads = 2;
  s.axes = {{"px", 0, 1, 121, false}, {"py", 0, 1, 121, false}};  // the drone: 61 x 61 = 3,721 coarse nodes
  EXPECT_EQ(est::coarse_settings(s).solver.threads, 1);
  s.axes = {{"x", 0, 1, 51, false}, {"y", 0, 1, 40, false}, {"psi", 0, 1, 50, true}};  // Air3D: 26 x 20 x 25
  EXPECT_EQ(est::coarse_settings(s).solver.threads, 2);
  ASSERT_TRUE(est::coarser_settings(s));
  EXPECT_EQ(est::coarser_settings(s)->solver.threads, 1);
  // at the threshold
  s.axes = {{"x", 0, 1, 255, false}, {"y", 0, 1, 127, false}};  // 128 x 64 = 8,192: not fewer
  EXPECT_EQ(est::coarse_settings(s).solver.threads, 2);
  s.axes[0].nodes = 253;  // 127 x 64 = 8,128
  EXPECT_EQ(est::coarse_settings(s).solver.threads, 1);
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

// The literal twin of prolong(): one axis after another, each fine node of
// the axis the weighted mean of the two coarse nodes it falls between (a
// copy on a shared node), node by node over the whole array.
std::vector<double> prolong_literally(const std::vector<Axis>& from, std::vector<double> v,
                                      const std::vector<Axis>& to) {
  std::vector<std::size_t> shape;
  for (const auto& a : from) shape.push_back(a.nodes);
  for (std::size_t k = 0; k < from.size(); ++k) {
    if (from[k].nodes == to[k].nodes) continue;
    std::vector<std::size_t> out_shape = shape;
    out_shape[k] = to[k].nodes;
    std::size_t total = 1, inner = 1;
    for (std::size_t n : out_shape) total *= n;
    for (std::size_t j = k + 1; j < shape.size(); ++j) inner *= shape[j];
    std::vector<double> out(total);
    for (std::size_t idx = 0; idx < total; ++idx) {
      const std::size_t i = idx / inner % out_shape[k], o = idx / inner / out_shape[k], m = idx % inner;
      double s = static_cast<double>(i) * to[k].spacing() / from[k].spacing();
      if (std::abs(s - std::round(s)) <= 1e-9 * std::max(1.0, s)) s = std::round(s);
      const std::size_t n = from[k].nodes;
      std::size_t lo, hi;
      if (from[k].periodic) {
        s = std::fmod(s, static_cast<double>(n));
        lo = static_cast<std::size_t>(std::floor(s));
        hi = (lo + 1) % n;
      } else {
        lo = std::min(static_cast<std::size_t>(std::floor(s)), n - 2);
        hi = lo + 1;
      }
      const double w = s - static_cast<double>(lo);
      const double a = v[(o * n + lo) * inner + m], b = v[(o * n + hi) * inner + m];
      out[idx] = w == 0.0 ? a : (1.0 - w) * a + w * b;
    }
    v.swap(out);
    shape = out_shape;
  }
  return v;
}

TEST(Prolong, IsItsLiteralTwinNodeByNode) {
  // odd and even counts, the last axis periodic or not or of one node, and values with infinities
  for (const bool periodic_last : {false, true})
    for (const std::size_t last : {9u, 10u, 16u}) {
      const std::vector<Axis> fine{{"a", 0, 1, 7, false}, {"b", 0, 1, 8, true}, {"c", 0, 2, last, periodic_last}};
      const auto coarse = est::coarse_axes(fine);
      std::vector<double> v(hjc::rt::node_count(coarse));
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::sin(1.3 * static_cast<double>(i * i % 89));
      v[5] = std::numeric_limits<double>::infinity();
      v[17] = -std::numeric_limits<double>::infinity();
      const auto want = prolong_literally(coarse, v, fine);
      const auto got = est::prolong(coarse, v, fine);
      ASSERT_EQ(got.size(), want.size());
      for (std::size_t i = 0; i < want.size(); ++i)
        ASSERT_EQ(std::bit_cast<std::uint64_t>(got[i]), std::bit_cast<std::uint64_t>(want[i]))
            << "node " << i << ", last axis " << last << (periodic_last ? " periodic" : "");
    }
  // one axis: the last is the first
  const std::vector<Axis> line{{"x", 0, 1, 11, false}};
  const auto coarse = est::coarse_axes(line);
  const std::vector<double> v{0.5, -1, 2, 7, 3, 0.25};
  EXPECT_EQ(est::prolong(coarse, v, line), prolong_literally(coarse, v, line));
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
    for (std::size_t radius : {1u, 2u, 3u}) {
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

// A line no longer than the box (3 nodes, radius 2; 2 nodes): every node's
// box is the whole line, wrapped or not.
TEST(Morphology, ALineShorterThanTheBoxIsOneBox) {
  for (bool periodic : {false, true})
    for (std::size_t n : {2u, 3u, 4u}) {
      const std::vector<Axis> line{{"x", 0, 1, n, periodic}};
      std::vector<double> v(n);
      for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<double>((i * 7) % 5);
      const double top = *std::max_element(v.begin(), v.end()), low = *std::min_element(v.begin(), v.end());
      std::vector<double> up = v, down = v;
      est::dilate(line, up, 4);
      est::erode(line, down, 4);
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(up[i], top) << n << " " << periodic << " " << i;
        EXPECT_EQ(down[i], low) << n << " " << periodic << " " << i;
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
  const auto half = static_cast<std::size_t>(30 - est::kEdgeNodes / 2);
  EXPECT_NEAR(e[half], est::kEdgeRise * 0.5 * 0.5, 1e-2);     // kEdgeNodes / 2 nodes in: half
  EXPECT_LT(e[30 - static_cast<std::size_t>(est::kEdgeNodes) - 2], 1e-12);  // beyond kEdgeNodes: the floor only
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

namespace {

/// V_h, V_2h and V_4h of V = 3x - 1 on [0, 2] (41, 21 and 11 nodes: each
/// coarser grid every other node of the finer one) with the error
/// c h^order (1 + x): multilinear in x, so that carrying values between the
/// grids adds no error of its own. The result: the three grids, V_h, I
/// V_2h, |V_2h - I V_4h| closed and carried to V_h's nodes (what
/// estimate_error takes), and V_h's true error.
struct Sequence {
  std::vector<Axis> fine, coarse, coarser;
  std::vector<double> v, carried, difference, error;
};

Sequence known_sequence(double order, double c) {
  Sequence s;
  s.fine = {{"x", 0, 2, 41, false}};
  s.coarse = est::coarse_axes(s.fine);
  s.coarser = est::coarse_axes(s.coarse);
  auto level = [&](const std::vector<Axis>& g) {
    const double h = g[0].spacing();
    return sampled(g, [&](double x, double) { return 3 * x - 1 + c * std::pow(h, order) * (1 + x); });
  };
  s.v = level(s.fine);
  const auto v2 = level(s.coarse), v4 = level(s.coarser);
  s.carried = est::prolong(s.coarse, v2, s.fine);
  auto d2 = est::prolong(s.coarser, v4, s.coarse);
  for (std::size_t i = 0; i < d2.size(); ++i) d2[i] = std::abs(v2[i] - d2[i]);
  est::close(s.coarse, d2, est::kCloseRadius);  // closed on the coarser grid, as CoarseReference does
  s.difference = est::prolong(s.coarse, d2, s.fine);
  const double h = s.fine[0].spacing();
  s.error = sampled(s.fine, [&](double x, double) { return c * std::pow(h, order) * (1 + x); });
  return s;
}

/// The closed |V_h - I V_2h| and the closed difference of the coarser grids, as estimate_error has them.
std::pair<std::vector<double>, std::vector<double>> closed_differences(const Sequence& s) {
  std::vector<double> d(s.v.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = std::abs(s.v[i] - s.carried[i]);
  est::close(s.fine, d, est::kCloseRadius);
  return {d, s.difference};
}

}  // namespace

// An error of exactly second order gives the ratio 4 between the two
// grids' differences, p = 2; one of first order the ratio 2, p = 1; p stays
// within [1, 2] whatever the ratio.
TEST(ObservedOrder, IsTwoForASecondOrderSequenceAndOneForAFirstOrderOne) {
  for (double order : {1.0, 1.5, 2.0, 3.0}) {
    const auto s = known_sequence(order, 1.0);
    const auto [d, d2] = closed_differences(s);
    const auto p = est::observed_order(s.fine, s.v, d, d2);
    const double want = std::clamp(order, est::kLowestOrder, est::kHighestOrder);
    // from node 2 x kCloseRadius on: within that of an end the closing raises a rising difference to its
    // neighbours', on either grid
    for (std::size_t i = 2 * est::kCloseRadius; i + est::kCloseRadius < p.size(); ++i)
      EXPECT_NEAR(p[i], want, 0.02) << "order " << order << " node " << i;
  }
}

// Where the difference is not small against V's rise over a node (a
// plateau: V the same at every node), the ratio is not trusted: p = 1 even
// for a ratio of 4.
TEST(ObservedOrder, IsOneOnAPlateauWhateverTheRatio) {
  const std::vector<Axis> grid{{"x", 0, 1, 21, false}};
  const std::vector<double> flat(21, 0.98), d(21, 0.0166), d2(21, 4 * 0.0166);
  for (double p : est::observed_order(grid, flat, d, d2)) EXPECT_DOUBLE_EQ(p, 1.0);
  // the same differences where V rises 0.1 a node (more than kFlatness times D): p = 2
  const auto rising = sampled(grid, [](double x, double) { return 2 * x; });
  for (double p : est::observed_order(grid, rising, d, d2)) EXPECT_DOUBLE_EQ(p, 2.0);
  // V = min(2x, 1): rising up to node 10, flat beyond; at the kink, node 10,
  // V's rise over a node is 0.05 (>= kFlatness * D: p = 2), from node 11 on 0 (p = 1)
  const auto kinked = sampled(grid, [](double x, double) { return std::min(2 * x, 1.0); });
  const auto p = est::observed_order(grid, kinked, d, d2);
  EXPECT_DOUBLE_EQ(p[5], 2.0);
  EXPECT_DOUBLE_EQ(p[10], 2.0);
  EXPECT_DOUBLE_EQ(p[11], 1.0);
  EXPECT_DOUBLE_EQ(p[15], 1.0);
}

TEST(ObservedOrder, RiseIsTheLargestCentralDifferenceOverTheAxes) {
  const std::vector<Axis> line{{"x", 0, 4, 5, false}};
  const std::vector<double> v{0, 1, 3, 3, 2};
  // central |differences|: 1 (one-sided), 1.5, 1, 0.5, 1 (one-sided)
  EXPECT_EQ(est::rise_per_node(line, v), (std::vector<double>{1, 1.5, 1, 0.5, 1}));
  // two axes, the second periodic (wrapping): the larger of the two at each node
  const std::vector<Axis> grid{{"x", 0, 1, 3, false}, {"psi", 0, 1, 4, true}};
  const std::vector<double> w{0, 1, 0, 3,  0, 0, 0, 0,  2, 2, 2, 2};  // x = 0, 1, 2; psi = 0..3 in each
  const auto r = est::rise_per_node(grid, w);
  EXPECT_EQ(r[0], 1.0);      // psi wraps: |w(0, 1) - w(0, 3)| / 2
  EXPECT_EQ(r[3], 3.0);      // x, one-sided at x = 0: |w(1, 3) - w(0, 3)|
  EXPECT_EQ(r[4 + 0], 1.0);  // x, central: |w(2, 0) - w(0, 0)| / 2
  EXPECT_EQ(r[4 + 3], 0.5);
  EXPECT_EQ(r[8 + 1], 2.0);  // x, one-sided at x = 2
}

TEST(ObservedOrder, RiseIsItsLiteralTwinNodeByNode) {
  // each node's central |difference| over each axis (one-sided at a non-periodic end, wrapped on a periodic one),
  // the largest over the axes; the last axis of 3 to 7 nodes, periodic or not
  for (const bool periodic_last : {false, true})
    for (const std::size_t last : {3u, 4u, 7u}) {
      const std::vector<Axis> grid{{"a", 0, 1, 5, false}, {"b", 0, 1, 6, true}, {"c", 0, 1, last, periodic_last}};
      const std::size_t n[3] = {5, 6, last};
      std::vector<double> v(5 * 6 * last);
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::sin(1.7 * static_cast<double>(i * i % 97));
      const auto at = [&](std::size_t i, std::size_t j, std::size_t k) { return v[(i * 6 + j) * last + k]; };
      const auto r = est::rise_per_node(grid, v);
      for (std::size_t i = 0; i < 5; ++i)
        for (std::size_t j = 0; j < 6; ++j)
          for (std::size_t k = 0; k < last; ++k) {
            double want = 0;
            const std::size_t node[3] = {i, j, k};
            for (std::size_t axis = 0; axis < 3; ++axis) {
              std::size_t lo[3] = {i, j, k}, hi[3] = {i, j, k};
              const std::size_t c = node[axis], m = n[axis];
              double span = 2;
              if (grid[axis].periodic) {
                lo[axis] = (c + m - 1) % m, hi[axis] = (c + 1) % m;
              } else {
                lo[axis] = c == 0 ? 0 : c - 1, hi[axis] = c + 1 == m ? m - 1 : c + 1;
                span = static_cast<double>(hi[axis] - lo[axis]);
              }
              want = std::max(want, std::abs(at(hi[0], hi[1], hi[2]) - at(lo[0], lo[1], lo[2])) / span);
            }
            EXPECT_EQ(r[(i * 6 + j) * last + k], want) << i << " " << j << " " << k << ", last axis " << last;
          }
    }
}

// The estimator on a second-order sequence: e is the safety factor times
// the true error (order 2 observed: D / 3), where Richardson with order 1,
// the estimate without a third grid, is three times as large.
TEST(EstimateError, WithAThirdGridIsTightOnASecondOrderError) {
  const auto s = known_sequence(2.0, 1.0);
  const auto e = est::estimate_error(s.fine, s.v, s.carried, s.difference, hjc::rt::Precision::float64);
  const auto first = est::estimate_error(s.fine, s.v, s.carried, hjc::rt::Precision::float64);
  // away from the edge V rises toward (x = 2), and from the closing's reach of the other end
  for (std::size_t i = 2 * est::kCloseRadius; i < 40 - static_cast<std::size_t>(est::kEdgeNodes); ++i) {
    EXPECT_GE(e[i], s.error[i]) << i;
    EXPECT_LE(e[i], 1.3 * s.error[i]) << i;                          // kSafety = 1.25, and the stored rounding
    EXPECT_GT(first[i], 3.0 * s.error[i]) << i;                      // the order-1 estimate: the old constant
    EXPECT_NEAR(first[i] / e[i], 3.0, 0.05) << i;
  }
}

// On a first-order sequence the observed order is 1 and e covers the
// error; dividing by 2^2 - 1, as a fixed order 2 would, does not.
TEST(EstimateError, WithAThirdGridStillCoversAFirstOrderError) {
  const auto s = known_sequence(1.0, 1.0);
  const auto e = est::estimate_error(s.fine, s.v, s.carried, s.difference, hjc::rt::Precision::float64);
  const auto [d, d2] = closed_differences(s);
  for (std::size_t i = 1; i < 40 - static_cast<std::size_t>(est::kEdgeNodes); ++i) {
    EXPECT_GE(e[i], s.error[i]) << i;
    EXPECT_LE(e[i], 1.3 * s.error[i]) << i;
    EXPECT_LT(est::kSafety * d[i] / 3.0, s.error[i]) << i;  // order 2 assumed: too small
  }
}

namespace {

/// A field with smooth parts, kinks and a deterministic pseudo-random part
/// at every node of `axes`.
std::vector<double> rough(const std::vector<Axis>& axes, double phase) {
  std::size_t n = 1;
  for (const auto& a : axes) n *= a.nodes;
  std::vector<double> out(n);
  std::uint64_t s = 0x9e3779b97f4a7c15ull + static_cast<std::uint64_t>(phase * 1000);
  for (std::size_t i = 0; i < n; ++i) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    const double noise = static_cast<double>(s >> 11) * 0x1.0p-53 - 0.5;
    const double x = static_cast<double>(i);
    out[i] = std::sin(0.37 * x + phase) + std::abs(std::cos(0.011 * x)) + 0.02 * noise;
  }
  return out;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  return true;
}

}  // namespace

// prolong_layers is the whole prolong's layers, bit for bit, in any order
// and with repeats (a periodic axis 0 unrolled), where axis 0 is refined
// and where it keeps its nodes.
TEST(Prolong, AtChosenLayersIsTheWholeProlongsLayers) {
  const std::vector<std::vector<Axis>> grids{
      {{"x", -2, 2, 41, false}, {"y", 0, 1, 29, false}, {"psi", 0, 6, 24, true}},
      {{"psi", 0, 6, 30, true}, {"x", -2, 2, 23, false}},
  };
  for (const auto& fine : grids) {
    const auto coarse = est::coarse_axes(fine);
    const auto vc = rough(coarse, 0.2);
    const auto whole = est::prolong(coarse, vc, fine);
    const std::size_t layer = whole.size() / fine[0].nodes;
    const std::vector<std::size_t> layers{fine[0].nodes - 2, fine[0].nodes - 1, 0, 1, 2, 7, 7, 3};
    const auto picked = est::prolong_layers(coarse, vc, fine, layers);
    ASSERT_EQ(picked.size(), layers.size() * layer);
    for (std::size_t k = 0; k < layers.size(); ++k) {
      const std::vector<double> a(whole.begin() + static_cast<std::ptrdiff_t>(layers[k] * layer),
                                  whole.begin() + static_cast<std::ptrdiff_t>((layers[k] + 1) * layer));
      const std::vector<double> b(picked.begin() + static_cast<std::ptrdiff_t>(k * layer),
                                  picked.begin() + static_cast<std::ptrdiff_t>((k + 1) * layer));
      EXPECT_TRUE(same_bits(a, b)) << "layer " << layers[k];
    }
  }
  // the same axis 0 on both grids: the layers are copies
  const std::vector<Axis> from{{"x", 0, 1, 11, false}, {"y", 0, 1, 5, false}};
  const std::vector<Axis> to{{"x", 0, 1, 11, false}, {"y", 0, 1, 9, false}};
  const auto v = rough(from, 0.7);
  const auto whole = est::prolong(from, v, to);
  const std::vector<std::size_t> layers{4, 10};
  const auto picked = est::prolong_layers(from, v, to, layers);
  for (std::size_t k = 0; k < 2; ++k)
    for (std::size_t m = 0; m < 9; ++m) EXPECT_EQ(picked[k * 9 + m], whole[layers[k] * 9 + m]);
  EXPECT_THROW((void)est::prolong_layers(from, v, to, std::vector<std::size_t>{11}), std::invalid_argument);
}

// The estimate by slabs of axis 0 on a pool (a halo of kSlabHalo = 2 x
// kCloseRadius layers each side, a periodic axis 0 unrolled) is bitwise the
// estimate over the whole grid: for 2 to 4 threads, on 1 to 4 axes, axis 0
// periodic or not, with and without the third grid's difference, in both
// precisions. The negative control: a halo of one layer less, which the
// closing's two passes outrun, is not (where axis 0 is long enough for
// slabs at all: else the estimate runs over the whole grid).
TEST(EstimateError, BySlabsOnAPoolIsBitwiseTheWholeGridsEstimate) {
  const std::vector<std::vector<Axis>> grids{
      {{"x", -2, 2, 51, false}, {"y", 0, 1, 40, false}, {"psi", 0, 6, 50, true}},
      {{"psi", 0, 6, 30, true}, {"x", -2, 2, 23, false}, {"y", 0, 1, 26, false}},
      {{"x", -2, 2, 41, false}, {"y", 0, 1, 31, false}},
      {{"a", 0, 1, 23, false}, {"b", 0, 1, 11, false}, {"c", 0, 1, 16, true}, {"d", 0, 1, 9, false}},
      {{"x", 0, 1, 301, false}},
      {{"th", 0, 6, 64, true}},
  };
  for (const auto& fine : grids) {
    const auto coarse = est::coarse_axes(fine);
    const auto v = rough(fine, 0.1);
    const auto vc = rough(coarse, 0.2);
    auto d2 = rough(coarse, 0.3);
    for (double& x : d2) x = std::abs(x) * 0.01;
    for (const auto precision : {hjc::rt::Precision::float64, hjc::rt::Precision::float32})
      for (const bool third : {true, false}) {
        const std::vector<double> none;
        const auto& diff = third ? d2 : none;
        const auto whole = third ? est::estimate_error(fine, v, est::prolong(coarse, vc, fine),
                                                       est::prolong(coarse, d2, fine), precision)
                                 : est::estimate_error(fine, v, est::prolong(coarse, vc, fine), precision);
        EXPECT_TRUE(same_bits(whole, est::estimate_error_on_slabs(nullptr, fine, v, coarse, vc, diff, precision)));
        for (std::size_t threads : {2u, 3u, 4u}) {
          hjc::rt::ThreadPool pool(threads);
          EXPECT_TRUE(same_bits(whole, est::estimate_error_on_slabs(&pool, fine, v, coarse, vc, diff, precision)))
              << fine[0].name << " first, " << threads << " threads, third grid " << third;
          // (in 1-D a slab's end is one node, where a short halo may happen to agree)
          if (fine.size() > 1 && fine[0].nodes >= threads * (2 * est::kSlabHalo + 1)) {
            EXPECT_FALSE(same_bits(whole, est::estimate_error_on_slabs(&pool, fine, v, coarse, vc, diff, precision,
                                                                       est::kSlabHalo - 1)))
                << "a halo of " << est::kSlabHalo - 1 << " layers: " << fine[0].name << " first, " << threads
                << " threads";
          }
        }
      }
  }
}
