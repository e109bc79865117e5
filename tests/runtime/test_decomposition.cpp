// How a grid is split over ranks (runtime/decomposition.hpp), without MPI:
// the runs, the chosen array of ranks, the halos, the parts' coordinates
// (bitwise the whole grid's, wrapping on a split periodic axis) and the
// owned values.
#include "runtime/decomposition.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <numeric>
#include <stdexcept>

namespace hjc::rt {
namespace {

Grid grid(std::vector<std::size_t> nodes, std::vector<bool> periodic = {}) {
  std::vector<Axis> axes;
  for (std::size_t k = 0; k < nodes.size(); ++k)
    axes.push_back({"x" + std::to_string(k), -1.3, 2.9, nodes[k], k < periodic.size() && periodic[k]});
  return Grid(axes);
}

TEST(Decomposition, RunsAreAsEvenAsPossibleAndCoverTheAxis) {
  std::size_t b = 0, c = 0;
  const std::size_t want[3][2] = {{0, 14}, {14, 14}, {28, 13}};  // 41 nodes over 3 ranks
  for (int p = 0; p < 3; ++p) {
    axis_run(41, 3, p, b, c);
    EXPECT_EQ(b, want[p][0]);
    EXPECT_EQ(c, want[p][1]);
  }
  for (std::size_t n : {7u, 12u, 41u, 100u})
    for (int parts = 1; parts <= 5; ++parts) {
      std::size_t next = 0;
      for (int p = 0; p < parts; ++p) {
        axis_run(n, parts, p, b, c);
        EXPECT_EQ(b, next);
        next = b + c;
      }
      EXPECT_EQ(next, n);
    }
}

TEST(Decomposition, TheChosenArraySendsTheFewestHaloNodes) {
  // a square: 4 ranks as slabs (2 faces of 41) or 2 x 2 (4 half-faces) tie; slabs win the tie
  EXPECT_EQ(choose_ranks_per_axis(grid({41, 41}), 4)[0], 4);
  // a long axis 1: split it
  const auto r = choose_ranks_per_axis(grid({9, 200}), 2);
  EXPECT_EQ(r[0], 1);
  EXPECT_EQ(r[1], 2);
  // 6-D at 41 nodes over 64 ranks: the product is 64, no axis over its limit
  const Grid g6 = grid({41, 41, 41, 41, 41, 41});
  const auto r6 = choose_ranks_per_axis(g6, 64);
  int product = 1;
  for (int k = 0; k < 6; ++k) product *= r6[static_cast<std::size_t>(k)];
  EXPECT_EQ(product, 64);
  // too many ranks for the grid: every rank needs 3 nodes along each axis it splits
  EXPECT_THROW(choose_ranks_per_axis(grid({5}), 2), std::invalid_argument);
  EXPECT_EQ(choose_ranks_per_axis(grid({6}), 2)[0], 2);
}

TEST(Decomposition, RequestedArraysAreChecked) {
  const Grid g = grid({11, 21});
  EXPECT_NO_THROW(check_ranks_per_axis(g, std::vector<int>{1, 4}, 4));
  auto message = [&](std::vector<int> r, int ranks) {
    try {
      check_ranks_per_axis(g, r, ranks);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({2}, 2).find("1 counts for a 2-D grid"), std::string::npos);
  EXPECT_NE(message({2, 2}, 2).find("multiply to 4, but 2 ranks run"), std::string::npos);
  EXPECT_NE(message({2, 1}, 1).find("multiply to 2, but 1 rank runs (mpirun -n 2 runs as many)"), std::string::npos);
  EXPECT_NE(message({4, 1}, 4).find("axis 0 ('x0') has 11 nodes, too few for 4 ranks (at most 3"), std::string::npos);
  EXPECT_NE(message({0, 2}, 2).find("0 ranks on axis 0"), std::string::npos);
}

TEST(Decomposition, HalosFaceTheNeighboursAndWrapOnAPeriodicAxis) {
  const Grid g = grid({41, 12}, {false, true});
  const std::vector<int> r{3, 2};
  for (int rank = 0; rank < 6; ++rank) {
    const Decomposition d = decompose(g, r, rank);
    EXPECT_EQ(d.coords[0], rank / 2);
    EXPECT_EQ(d.coords[1], rank % 2);
    EXPECT_EQ(d.halo_lo[0], d.coords[0] > 0 ? kGhostWidth : 0u);  // no halo at the grid's edge
    EXPECT_EQ(d.halo_hi[0], d.coords[0] < 2 ? kGhostWidth : 0u);
    EXPECT_EQ(d.halo_lo[1], kGhostWidth);  // periodic: both sides
    EXPECT_EQ(d.halo_hi[1], kGhostWidth);
    const Grid part(g.axes(), d.part());
    EXPECT_TRUE(part.is_part());
    EXPECT_EQ(part.boundary(1), AxisBoundary::extrapolate);  // its ends are halos, never a wrap
    EXPECT_EQ(part.halo(0, 0), d.coords[0] > 0);
    EXPECT_FALSE(part.halo(0, 0) && d.coords[0] == 0);
    // every node's coordinates are the whole grid's node's, bit for bit
    for (int k = 0; k < 2; ++k)
      for (std::size_t i = 0; i < part.extent(k); ++i) {
        const double a = part.coord(k, i), b = g.coord(k, part.global_index(k, i));
        EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
      }
  }
  // rank 0's low halo on the periodic axis holds the last 3 nodes
  const Grid part0(g.axes(), decompose(g, r, 0).part());
  EXPECT_EQ(part0.global_index(1, 0), 9u);
  EXPECT_EQ(part0.global_index(1, 2), 11u);
  EXPECT_EQ(part0.global_index(1, 3), 0u);
}

TEST(Decomposition, OwnedValuesDropTheHalos) {
  const Grid g = grid({10, 9});
  const std::vector<int> r{2, 3};
  std::vector<double> whole(g.size());
  std::iota(whole.begin(), whole.end(), 0.0);
  std::vector<int> owner(g.size(), -1);
  for (int rank = 0; rank < 6; ++rank) {
    const Decomposition d = decompose(g, r, rank);
    const Grid part(g.axes(), d.part());
    std::vector<double> local(part.size());
    for (std::size_t i = 0; i < part.size(); ++i) {
      const MultiIndex m = part.multi(i);
      local[i] = whole[g.flat({part.global_index(0, m[0]), part.global_index(1, m[1])})];
    }
    const std::vector<double> owned = owned_values(d, part, local);
    ASSERT_EQ(owned.size(), d.owned_nodes());
    std::size_t at = 0;
    for (std::size_t i = d.begin[0]; i < d.begin[0] + d.count[0]; ++i)
      for (std::size_t j = d.begin[1]; j < d.begin[1] + d.count[1]; ++j) {
        EXPECT_EQ(owned[at++], whole[g.flat({i, j})]);
        EXPECT_EQ(owner[g.flat({i, j})], -1) << "owned twice";
        owner[g.flat({i, j})] = rank;
      }
  }
  for (int o : owner) EXPECT_NE(o, -1) << "a node nobody owns";
}

}  // namespace
}  // namespace hjc::rt
