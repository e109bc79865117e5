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
      // many short rows of the unit-stride axis, 2 to 4 nodes to a row (the
      // dilation takes a layer's rows as one run, then remakes their ends)
      Grid({Axis{"x", 0, 1, 70, false}, Axis{"y", 0, 1, 3, false}}),
      Grid({Axis{"x", 0, 1, 66, false}, Axis{"y", 0, 1, 2, false}}),
      Grid({Axis{"x", 0, 1, 5, false}, Axis{"y", 0, 1, 29, false}, Axis{"th", 0, 6, 4, true}}),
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

// v clipped to its reach: v -+ sum_k c_k (fall / rise to the lower / higher
// neighbour along axis k), neighbours by wrap-around on periodic axes
double reach_literal(const Grid& g, const std::vector<double>& v, std::size_t i, const double* c, double o) {
  const MultiIndex mi = g.multi(i);
  double up = 0, down = 0;
  for (int k = 0; k < g.dims(); ++k) {
    double hi = -1e300, lo = 1e300;
    for (std::size_t j = 0; j < g.size(); ++j) {
      const MultiIndex mj = g.multi(j);
      bool neighbour = true;
      for (int a = 0; a < g.dims(); ++a) {
        const long sep = separation(g, a, mi[static_cast<std::size_t>(a)], mj[static_cast<std::size_t>(a)]);
        neighbour = neighbour && (a == k ? sep == 1 : sep == 0);
      }
      if (neighbour) {
        hi = std::max(hi, v[j]);
        lo = std::min(lo, v[j]);
      }
    }
    up += c[k] * std::max(0.0, hi - v[i]);
    down += c[k] * std::max(0.0, v[i] - lo);
  }
  return std::min(v[i] + up, std::max(v[i] - down, o));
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

TEST(LocalBounds, ClipToReachMatchesTheLiteralDefinition) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> val(-1.0, 1.0), wide(-3.0, 3.0), weight(0.0, 0.4);
  std::bernoulli_distribution bit(0.5);
  for (const Grid& g : grids()) {
    std::vector<double> v(g.size()), o(g.size());
    std::vector<std::uint8_t> near(g.size());
    for (std::size_t i = 0; i < g.size(); ++i) {
      v[i] = val(rng);
      o[i] = wide(rng);
      near[i] = !on_edge(g, g.multi(i)) && bit(rng);
    }
    double c[kMaxDims];
    for (int k = 0; k < g.dims(); ++k) c[k] = weight(rng);
    // every block layout the solver can choose: axes 0..m fixed per block
    for (int m = -1; m <= g.dims() - 2; ++m) {
      const std::size_t len = m < 0 ? g.size() : g.stride(m);
      std::vector<double> up(len), down(len), got = o;
      for (std::size_t off = 0; off < g.size(); off += len)
        clip_to_reach(g, m, v.data(), off, len, c, near.data() + off, got.data() + off, up.data(), down.data());
      for (std::size_t i = 0; i < g.size(); ++i) {
        const double e = near[i] ? reach_literal(g, v, i, c, o[i]) : o[i];
        ASSERT_NEAR(got[i], e, 1e-15) << "node " << i << " of a " << g.dims() << "-D grid, m = " << m;
      }
    }
  }
}
