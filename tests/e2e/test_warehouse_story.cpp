// The paper's Example 2 story, end to end through the `hjc` executable, on
// specs/warehouse_story.stl (and its parked-B variant) at a coarse grid
// (21 x 11 x 21 x 11, about a second per spec on two cores). From
// x0 = A at (3, 2.5), B at (9, 2.5) in the 5 m aisle:
//   b_only = q U[0,40] rB                      < 0  (B cannot make it in 40 s)
//   either = (q U[0,60] rA) | (q U[0,40] rB)   > 0  (A can, in 60 s)
//   either with B parked                       < 0  (only if B moves aside)
// The file's comments derive the exact values (-7, 0.4, -0.4); the test
// asserts the signs, with margins, not the grid's numbers (the grid's
// `either` is 0.50 here, the largest nodal value of the shelf's target:
// the passing margin is under-resolved; docs/accuracy.md has its
// convergence), and that V never exceeds sup rA = sup rB = 1 anywhere (the
// grid-edge rule and the step bounds of runtime/README.md).
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// here, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "run.hpp"

#include "hjc/hjc.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace hjc::test;

namespace {

constexpr const char* kNodes = "ax=21,ay=11,bx=21,by=11";
constexpr const char* kX0 = "ax=3,ay=2.5,bx=9,by=2.5";

/// Compiles `spec` of specs/<file> at the coarse grid and evaluates it at x0.
double value_at_x0(const std::string& file, const std::string& spec) {
  auto dir = scratch_dir("warehouse_story_" + fs::path(file).stem().string() + "_" + spec);
  auto out = dir / (spec + ".h5");
  auto r = run_hjc("compile '" + spec_path(file) + "' --spec " + spec + " -o '" + out.string() +
                       "' --threads 2 --quiet --nodes " + kNodes,
                   dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  if (r.rc != 0) return std::nan("");
  const auto sol = hjc::Solution::load(out.string(), false);
  const auto& v = sol.data().answer.values;
  EXPECT_LE(*std::max_element(v.begin(), v.end()), 1.0 + 1e-3) << "V above the targets' supremum";
  auto j = eval_json(out, kX0, dir);
  EXPECT_EQ(j["satisfiable"].get<bool>(), j["value"].get<double>() > 0);
  std::printf("%s %s: V(x0, 0) = %.4g\n", file.c_str(), spec.c_str(), j["value"].get<double>());
  return j["value"].get<double>();
}

}  // namespace

TEST(WarehouseStory, BCannotReachTheShelfIn40s) {
  EXPECT_LT(value_at_x0("warehouse_story.stl", "b_only"), -1.0);  // exact -7
}

TEST(WarehouseStory, ACanIn60s) {
  EXPECT_GT(value_at_x0("warehouse_story.stl", "either"), 0.1);  // exact 0.4
  EXPECT_GT(value_at_x0("warehouse_story.stl", "a_only"), 0.1);
}

TEST(WarehouseStory, OnlyIfBMovesOutOfItsWay) {
  EXPECT_LT(value_at_x0("warehouse_story_b_frozen.stl", "either"), -0.1);  // exact -0.4
}
