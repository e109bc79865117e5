// specs/quad6d.stl, the 6-D planar quadrotor, end to end through the `hjc`
// executable: it checks, plans into one until stage, and compiles at 7
// nodes per axis (7^6 = 117,649 nodes, the attitude periodic; about 2 s on
// two cores) into a file whose /value is V(., 0) on the 6-D grid, below the
// pad's largest margin, 0.5, everywhere. The spec's own grid (882,090
// nodes, about 20 s) is docs/examples.md's.
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// here, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "run.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <vector>

using namespace hjc::test;

TEST(Quad6D, Checks) {
  auto dir = scratch_dir("quad6d_check");
  auto r = run_hjc("check '" + spec_path("quad6d.stl") + "'", dir);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("6-D (x, vx, y, vy, phi, omega)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 spec (land)"), std::string::npos) << r.out;
}

TEST(Quad6D, PlansOneUntilStage) {
  auto dir = scratch_dir("quad6d_plan");
  auto r = run_hjc("plan '" + spec_path("quad6d.stl") + "'", dir);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("walls U[0,3] pad"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 stage,"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("r = pad"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("q = walls"), std::string::npos) << r.out;
}

TEST(Quad6D, CompilesAtSevenNodesPerAxisIntoA6DValue) {
  auto dir = scratch_dir("quad6d_compile");
  const auto out = dir / "quad6d.h5";
  auto r = run_hjc("compile '" + spec_path("quad6d.stl") + "' --nodes 7 --threads 2 --quiet -o '" + out.string() + "'",
                   dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));

  hid_t f = H5Fopen(out.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  hid_t d = H5Dopen2(f, "/value", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  hid_t space = H5Dget_space(d);
  ASSERT_EQ(H5Sget_simple_extent_ndims(space), 6);
  hsize_t dims[6] = {};
  H5Sget_simple_extent_dims(space, dims, nullptr);
  for (hsize_t n : dims) EXPECT_EQ(n, 7u);  // the periodic phi axis too: 7 distinct nodes
  std::vector<double> v(7 * 7 * 7 * 7 * 7 * 7);
  EXPECT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);  // float32 on disk
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);

  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  EXPECT_LE(*hi, 0.5 + 1e-3) << "V above the pad's largest margin";
  EXPECT_LT(*lo, 0.0) << "V > 0 everywhere, even outside the walls";
}
