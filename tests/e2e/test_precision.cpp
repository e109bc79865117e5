// The compute precision (`precision single|double`, --precision,
// SolveOptions::precision) as a setting: how the spec, the options and the
// CLI resolve it, the store precision that follows it unless set, and the
// value file that records it. What single precision does to the numbers is
// the runtime's (docs/accuracy.md); these tests expect no difference in
// value either way, and no equality either.
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// here, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "run.hpp"

#include "hjc/hjc.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

using namespace hjc::test;
using hjc::rt::Precision;

namespace {

hjc::Model model_of(const std::string& text) { return hjc::build_model(hjc::parse_string(text).take()); }

/// A 1-D reach-avoid on [0, 2] (two specs) with a `solve` block `block` (may be empty).
std::string line_spec(const std::string& block) {
  return "system line {\n  state { x in [-2, 2] nodes 41 }\n  control u in [-1, 1]\n"
         "  disturbance d in [-0.25, 0.25]\n  dynamics { x' = u + d }\n}\n"
         "pred goal = 0.3 - abs(x - 1)\npred safe = 1.8 - abs(x)\nspec s = safe U[0,2] goal\nspec near = F[0,1] goal\n" +
         block;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

}  // namespace

TEST(ComputePrecision, TheSpecAndTheOptionsResolveIt) {
  auto m = model_of(line_spec(""));
  auto r = hjc::resolve_settings(m, "s", {});
  EXPECT_EQ(r.solver.precision, Precision::float64);
  EXPECT_FALSE(r.single_precision);

  // computing in single with no store setting stores float32
  m = model_of(line_spec("solve { precision single }\n"));
  ASSERT_EQ(m.solve_blocks.size(), 1u);
  EXPECT_EQ(m.solve_blocks[0].precision, Precision::float32);
  r = hjc::resolve_settings(m, "s", {});
  EXPECT_EQ(r.solver.precision, Precision::float32);
  EXPECT_TRUE(r.single_precision);
  // an explicit store precision wins, from the options or from the spec
  r = hjc::resolve_settings(m, "s", hjc::SolveOptions{.single_precision = false});
  EXPECT_EQ(r.solver.precision, Precision::float32);
  EXPECT_FALSE(r.single_precision);
  m = model_of(line_spec("solve { store double; precision single }\n"));
  r = hjc::resolve_settings(m, "s", {});
  EXPECT_EQ(r.solver.precision, Precision::float32);
  EXPECT_FALSE(r.single_precision);
  // the options override the spec's precision; the store follows them
  r = hjc::resolve_settings(model_of(line_spec("solve { precision single }\n")), "s",
                            hjc::SolveOptions{.precision = Precision::float64});
  EXPECT_EQ(r.solver.precision, Precision::float64);
  EXPECT_FALSE(r.single_precision);
  r = hjc::resolve_settings(model_of(line_spec("")), "s", hjc::SolveOptions{.precision = Precision::float32});
  EXPECT_EQ(r.solver.precision, Precision::float32);
  EXPECT_TRUE(r.single_precision);
  // a block for one spec overrides the block for all, for that spec only
  m = model_of(line_spec("solve { precision single }\nsolve near { precision double }\n"));
  EXPECT_EQ(hjc::resolve_settings(m, "s", {}).solver.precision, Precision::float32);
  EXPECT_EQ(hjc::resolve_settings(m, "near", {}).solver.precision, Precision::float64);
  EXPECT_FALSE(hjc::resolve_settings(m, "near", {}).single_precision);

  const auto j = nlohmann::json::parse(hjc::settings_json(hjc::resolve_settings(m, "s", {})));
  EXPECT_EQ(j["precision"], "single");
  EXPECT_EQ(j["store_precision"], "single");
}

// The library: solve() hands the precision to the file (attribute and settings).
TEST(ComputePrecision, SolveRecordsItInTheFile) {
  auto dir = scratch_dir("precision_solve");
  auto m = model_of(line_spec(""));
  auto plan = hjc::plan(m, "s");
  auto sol = hjc::solve(m, plan, hjc::SolveOptions{.threads = 1, .precision = Precision::float32});
  EXPECT_EQ(sol.data().precision, Precision::float32);
  EXPECT_TRUE(sol.data().single_precision);
  const auto path = (dir / "s.h5").string();
  sol.save(path);
  auto back = hjc::rt::read_value_file(path);
  EXPECT_EQ(back.precision, Precision::float32);
  EXPECT_TRUE(back.single_precision);
  EXPECT_EQ(nlohmann::json::parse(back.settings_json)["precision"], "single");
}

// hjc compile: --precision, the summary line, the spec's setting, the store
// precision that follows it; hjc eval reads every kind of file, older ones
// (no `precision` attribute) included.
TEST(ComputePrecision, CompileAndEval) {
  auto dir = scratch_dir("precision_cli");
  std::ofstream(dir / "a.stl") << line_spec("");
  const std::string spec = q(dir / "a.stl") + " --spec s --threads 1 --every 0.5";
  const auto single = dir / "single.h5", both = dir / "single_stored_double.h5", plain = dir / "double.h5";

  auto r = run_hjc("compile " + spec + " --precision single -o " + q(single), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("computed in single precision, stored as float32"), std::string::npos) << r.err;
  auto vf = hjc::rt::read_value_file(single.string());
  EXPECT_EQ(vf.precision, Precision::float32);
  EXPECT_TRUE(vf.single_precision);
  EXPECT_EQ(nlohmann::json::parse(vf.settings_json)["precision"], "single");

  r = run_hjc("compile " + spec + " --precision single --store-precision double -o " + q(both), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("computed in single precision, stored as float64"), std::string::npos) << r.err;
  vf = hjc::rt::read_value_file(both.string());
  EXPECT_EQ(vf.precision, Precision::float32);
  EXPECT_FALSE(vf.single_precision);

  r = run_hjc("compile " + spec + " -o " + q(plain), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("computed in double precision, stored as float64"), std::string::npos) << r.err;
  EXPECT_EQ(hjc::rt::read_value_file(plain.string()).precision, Precision::float64);

  // the spec's `precision single`; the command line overrides it
  std::ofstream(dir / "b.stl") << line_spec("solve { precision single }\n");
  r = run_hjc("compile " + q(dir / "b.stl") + " --spec s --threads 1 -o " + q(dir / "b.h5"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("computed in single precision, stored as float32"), std::string::npos) << r.err;
  r = run_hjc("compile " + q(dir / "b.stl") + " --spec s --threads 1 -q --precision double -o " + q(dir / "b2.h5"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(hjc::rt::read_value_file((dir / "b2.h5").string()).precision, Precision::float64);

  // an older file: the same as `plain` without the attribute
  const auto old = dir / "old.h5";
  fs::copy_file(plain, old);
  {
    hid_t f = H5Fopen(old.string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_GE(H5Adelete(f, "precision"), 0);
    H5Fclose(f);
  }
  EXPECT_EQ(hjc::rt::read_value_file(old.string()).precision, Precision::float64);
  for (const auto& file : {single, both, plain, old}) {
    SCOPED_TRACE(file.string());
    const auto sol = hjc::Solution::load(file.string());
    const auto j = eval_json(file, "x=1", dir, "--time 0.5");
    EXPECT_DOUBLE_EQ(j["value"].get<double>(), sol.value({1.0}, 0.5));
    EXPECT_GT(j["value"].get<double>(), 0.0);  // in the goal
  }
}

TEST(ComputePrecision, BadValuesAreRefused) {
  auto dir = scratch_dir("precision_bad");
  std::ofstream(dir / "a.stl") << line_spec("");
  auto r = run_hjc("compile " + q(dir / "a.stl") + " --spec s --precision half -o " + q(dir / "a.h5"), dir);
  EXPECT_EQ(r.rc, 2) << r.err;  // a usage error
  EXPECT_NE(r.err.find("--precision: half not in {single,double}"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "a.h5"));
  r = run_hjc("bench --precision quad", dir);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("--precision: quad not in {single,double}"), std::string::npos) << r.err;

  // in the spec: the error names the place
  std::ofstream(dir / "b.stl") << line_spec("solve {\n  precision half\n}\n");
  r = run_hjc("compile " + q(dir / "b.stl") + " --spec s -o " + q(dir / "b.h5"), dir);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find((dir / "b.stl").string() + ":12:13: error: precision is 'single' (V computed in float32) or "
                                                   "'double', not 'half'"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "b.h5"));
}

// hjc bench says which precision each row was solved in.
TEST(ComputePrecision, BenchPrintsThePrecision) {
  auto dir = scratch_dir("precision_bench");
  auto r = run_hjc("bench --problem drone2d --threads 1 --precision single", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("precision"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("drone2d"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" single "), std::string::npos) << r.out;
  r = run_hjc("bench --problem drone2d --threads 1", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find(" double "), std::string::npos) << r.out;
}
