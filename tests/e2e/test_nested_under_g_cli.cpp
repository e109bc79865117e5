// A nested temporal target beside an outer G, as a user meets it: a
// holonomic robot (x' = u + d, |u| <= 1, |d| <= 0.01) that must visit A and
// then B within 4 s of A while never entering a disk obstacle.
//  - Blocked: the way from A (-2, 0) around the disk of radius 1.5 to B
//    (2, 0) takes 4.84 s > 4, so V < 0 at A's centre, `simulate` from there
//    is violated, and `certify` finds no state with V > 0.1 that fails.
//    (The min of separately solved values gave V(-2, 0) = +0.25 and a
//    closed loop straight through the obstacle.)
//  - Around: A and B at +-1.5 and a disk of radius 0.5 (about 3.3 s around):
//    V(A) > 0, the closed loop from A's centre satisfies the spec, and every
//    certified state with V > 0.1 holds.
#include "run.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace hjc::test {
namespace {

std::string robot(int nodes, double ab, double radius) {
  return fmt::format(R"(system robot {{
  state {{
    x in [-4, 4] nodes {0}
    y in [-4, 4] nodes {0}
  }}
  control     u[2] in ball(center = 0, radius = 1)
  disturbance d[2] in ball(center = 0, radius = 0.01)
  dynamics {{
    x' = u[0] + d[0]
    y' = u[1] + d[1]
  }}
}}
pred A   = 0.3 - norm(x + {1}, y)
pred B   = 0.3 - norm(x - {1}, y)
pred obs = norm(x, y) - {2}
spec nested = G[0,8] obs & F[0,4] (A & F[0,4] B)
)",
                     nodes, ab, radius);
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

/// Writes `text` as spec.stl in `dir` and compiles it; the value file.
fs::path compiled(const fs::path& dir, const std::string& text, const std::string& extra = "") {
  const fs::path spec = dir / "spec.stl", h5 = dir / "spec.h5";
  std::ofstream(spec) << text;
  auto r = run_hjc("compile " + q(spec) + " -o " + q(h5) + " -q --threads 2 " + extra, dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  return h5;
}

nlohmann::json json_of(const std::string& args, const fs::path& dir) {
  auto r = run_hjc(args + " --json", dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

// (compiled with a clock of its own: simulate and certify re-plan the file
// with the clock it was compiled with)
TEST(NestedUnderGCli, BlockedWayIsNotSatisfiable) {
  auto dir = scratch_dir("nested_under_g_blocked");
  auto h5 = compiled(dir, robot(81, 2, 1.5), "--clock-samples 4");
  auto v = eval_json(h5, "x=-2,y=0", dir);
  EXPECT_LT(v["value"].get<double>(), 0) << v.dump();
  EXPECT_FALSE(v["satisfiable"].get<bool>());
  auto sim = json_of("simulate " + q(h5) + " --from x=-2,y=0", dir);
  EXPECT_LT(sim["robustness"].get<double>(), 0) << "V < 0 but the closed loop holds: " << sim["robustness"];
  auto c = json_of("certify " + q(h5) + " --samples 200 --margin 0.1 --seed 3", dir);
  EXPECT_EQ(c["positive"]["n"], c["positive"]["satisfied"]) << c.dump();
}

TEST(NestedUnderGCli, WayAroundIsSatisfiableAndCertified) {
  auto dir = scratch_dir("nested_under_g_around");
  auto h5 = compiled(dir, robot(161, 1.5, 0.5));
  auto v = eval_json(h5, "x=-1.5,y=0", dir);
  EXPECT_NEAR(v["value"].get<double>(), 0.3, 0.05) << v.dump();
  auto sim = json_of("simulate " + q(h5) + " --from x=-1.5,y=0", dir);
  EXPECT_GT(sim["robustness"].get<double>(), 0.2) << sim["robustness"];
  auto c = json_of("certify " + q(h5) + " --samples 200 --margin 0.1 --seed 3", dir);
  EXPECT_GT(c["positive"]["n"].get<int>(), 50) << c.dump();
  EXPECT_EQ(c["positive"]["n"], c["positive"]["satisfied"]) << c.dump();
}

}  // namespace
}  // namespace hjc::test

namespace hjc::test {
namespace {

// --clock-samples outside 1..4096, or not a number: a usage error (exit 2)
// that names the option, from plan and compile alike; nothing is written.
TEST(NestedUnderGCli, ClockSamplesOutOfRangeIsAUsageError) {
  auto dir = scratch_dir("nested_under_g_clock_args");
  const fs::path spec = dir / "spec.stl", h5 = dir / "spec.h5";
  std::ofstream(spec) << robot(21, 2, 1.5);
  for (const std::string& cmd : {"plan " + q(spec), "compile " + q(spec) + " -o " + q(h5)})
    for (const char* bad : {"0", "4097", "abc"}) {
      auto r = run_hjc(cmd + " --clock-samples " + bad, dir);
      EXPECT_EQ(r.rc, 2) << cmd << " " << bad << ": " << r.err;
      EXPECT_NE(r.err.find("--clock-samples: Value " + std::string(bad) + " not in range 1 to 4096"),
                std::string::npos)
          << r.err;
    }
  EXPECT_FALSE(fs::exists(h5));
}

}  // namespace
}  // namespace hjc::test
