// mpirun -n P hjc compile gives bitwise the values of one process: every
// value array of the file, for P = 1..4, splits over one and two axes (the
// chosen one and --ranks-per-axis), uneven runs (41 nodes over 3 ranks), a
// split periodic axis, lockstep groups, memory conjunctions, Algorithm 1's
// slices, a recurrence's clock, folds of tubes of fewer axes, single
// precision and each scheme. Small grids here; the *Slow* cases run the
// specs at their own grids.
#include "mpirun.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace hjc::test {
namespace {

struct Split {
  int ranks;
  std::string per_axis;  // "" : chosen by hjc
};

struct Case {
  std::string name, spec, args;
  std::vector<Split> splits;
};

/// Compiles `c` once in one process (2 threads), then under mpirun for each
/// split (1 thread per rank), and compares the files.
void check(const Case& c) {
  const auto dir = scratch("bitwise-" + c.name);
  const std::string one = (dir / "one.h5").string();
  const std::string file = c.spec.find('/') != std::string::npos ? c.spec : spec(c.spec);  // a path, or a gallery spec
  const ShellRun r1 = shell(hjc("compile " + quoted(file) + " -o " + quoted(one) + " --threads 2 -q " + c.args));
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  for (const Split& s : c.splits) {
    const std::string split = (dir / ("p" + std::to_string(s.ranks) + "-" + s.per_axis + ".h5")).string();
    const std::string what = c.name + " on " + std::to_string(s.ranks) + " ranks" +
                             (s.per_axis.empty() ? "" : " split " + s.per_axis);
    const ShellRun r = shell(mpirun(s.ranks, "compile " + quoted(file) + " -o " + quoted(split) + " --threads 1 " +
                                            c.args + (s.per_axis.empty() ? "" : " --ranks-per-axis " + s.per_axis)));
    ASSERT_EQ(r.exit_code, 0) << what << "\n" << r.output;
    if (s.ranks > 1) {  // rank 0 alone speaks, and says how the grid was split
      EXPECT_NE(r.output.find("ranks: " + std::to_string(s.ranks) + ", the grid split"), std::string::npos) << r.output;
      EXPECT_EQ(r.output.find("wrote "), r.output.rfind("wrote ")) << "one `wrote` line\n" << r.output;
    }
    expect_same_values(one, split, what);
  }
}

TEST(MpiBitwise, TwoDimensionsOnOneToFourRanks) {
  // 41 nodes on axis 0: over 3 ranks the runs are 14, 14 and 13
  check({"drone", "drone", "--nodes 41", {{1, ""}, {2, ""}, {3, ""}, {4, ""}, {4, "2,2"}, {2, "1,2"}}});
}

TEST(MpiBitwise, SplitsOfAxesAcrossBlocksOverlapTheirExchanges) {
  // 9 x 61 x 72: y and psi's stride 4392 exceeds the block plan's 4096, so
  // a block fixes x and y (m = 1) and a split of y is exchanged while the
  // blocks away from its halos are computed (after x's, on 2 x 2)
  check({"air3d-blocks", "air3d", "--nodes x=9,y=61,psi=72", {{2, "1,2,1"}, {3, "1,3,1"}, {4, "2,2,1"}}});
}

TEST(MpiBitwise, OneDimension) { check({"line", "line", "--spec gra", {{2, ""}, {4, ""}}}); }

TEST(MpiBitwise, ThreeDimensionsWithTheSplitPeriodicAxis) {
  // Air3D's heading is periodic: split alone, and with another axis
  check({"air3d", "air3d", "--nodes 21", {{2, "1,1,2"}, {3, "1,1,3"}, {4, "2,1,2"}, {3, ""}}});
}

TEST(MpiBitwise, FourDimensionsOverOneAndTwoAxes) {
  // the unit-stride axis split too (a rank's rows are then shorter than one process's)
  check({"warehouse", "warehouse", "--nodes 11", {{2, ""}, {2, "1,1,1,2"}, {3, "1,1,3,1"}, {4, "1,2,1,2"}}});
}

// Targets and constraints that are a min or max of tubes of fewer axes
// (kept as their operands, each evaluated on a rank's part), under a
// constant terminal: the lazy edge ceilings fold the faces' values part by
// part on every rank's faces.
TEST(MpiBitwise, FoldsOfTubesOfFewerAxes) {
  const auto dir = scratch("bitwise-folds-spec");
  const std::string file = (dir / "folds.stl").string();
  std::ofstream(file) << R"(system two_robots {
  state {
    ax in [0, 20] nodes 11
    ay in [0, 4]  nodes 11
    bx in [0, 20] nodes 11
    by in [0, 4]  nodes 11
  }
  control uA[2] in ball(0, 1.0)
  control uB[2] in ball(0, 0.5)
  disturbance d[4] in ball(0, 0.2)
  dynamics {
    ax' = uA[0] + d[0]
    ay' = uA[1] + d[1]
    bx' = uB[0] + d[2]
    by' = uB[1] + d[3]
  }
}
pred rA = 1.0 - norm(ax - 19.5, ay - 2)
pred rB = 1.0 - norm(bx - 19.5, by - 2)
spec either = (min(ay - 0.5, 3.5 - ay) > 0 & min(by - 0.5, 3.5 - by) > 0) U[0,6] (rA | rB)
)";
  check({"folds", file, "", {{2, ""}, {3, "1,1,3,1"}, {4, "2,1,1,2"}, {3, "1,1,1,3"}}});
}

TEST(MpiBitwise, LockstepGroups) {
  check({"story", "warehouse_story", "--spec either --nodes 11", {{3, ""}, {4, "1,2,1,2"}}});
}

TEST(MpiBitwise, MemoryConjunction) { check({"visit", "warehouse_visit", "--spec visit --nodes 11", {{2, ""}, {2, "1,2"}}}); }

TEST(MpiBitwise, AlgorithmOnesSlices) { check({"patient", "patient", "--nodes 11", {{2, ""}, {3, "1,1,1,3"}}}); }

TEST(MpiBitwise, SinglePrecisionAndTheOtherSchemes) {
  check({"warehouse-single", "warehouse", "--nodes 11 --precision single", {{3, "1,1,1,3"}}});
  check({"warehouse-eno2", "warehouse", "--nodes 11 --scheme eno2 --rk 2", {{2, "1,1,1,2"}}});
  check({"air3d-upwind1", "air3d", "--nodes 21 --scheme upwind1 --rk 1", {{2, "1,2,1"}}});
}

// An unbounded window: every rank stops at the same checkpoint (the change
// over a window is reduced over the ranks), the values, the residual and
// the figures of how it converged are one process's.
TEST(MpiBitwise, AStageSolvedToConvergence) {
  // (on 21 nodes per axis the zero set never settles: 31 x 24 x 30 converges in 5 s)
  check({"air3d-forever", "air3d_forever", "--nodes x=31,y=24,psi=30", {{2, "1,1,2"}, {3, ""}, {4, "2,2,1"}}});
}

// A recurrence (docs/recurrence.md): the clock's rows are each rank's part,
// solved block by block; the maximum of p and the change of V(x, 0) are
// reduced over the ranks, so every rank stops at the same block.
TEST(MpiBitwise, ARecurrenceOnItsClock) {
  check({"patrol-forever", "patrol_forever", "--nodes 25", {{2, ""}, {3, ""}, {4, "2,2"}}});
}

TEST(MpiBitwise, SlowSpecsAtTheirOwnGrids) {
  check({"drone-full", "drone", "", {{2, ""}, {4, "2,2"}}});
  check({"air3d-full", "air3d", "", {{2, ""}, {4, "1,2,2"}}});
  check({"warehouse-full", "warehouse", "--every 10", {{2, ""}, {4, "2,1,2,1"}}});
  check({"quad6d", "quad6d", "--nodes 7", {{2, ""}, {4, "1,1,1,1,2,2"}}});
}

}  // namespace
}  // namespace hjc::test
