// EdgeBounds that recompute their ceilings (lazy: fixed tubes, a constant
// terminal) against the stored ones: the same ceilings bit for bit at every
// face node of every end of every non-periodic axis, through each way the
// solver reads them (rise() for a block, ghost_range(), ghosts_of()), and a
// negative control that must tell them apart.
#include "runtime/edge_bounds.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace {

using namespace hjc::rt;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A field with smooth values, ties, and infinities of both signs (an infinite
// slope counts as 0 in the rule; inf - inf gives NaN on the way).
std::vector<double> tube(const Grid& g, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<double> v(g.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double x = u(rng);
    v[i] = i % 17 == 0 ? kInf : i % 23 == 0 ? -kInf : i % 11 == 0 ? 0.5 : x;
  }
  return v;
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Every ceiling the block loop can ask for, as one list (both ends, c_1..c_3, c_0).
std::vector<double> all_ceilings(const Grid& g, const EdgeBounds& e) {
  std::vector<double> out, scratch;
  for (int k = 0; k < g.dims(); ++k) {
    if (g.boundary(k) == AxisBoundary::periodic) continue;
    const std::size_t m = face_size(g, k);
    // runs of several lengths and starts, as blocks of different plans read them
    for (std::size_t run : {std::size_t{1}, std::size_t{3}, m}) {
      for (std::size_t face = 0; face < m; face += run) {
        const std::size_t count = std::min(run, m - face);
        const EdgeRise r = e.rise(k, face, count, scratch);
        for (const EdgeCeiling& c : {r.lo, r.hi})
          for (std::size_t j = 0; j < count; ++j) {
            for (int i = 0; i < 3; ++i) out.push_back(c.cap[i][j]);
            out.push_back(c.base[j]);
          }
      }
    }
  }
  return out;
}

struct Case {
  Grid grid;
  std::vector<double> r, q;
};

Case make_case() {
  Case c{Grid({Axis{"x", -1, 1, 7, false}, Axis{"th", 0, 6.28, 6, true}, Axis{"y", 0, 3, 9, false},
               Axis{"z", 0, 1, 5, false}}),
         {},
         {}};
  c.r = tube(c.grid, 1);
  c.q = tube(c.grid, 2);
  return c;
}

TEST(EdgeBounds, LazyCeilingsAreTheStoredOnesBitForBit) {
  const Case c = make_case();
  const Grid& g = c.grid;
  for (double l : {-kInf, 0.25, kInf}) {
    for (int kinds = 0; kinds < 4; ++kinds) {  // r and q fields or constants
      const TubeView r = kinds & 1 ? TubeView{c.r.data(), 0.0} : TubeView{nullptr, -0.75};
      const TubeView q = kinds & 2 ? TubeView{c.q.data(), 0.0} : TubeView{nullptr, 1.5};
      EdgeBounds stored(g, false), lazy(g, false, true);
      ASSERT_FALSE(stored.lazy());
      ASSERT_TRUE(lazy.lazy());
      stored.start(g, TubeView{nullptr, l}, nullptr, r, q);
      lazy.start(g, TubeView{nullptr, l}, nullptr, r, q);
      const auto a = all_ceilings(g, stored), b = all_ceilings(g, lazy);
      ASSERT_EQ(a.size(), b.size());
      ASSERT_FALSE(a.empty());
      std::size_t differ = 0;
      for (std::size_t i = 0; i < a.size(); ++i) differ += same_bits(a[i], b[i]) ? 0 : 1;
      EXPECT_EQ(differ, 0u) << "l = " << l << ", kinds " << kinds;

      // what the solver derives from them: the ghosts' range and a downstream stage's ghosts
      const std::vector<double> v = tube(g, 3 + static_cast<unsigned>(kinds));
      std::vector<double> finite = v;
      for (double& x : finite)
        if (!std::isfinite(x)) x = 0.1;
      std::vector<double> scratch;
      double lo_s = kInf, hi_s = -kInf, lo_l = kInf, hi_l = -kInf;
      stored.ghost_range(g, finite.data(), 0, g.extent(0), lo_s, hi_s, scratch);
      lazy.ghost_range(g, finite.data(), 0, g.extent(0), lo_l, hi_l, scratch);
      EXPECT_TRUE(same_bits(lo_s, lo_l) && same_bits(hi_s, hi_l)) << lo_s << " " << lo_l << " " << hi_s << " " << hi_l;
      // per slab as the threads share it
      for (std::size_t layer = 0; layer < g.extent(0); ++layer) {
        double a0 = kInf, a1 = -kInf, b0 = kInf, b1 = -kInf;
        stored.ghost_range(g, finite.data(), layer, layer + 1, a0, a1, scratch);
        lazy.ghost_range(g, finite.data(), layer, layer + 1, b0, b1, scratch);
        EXPECT_TRUE(same_bits(a0, b0) && same_bits(a1, b1)) << "layer " << layer;
      }
      const EdgeGhosts gs = stored.ghosts_of(g, finite.data()), gl = lazy.ghosts_of(g, finite.data());
      ASSERT_EQ(gs.lo.size(), gl.lo.size());
      for (std::size_t k = 0; k < gs.lo.size(); ++k)
        for (int i = 0; i < 3; ++i) {
          ASSERT_EQ(gs.lo[k][i].size(), gl.lo[k][i].size());
          for (std::size_t j = 0; j < gs.lo[k][i].size(); ++j)
            EXPECT_TRUE(same_bits(gs.lo[k][i][j], gl.lo[k][i][j]) && same_bits(gs.hi[k][i][j], gl.hi[k][i][j]));
        }
    }
  }
}

TEST(EdgeBounds, NegativeControlOneTubeValueAtAnEdgeChangesTheCeilings) {
  // the comparison above must be able to fail: stored bounds of a q that
  // differs at one edge node disagree with lazy bounds of the original
  Case c = make_case();
  const Grid& g = c.grid;
  for (double& x : c.q)
    if (!std::isfinite(x)) x = 1.0;
  EdgeBounds lazy(g, false, true);
  lazy.start(g, TubeView{nullptr, kInf}, nullptr, TubeView{nullptr, -kInf}, TubeView{c.q.data(), 0.0});
  std::vector<double> moved = c.q;
  moved[0] -= 0.5;  // node (0, 0, 0, 0): on the low faces of x, y and z
  EdgeBounds stored(g, false);
  stored.start(g, TubeView{nullptr, kInf}, nullptr, TubeView{nullptr, -kInf}, TubeView{moved.data(), 0.0});
  const auto a = all_ceilings(g, stored), b = all_ceilings(g, lazy);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += same_bits(a[i], b[i]) ? 0 : 1;
  EXPECT_GT(differ, 0u);
}

TEST(EdgeBounds, LazyBoundsKeepNoFaceArrays) {
  const Case c = make_case();
  EXPECT_EQ(edge_bounds_doubles(c.grid, false, true), 0u);
  EXPECT_GT(edge_bounds_doubles(c.grid, false, false), 0u);
  // lazy only without changing tubes: those keep their running maxima as before
  EXPECT_EQ(edge_bounds_doubles(c.grid, true, true), edge_bounds_doubles(c.grid, true, false));
  EdgeBounds lazy(c.grid, false, true);
  EXPECT_THROW(lazy.start(c.grid, TubeView{c.r.data(), 0.0}, nullptr, TubeView{}, TubeView{}), std::logic_error);
}

}  // namespace
