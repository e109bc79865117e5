// `hjc simulate` and `hjc certify` end to end: the acceptance on
// Counter-Example 1 and the drone, the JSON answers, the trace file, and
// every bad argument as one line with exit 1 (bad input) or 2 (usage), with
// no partial output file.
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// here, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "tests/e2e/run.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>

using namespace hjc::test;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

/// specs/<file> compiled (spec, extra flags) into dir/out.h5, once per test.
fs::path compiled(const fs::path& dir, const std::string& file, const std::string& spec, const std::string& extra = "") {
  auto out = dir / (spec + ".h5");
  auto r = run_hjc("compile " + q(spec_path(file)) + " --spec " + spec + " -o " + q(out) + " --threads 2 -q " + extra,
                   dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  return out;
}

nlohmann::json simulate_json(const fs::path& h5, const std::string& args, const fs::path& dir) {
  auto r = run_hjc("simulate " + q(h5) + " " + args + " --json", dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

}  // namespace

// Counter-Example 1 from x = -2: `gra` holds with robustness >= 0.9 under the
// worst, zero and random disturbances; the worst case makes `reach` fail.
TEST(SimulateCli, CounterExampleOne) {
  auto dir = scratch_dir("simulate_ce1");
  auto gra = compiled(dir, "line.stl", "gra");
  for (const char* d : {"worst", "zero", "random", "random:9"}) {
    auto j = simulate_json(gra, std::string("--from x=-2 --disturbance ") + d, dir);
    EXPECT_GE(j["robustness"].get<double>(), 0.9) << d;
    EXPECT_TRUE(j["satisfied"].get<bool>()) << d;
    EXPECT_NEAR(j["value_at_start"].get<double>(), 1.0, 0.02);
    EXPECT_GT(j["samples"].get<int>(), 100);
    EXPECT_TRUE(j["trace"].is_null());
  }
  auto reach = compiled(dir, "line.stl", "reach");
  auto j = simulate_json(reach, "--from x=-2", dir);
  EXPECT_LT(j["robustness"].get<double>(), 0.0);
  EXPECT_FALSE(j["satisfied"].get<bool>());
}

// The drone (default grid): worst case from (3, 3) satisfies, from (0, 0)
// (V = -0.39) it fails; the trace file is what `hjc monitor` reads.
TEST(SimulateCli, DroneAndItsTrace) {
  auto dir = scratch_dir("simulate_drone");
  auto h5 = compiled(dir, "drone.stl", "comm_or_land");
  auto good = simulate_json(h5, "--from px=3,py=3 -o " + q(dir / "good.csv"), dir);
  EXPECT_GT(good["robustness"].get<double>(), 0.0);
  EXPECT_EQ(good["trace"].get<std::string>(), (dir / "good.csv").string());
  auto bad = simulate_json(h5, "--from px=0,py=0", dir);
  EXPECT_LT(bad["robustness"].get<double>(), 0.0);
  EXPECT_NEAR(bad["value_at_start"].get<double>(), -0.39, 0.05);
  const std::string header = slurp(dir / "good.csv").substr(0, slurp(dir / "good.csv").find('\n'));
  EXPECT_EQ(header, "t,px,py,u[0],u[1],d[0],d[1],V,stage");
  // The monitor agrees with simulate on the trace it wrote.
  auto m = run_hjc("monitor " + q(spec_path("drone.stl")) + " " + q(dir / "good.csv") + " --json", dir);
  ASSERT_EQ(m.rc, 0) << m.err;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(m.out)["robustness"].get<double>(), good["robustness"].get<double>());
  // Text: the start, the hand-overs, the verdict.
  auto t = run_hjc("simulate " + q(h5) + " --from px=3,py=3", dir);
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_NE(t.out.find("comm_or_land from px = 3, py = 3: V = 0.39"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("reached the target of stage 1"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find(": satisfied"), std::string::npos) << t.out;
}

// A state formula has no time: simulate reports its value at the start
// (no step of 1e-12, no "samples to t = 0"), certify says V < 0 and V = 0
// (not "V < -0").
TEST(SimulateCli, AStateFormulaIsItsValueAtTheStart) {
  auto dir = scratch_dir("state_formula");
  const auto spec = dir / "s.stl";
  std::ofstream(spec) << "system s {\n  state { x in [-2, 2] nodes 41 }\n  control u in [-1, 1]\n"
                         "  dynamics { x' = u }\n}\npred goal = 0.5 - abs(x)\nspec ra = goal\n";
  const auto h5 = dir / "s.h5";
  ASSERT_EQ(run_hjc("compile " + q(spec) + " -q -o " + q(h5), dir).rc, 0);
  auto r = run_hjc("simulate " + q(h5) + " --from x=0.2", dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("ra from x = 0.2: V = 0.3; a state formula (no time): its value is its predicate's at the start"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("1e-12"), std::string::npos) << r.out;
  const auto j = simulate_json(h5, "--from x=0.2", dir);
  EXPECT_EQ(j["dt"].get<double>(), 0.0);
  EXPECT_EQ(j["samples"].get<int>(), 1);
  r = run_hjc("certify " + q(h5) + " --samples 20", dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("  V < 0: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  V = 0: "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("-0"), std::string::npos) << r.out;
}

TEST(SimulateCli, BadArgumentsAreOneLineErrors) {
  auto dir = scratch_dir("simulate_errors");
  auto h5 = compiled(dir, "line.stl", "gra");
  struct Case {
    std::string args;
    int rc;
    std::string err;
  };
  const std::vector<Case> cases = {
      {"--from y=1", 1, "hjc simulate: error: unknown state 'y'; the states are x\n"},
      {"--from x=abc", 2, "hjc simulate: error: --from x: 'abc' is not a finite number\n"},
      {"--from x=1,x=2", 2, "hjc simulate: error: --from: x is given twice\n"},
      {"--from x=9", 1, "hjc simulate: error: the start x = 9 is outside the grid's [-6, 6]\n"},
      {"--from x=0 --dt -1", 2, "hjc simulate: error: --dt: -1 is not a positive step\n"},
      // a step so short the trace would not fit (ceil(4 / 1e-300) was undefined, 1e-8 ran out of memory)
      {"--from x=0 --dt 1e-300", 1,
       "hjc simulate: error: --dt 1e-300 gives 4e+300 samples over the horizon 4, more than the 1e+07 a trace may "
       "hold; use a larger --dt (the CFL step is 0.00375)\n"},
      {"--from x=0 --dt 1e-8", 1,
       "hjc simulate: error: --dt 1e-08 gives 4e+08 samples over the horizon 4, more than the 1e+07 a trace may "
       "hold; use a larger --dt (the CFL step is 0.00375)\n"},
      {"--from x=0 --disturbance gusty", 1,
       "hjc simulate: error: --disturbance gusty: expected worst, zero, random[:SEED] or a FILE.csv\n"},
      {"--from x=0 --disturbance random:-3", 1,
       "hjc simulate: error: --disturbance random:-3: the seed '-3' is not a whole number\n"},
      {"--from x=0 --disturbance " + q(dir / "none.csv"), 1,
       "hjc simulate: error: " + (dir / "none.csv").string() + ": cannot read the trace: no such file\n"},
  };
  for (const auto& c : cases) {
    auto r = run_hjc("simulate " + q(h5) + " " + c.args, dir);
    EXPECT_EQ(r.rc, c.rc) << c.args;
    EXPECT_EQ(r.err, c.err) << c.args;
  }
  // a step longer than the CFL step (1e300 was one Euler step over the whole horizon): cut to it, with a warning
  for (const char* dt : {"1", "1e300"}) {
    auto r = run_hjc("simulate " + q(h5) + " --from x=0 --dt " + dt + " --json", dir);
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.err.find(std::string("hjc simulate: warning: --dt ") + (dt[1] ? "1e+300" : "1") +
                         " is longer than the grid's CFL step 0.00375: the steps are cut to it"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.out.find("\"dt\":0.00375"), std::string::npos) << r.out;
  }
  // An unwritable trace: the error names it, and nothing is left behind.
  auto r = run_hjc("simulate " + q(h5) + " --from x=0 -o " + q(dir / "no" / "t.csv"), dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("t.csv: cannot write in"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "no"));
  auto missing = run_hjc("simulate " + q(dir / "missing.h5") + " --from x=0", dir);
  EXPECT_EQ(missing.rc, 1);
  EXPECT_EQ(missing.err.rfind("hjc simulate: error: ", 0), 0u) << missing.err;
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
}

// A file without the time history: simulate says so and how to fix it.
TEST(SimulateCli, AFileWithoutTimeHistoryIsRefusedWithTheFix) {
  auto dir = scratch_dir("simulate_history");
  auto h5 = compiled(dir, "line.stl", "gra", "--every 4");
  auto r = run_hjc("simulate " + q(h5) + " --from x=0", dir);
  EXPECT_EQ(r.rc, 0) << r.err;  // 0 and 4: linear in between, still a history
  auto only0 = dir / "only0.h5";
  {
    std::ofstream out(dir / "s.stl");
    out << slurp(spec_path("line.stl")) << "solve gra { output \"only0.h5\" at 0 }\n";
  }
  auto c = run_hjc("compile " + q(dir / "s.stl") + " --spec gra -q -o " + q(only0), dir);
  ASSERT_EQ(c.rc, 0) << c.err;
  auto s = run_hjc("simulate " + q(only0) + " --from x=0", dir);
  EXPECT_EQ(s.rc, 1);
  EXPECT_NE(s.err.find("stores V only at t = 0"), std::string::npos) << s.err;
  EXPECT_NE(s.err.find("--every DT"), std::string::npos) << s.err;
}

// The acceptance on the drone: >= 99% of the states with V > 0.1
// satisfied under every disturbance, >= 99% of those with V < -0.1
// falsified by the worst case.
TEST(CertifyCli, DroneCertifies) {
  auto dir = scratch_dir("certify_drone");
  auto h5 = compiled(dir, "drone.stl", "comm_or_land");
  auto r = run_hjc("certify " + q(h5) + " --samples 400 --margin 0.1 --json", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  const double pn = j["positive"]["n"], ps = j["positive"]["satisfied"];
  const double nn = j["negative"]["n"], nf = j["negative"]["falsified"];
  ASSERT_GT(pn, 10);
  ASSERT_GT(nn, 100);
  EXPECT_GE(ps / pn, 0.99);
  EXPECT_GE(nf / nn, 0.99);
  EXPECT_TRUE(j["counterexamples"].is_array());
}

// The same answer on any number of threads; the text report.
TEST(CertifyCli, ThreadCountDoesNotChangeTheAnswer) {
  auto dir = scratch_dir("certify_threads");
  auto h5 = compiled(dir, "line.stl", "gra");
  auto one = run_hjc("certify " + q(h5) + " --samples 60 --seed 4 --threads 1 --json", dir);
  auto two = run_hjc("certify " + q(h5) + " --samples 60 --seed 4 --threads 2 --json", dir);
  ASSERT_EQ(one.rc, 0) << one.err;
  auto a = nlohmann::json::parse(one.out), b = nlohmann::json::parse(two.out);
  EXPECT_EQ(a["positive"], b["positive"]);
  EXPECT_EQ(a["negative"], b["negative"]);
  EXPECT_EQ(a["counterexamples"], b["counterexamples"]);
  auto text = run_hjc("certify " + q(h5) + " --samples 20", dir);
  ASSERT_EQ(text.rc, 0) << text.err;
  EXPECT_NE(text.out.find("certify gra: 20 initial states, 4 traces each (worst + 3 random)"), std::string::npos)
      << text.out;
}

TEST(CertifyCli, BadArgumentsAreOneLineErrors) {
  auto dir = scratch_dir("certify_errors");
  auto h5 = compiled(dir, "line.stl", "gra");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--samples 0", "hjc certify: error: --samples: needs at least 1\n"},
      {"--margin -1", "hjc certify: error: --margin: -1 is negative\n"},
      {"--margin x", "hjc certify: error: --margin: 'x' is not a finite number\n"},
      {"--dt 0", "hjc certify: error: --dt: 0 is not a positive step\n"},
  };
  for (const auto& [args, err] : cases) {
    auto r = run_hjc("certify " + q(h5) + " " + args, dir);
    EXPECT_EQ(r.rc, 2) << args;
    EXPECT_EQ(r.err, err) << args;
  }
  auto missing = run_hjc("certify " + q(dir / "missing.h5"), dir);
  EXPECT_EQ(missing.rc, 1);
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
}

namespace {

/// Air3D on n^3 nodes over T = 3: compiled with `every 0.1` in single
/// precision, the file is at most 1/3 of its values as float64; simulate
/// from it matches a file with snapshots every 0.005 (about every solver
/// step) to 1e-2 in robustness.
void air3d_history(int n) {
  auto dir = scratch_dir("air3d_history_" + std::to_string(n));
  std::string text = slurp(spec_path("air3d.stl"));
  auto set = [&](const std::string& from, const std::string& to) { text.replace(text.find(from), from.size(), to); };
  set("nodes 51", "nodes " + std::to_string(n));
  set("nodes 40", "nodes " + std::to_string(n));
  set("nodes 50 periodic", "nodes " + std::to_string(n) + " periodic");
  set("G[0, 2.8]", "G[0, 3]");
  { std::ofstream(dir / "a.stl") << text; }
  auto coarse = dir / "every01.h5", fine = dir / "every0005.h5";
  auto r = run_hjc("compile " + q(dir / "a.stl") + " --every 0.1 --store-precision single -q -o " + q(coarse), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  r = run_hjc("compile " + q(dir / "a.stl") + " --every 0.005 -q -o " + q(fine), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  // 31 snapshots and V(., 0), n^3 values each.
  const double raw = 32.0 * n * n * n * 8.0;
  EXPECT_LE(static_cast<double>(fs::file_size(coarse)), raw / 3.0);
  for (const char* from : {"x=8,y=2,psi=1", "x=6,y=-1,psi=2.5", "x=10,y=0,psi=3.14", "x=7,y=3,psi=4"}) {
    const std::string args = std::string("--from ") + from;
    const double a = simulate_json(coarse, args, dir)["robustness"].get<double>();
    const double b = simulate_json(fine, args, dir)["robustness"].get<double>();
    EXPECT_NEAR(a, b, 1e-2) << from;
  }
}

}  // namespace

TEST(SimulateCli, TimeHistoryEveryTenthMatchesEveryStep) { air3d_history(25); }
TEST(SimulateCli, TimeHistoryEveryTenthMatchesEveryStepFull) { air3d_history(51); }
