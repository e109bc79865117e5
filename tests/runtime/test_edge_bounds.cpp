// EdgeBounds that recompute their ceilings (lazy: fixed tubes, a constant
// terminal) against the stored ones: the same ceilings bit for bit at every
// face node of every end of every non-periodic axis, through each way the
// solver reads them (rise() for a block, ghost_range(), ghosts_of()), and a
// negative control that must tell them apart.
#include "runtime/edge_bounds.hpp"

#include "runtime/blocks.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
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

// How many of two lists' values differ in their bits.
std::size_t differing(const std::vector<double>& a, const std::vector<double>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += same_bits(a[i], b[i]) ? 0 : 1;
  return n;
}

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

// What the solver derives from two bounds alike, bit for bit: the ghosts'
// range of v per slab (one layer each, as threads share it) and a later
// stage's ghosts of v.
void expect_same_readings(const Grid& g, const EdgeBounds& a, const EdgeBounds& b, const std::vector<double>& v) {
  std::vector<double> scratch;
  for (std::size_t layer = 0; layer < g.extent(0); ++layer) {
    double a0 = kInf, a1 = -kInf, b0 = kInf, b1 = -kInf;
    a.ghost_range(g, v.data(), layer, layer + 1, a0, a1, scratch);
    b.ghost_range(g, v.data(), layer, layer + 1, b0, b1, scratch);
    EXPECT_TRUE(same_bits(a0, b0) && same_bits(a1, b1)) << "layer " << layer;
  }
  const EdgeGhosts ga = a.ghosts_of(g, v.data()), gb = b.ghosts_of(g, v.data());
  ASSERT_EQ(ga.lo.size(), gb.lo.size());
  for (std::size_t k = 0; k < ga.lo.size(); ++k)
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(ga.lo[k][i].size(), gb.lo[k][i].size());
      for (std::size_t j = 0; j < ga.lo[k][i].size(); ++j)
        EXPECT_TRUE(same_bits(ga.lo[k][i][j], gb.lo[k][i][j]) && same_bits(ga.hi[k][i][j], gb.hi[k][i][j]));
    }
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
      expect_same_readings(g, stored, lazy, finite);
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
  EXPECT_GT(differing(all_ceilings(g, stored), all_ceilings(g, lazy)), 0u);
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


// Traced ghosts (edge_bounds.hpp): a lazy stage hands its value on as its
// face layers and its ceilings; a stage reading that value as its terminal,
// with fixed tubes, recomputes its ceilings through both (on the axes it
// does not store). Against the stored path, ceilings from the stage's
// stored ghosts of the same value: bit for bit, through every way the
// solver reads them, for every mix of stored and recomputed axes.
TEST(EdgeBounds, TracedCeilingsAreTheStoredOnesBitForBit) {
  const Case c = make_case();
  const Grid& g = c.grid;
  std::vector<double> v = tube(g, 7);
  for (double& x : v)
    if (!std::isfinite(x)) x = 0.3;
  const std::vector<double> r2 = tube(g, 8), q2 = tube(g, 9);
  const std::vector<std::vector<char>> layouts = {{0, 0, 0, 0}, {1, 0, 1, 0}, {0, 1, 0, 1}, traced_stored_axes(g)};
  std::size_t compared = 0;
  for (int kinds = 0; kinds < 16; ++kinds) {
    // the traced stage's tubes (bits 0, 1) and this stage's (bits 2, 3): fields or constants
    const TubeView r1 = kinds & 1 ? TubeView{c.r.data(), 0.0} : TubeView{nullptr, -0.75};
    const TubeView q1 = kinds & 2 ? TubeView{c.q.data(), 0.0} : TubeView{nullptr, 1.5};
    const TubeView r = kinds & 4 ? TubeView{r2.data(), 0.0} : TubeView{nullptr, -0.25};
    const TubeView q = kinds & 8 ? TubeView{q2.data(), 0.0} : TubeView{nullptr, 0.75};
    EdgeBounds down(g, false, true);
    down.start(g, TubeView{nullptr, -kInf}, nullptr, r1, q1);
    auto traced = std::make_shared<const EdgeGhosts>(down.traced_ghosts_of(g, v.data(), {}, {}));
    auto stored = std::make_shared<const EdgeGhosts>(down.ghosts_of(g, v.data()));
    ASSERT_TRUE(traced->traced());
    ASSERT_FALSE(stored->traced());
    // the traced ghosts, stored, are the stage's own
    const EdgeGhosts again = stored_ghosts(g, *traced);
    for (std::size_t k = 0; k < stored->lo.size(); ++k)
      for (int i = 0; i < 3; ++i)
        for (std::size_t j = 0; j < stored->lo[k][i].size(); ++j)
          ASSERT_TRUE(same_bits(stored->lo[k][i][j], again.lo[k][i][j]) &&
                      same_bits(stored->hi[k][i][j], again.hi[k][i][j]));
    EdgeBounds from_stored(g, false);
    from_stored.start(g, TubeView{v.data(), 0.0}, stored, r, q);
    const auto a = all_ceilings(g, from_stored);
    for (const auto& layout : layouts) {
      EdgeBounds lazy(g, false, true);
      lazy.store_axes(layout);
      lazy.start(g, TubeView{v.data(), 0.0}, traced, r, q);
      ASSERT_TRUE(lazy.traced_terminal());
      const auto b = all_ceilings(g, lazy);
      ASSERT_EQ(a.size(), b.size());
      EXPECT_EQ(differing(a, b), 0u) << "kinds " << kinds;
      compared += a.size();
      expect_same_readings(g, from_stored, lazy, v);
    }
  }
  EXPECT_GT(compared, 0u);
}

TEST(EdgeBounds, NegativeControlTracedCeilingsOfAnotherValueDiffer) {
  // the comparison above must be able to fail: the traced ghosts of a value
  // that differs at the edge nodes against the stored ghosts of the original
  const Case c = make_case();
  const Grid& g = c.grid;
  std::vector<double> v = tube(g, 7);
  for (double& x : v)
    if (!std::isfinite(x)) x = 0.3;
  EdgeBounds down(g, false, true);
  down.start(g, TubeView{nullptr, -kInf}, nullptr, TubeView{c.r.data(), 0.0}, TubeView{nullptr, kInf});
  std::vector<double> moved = v;
  for (double& x : moved) x += 0.5;  // every node, so every face's l rises
  auto traced = std::make_shared<const EdgeGhosts>(down.traced_ghosts_of(g, moved.data(), {}, {}));
  auto stored = std::make_shared<const EdgeGhosts>(down.ghosts_of(g, v.data()));
  EdgeBounds from_stored(g, false), lazy(g, false, true);
  from_stored.start(g, TubeView{v.data(), 0.0}, stored, TubeView{nullptr, -kInf}, TubeView{nullptr, kInf});
  lazy.start(g, TubeView{v.data(), 0.0}, traced, TubeView{nullptr, -kInf}, TubeView{nullptr, kInf});
  EXPECT_GT(differing(all_ceilings(g, from_stored), all_ceilings(g, lazy)), 0u);
}

TEST(EdgeBounds, TracedCeilingsKeepTheLayersOfTheRecomputedAxesOnly) {
  const Case c = make_case();
  const Grid& g = c.grid;
  const std::vector<char> axes = traced_stored_axes(g);
  const std::size_t traced = edge_bounds_doubles(g, false, true, true, axes), stored = edge_bounds_doubles(g, false);
  // axis m (the blocks' axis) keeps 2 face layers per end instead of 4 ceilings
  const BlockPlan plan(g);
  ASSERT_GE(plan.m, 0);
  ASSERT_EQ(axes[static_cast<std::size_t>(plan.m)], 0);
  EXPECT_EQ(stored - traced, 2 * 2 * face_size(g, plan.m));
  EXPECT_EQ(edge_bounds_doubles(g, false, true, true, {}), traced_ghosts_doubles(g));
}

}  // namespace
