// The local bounds' kernels (local_bounds.hpp) against literal twins written
// from their definitions, on random masks and values over grids of one to
// four axes, with and without periodic axes, cut into slabs and blocks at
// arbitrary places (the results must not depend on the cuts).

#include "runtime/grid.hpp"
#include "runtime/local_bounds.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

using namespace hjc::rt;

namespace {

std::vector<Grid> grids() {
  return {
      Grid({Axis{"x", 0, 1, 9, false}}),
      Grid({Axis{"x", 0, 1, 8, true}}),
      Grid({Axis{"x", 0, 1, 7, false}, Axis{"y", 0, 1, 6, false}}),
      Grid({Axis{"x", 0, 1, 6, true}, Axis{"y", 0, 1, 5, false}}),
      Grid({Axis{"x", 0, 1, 5, false}, Axis{"y", 0, 1, 4, false}, Axis{"th", 0, 6, 6, true}}),
      Grid({Axis{"a", 0, 1, 4, false}, Axis{"b", 0, 1, 5, true}, Axis{"c", 0, 1, 3, false}, Axis{"d", 0, 1, 4, false}}),
  };
}

// the index j_k - i_k of two indices on an axis of n nodes, wrapped on a periodic one
long separation(const Grid& g, int k, std::size_t i, std::size_t j) {
  const long n = static_cast<long>(g.extent(k)), d = static_cast<long>(j) - static_cast<long>(i);
  if (g.boundary(k) != AxisBoundary::periodic) return d < 0 ? -d : d;
  const long m = ((d % n) + n) % n;
  return std::min(m, n - m);
}

bool on_edge(const Grid& g, const MultiIndex& m) {
  for (int k = 0; k < g.dims(); ++k)
    if (g.boundary(k) != AxisBoundary::periodic &&
        (m[static_cast<std::size_t>(k)] == 0 || m[static_cast<std::size_t>(k)] + 1 == g.extent(k)))
      return true;
  return false;
}

// near(i): not on a non-periodic edge, and some binding node within `radius` on every axis
std::uint8_t near_literal(const Grid& g, const std::vector<std::uint8_t>& binding, std::size_t i, int radius) {
  const MultiIndex mi = g.multi(i);
  if (on_edge(g, mi)) return 0;
  for (std::size_t j = 0; j < g.size(); ++j) {
    if (!binding[j]) continue;
    const MultiIndex mj = g.multi(j);
    bool close = true;
    for (int k = 0; k < g.dims(); ++k)
      close = close && separation(g, k, mi[static_cast<std::size_t>(k)], mj[static_cast<std::size_t>(k)]) <= radius;
    if (close) return 1;
  }
  return 0;
}

// the range of v over the nodes within one index on every axis (wrapped on
// periodic axes, truncated at the others)
void box_literal(const Grid& g, const std::vector<double>& v, std::size_t i, double& lo, double& hi) {
  const MultiIndex mi = g.multi(i);
  lo = v[i];
  hi = v[i];
  for (std::size_t j = 0; j < g.size(); ++j) {
    const MultiIndex mj = g.multi(j);
    bool in = true;
    for (int k = 0; k < g.dims(); ++k)
      in = in && separation(g, k, mi[static_cast<std::size_t>(k)], mj[static_cast<std::size_t>(k)]) <= 1;
    if (in) {
      lo = std::min(lo, v[j]);
      hi = std::max(hi, v[j]);
    }
  }
}

}  // namespace

TEST(LocalBounds, NearBindingMatchesTheLiteralDefinition) {
  std::mt19937 rng(7);
  for (const Grid& g : grids())
    for (int radius : {1, 2})
      for (double density : {0.0, 0.05, 0.3}) {
        std::bernoulli_distribution bit(density);
        std::vector<std::uint8_t> binding(g.size());
        for (auto& b : binding) b = bit(rng);
        const std::size_t layers = g.extent(0);
        std::vector<std::uint8_t> near(g.size(), 7), work;
        // two slabs cut at an arbitrary layer
        const std::size_t cut = layers / 3;
        const std::size_t count = near_binding(g, binding.data(), near.data(), radius, 0, cut, work) +
                                  near_binding(g, binding.data(), near.data(), radius, cut, layers, work);
        std::size_t expected_count = 0;
        for (std::size_t i = 0; i < g.size(); ++i) {
          const std::uint8_t e = near_literal(g, binding, i, radius);
          expected_count += e;
          ASSERT_EQ(near[i], e) << "node " << i << " of a " << g.dims() << "-D grid, radius " << radius;
        }
        EXPECT_EQ(count, expected_count);
      }
}

TEST(LocalBounds, BoxRangeAndClipMatchTheLiteralDefinition) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> val(-1.0, 1.0), wide(-3.0, 3.0);
  std::bernoulli_distribution bit(0.5);
  for (const Grid& g : grids()) {
    std::vector<double> v(g.size()), o(g.size());
    std::vector<std::uint8_t> near(g.size());
    for (std::size_t i = 0; i < g.size(); ++i) {
      v[i] = val(rng);
      o[i] = wide(rng);
      near[i] = bit(rng);
    }
    // every block layout the solver can choose: axes 0..m fixed per block
    for (int m = -1; m <= g.dims() - 2; ++m) {
      const std::size_t len = m < 0 ? g.size() : g.stride(m);
      std::vector<double> lo(len), hi(len), wl(len), wh(len), got = o;
      for (std::size_t off = 0; off < g.size(); off += len) {
        box_range(g, m, v.data(), off, len, lo.data(), hi.data(), wl.data(), wh.data());
        for (std::size_t j = 0; j < len; ++j) {
          double elo, ehi;
          box_literal(g, v, off + j, elo, ehi);
          ASSERT_EQ(lo[j], elo) << "node " << off + j << " of a " << g.dims() << "-D grid, m = " << m;
          ASSERT_EQ(hi[j], ehi) << "node " << off + j << " of a " << g.dims() << "-D grid, m = " << m;
        }
        clip_near(got.data() + off, len, near.data() + off, lo.data(), hi.data());
      }
      for (std::size_t i = 0; i < g.size(); ++i) {
        double elo, ehi;
        box_literal(g, v, i, elo, ehi);
        ASSERT_EQ(got[i], near[i] ? std::min(ehi, std::max(elo, o[i])) : o[i]) << "node " << i;
      }
    }
  }
}
