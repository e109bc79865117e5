// `hjc monitor` end to end: the text and JSON answers, the default spec, a
// spec the planner refuses, and every bad argument as one line (verbatim)
// with exit 1 (bad input) or 2 (usage).
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// here, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "tests/e2e/run.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

using namespace hjc::test;

namespace {

const char* const kSystem =
    "system s {\n"
    "  state { x in [-10, 10] nodes 3; y in [-1, 1] nodes 3 }\n"
    "  control u in [-1, 1]\n"
    "  dynamics { x' = u; y' = 0 }\n"
    "}\n";

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

/// dir/one.stl (one spec), dir/two.stl (two), dir/tr.csv: x = 0, 2, -1, 1, 0 at t = 0..4.
fs::path setup(const std::string& name) {
  auto dir = scratch_dir("monitor_" + name);
  write(dir / "one.stl", std::string(kSystem) + "pred p = x > 0.5\nspec reach = F[0,2] p\n");
  write(dir / "two.stl", std::string(kSystem) + "spec a = F[0,4] x\nspec b = G[0,4] x\n");
  write(dir / "tr.csv", "t,x\n0,0\n1,2\n2,-1\n3,1\n4,0\n");
  return dir;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

TEST(monitor_cli, TextAnswerWithTheDefaultSpec) {
  auto dir = setup("text");
  auto r = run_hjc("monitor " + q(dir / "one.stl") + " " + q(dir / "tr.csv"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "reach on " + (dir / "tr.csv").string() +
                       " (5 samples, t in [0, 4])\n"
                       "  robustness at t = 0: 1.5\n"
                       "  satisfied: robustness > 0, the trace meets reach with that margin\n");
}

TEST(monitor_cli, ViolatedAndBoundaryVerdicts) {
  auto dir = setup("verdicts");
  auto r = run_hjc("monitor " + q(dir / "two.stl") + " --spec b " + q(dir / "tr.csv"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;  // a violated spec is an answer, not an error
  EXPECT_NE(r.out.find("  robustness at t = 0: -1\n  violated: robustness < 0, the trace misses b by that margin\n"),
            std::string::npos)
      << r.out;
  r = run_hjc("monitor " + q(dir / "two.stl") + " --spec b --time 2.5 " + q(dir / "tr.csv"), dir);
  EXPECT_EQ(r.rc, 1);  // G[0,4] from 2.5 needs the trace until 6.5
  r = run_hjc("monitor " + q(dir / "one.stl") + " --time 2 " + q(dir / "tr.csv"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;  // F[0,2] (x - 0.5) from 2: max x on [2,4] is 1
  EXPECT_NE(r.out.find("robustness at t = 2: 0.5\n"), std::string::npos) << r.out;
  write(dir / "zero.csv", "t,x\n0,0.5\n2,0.5\n");
  r = run_hjc("monitor " + q(dir / "one.stl") + " " + q(dir / "zero.csv"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("  not satisfied: robustness = 0, the trace is on the boundary of reach (no margin either way)\n"),
            std::string::npos)
      << r.out;
}

TEST(monitor_cli, Json) {
  auto dir = setup("json");
  auto r = run_hjc("monitor " + q(dir / "two.stl") + " --spec a " + q(dir / "tr.csv") + " --json", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["robustness"].get<double>(), 2.0);
  EXPECT_EQ(j["satisfied"].get<bool>(), true);
  EXPECT_EQ(j["spec"].get<std::string>(), "a");
  EXPECT_EQ(j["samples"].get<int>(), 5);
  EXPECT_EQ(j["time"].get<double>(), 0.0);
  r = run_hjc("monitor " + q(dir / "two.stl") + " --json --spec b " + q(dir / "tr.csv"), dir);
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["robustness"].get<double>(), -1.0);
  EXPECT_EQ(j["satisfied"].get<bool>(), false);
  write(dir / "true.stl", std::string(kSystem) + "spec yes = true\n");
  r = run_hjc("monitor " + q(dir / "true.stl") + " --json " + q(dir / "tr.csv"), dir);
  j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["robustness"].is_null());  // +inf: JSON has no infinity
  EXPECT_EQ(j["satisfied"].get<bool>(), true);
}

TEST(monitor_cli, WorksForSpecsThePlannerRefuses) {
  auto dir = setup("refused");
  write(dir / "nested.stl", std::string(kSystem) + "pred p = x > 0.5\npred ok = x > -100\nspec nested = G[0,2] F[0,1] p & G[0,1] ok\n");
  auto r = run_hjc("compile " + q(dir / "nested.stl") + " -o " + q(dir / "n.h5"), dir);
  ASSERT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("not exactly decomposable"), std::string::npos) << r.err;
  r = run_hjc("monitor " + q(dir / "nested.stl") + " " + q(dir / "tr.csv") + " --json", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  // min over tau in [0,2] of max x on [tau, tau+1], minus 0.5: the window [1.6, 2.6] (x = 0.2 at both
  // ends); the finite recurrence is refused for the G beside it, which holds by 100
  EXPECT_NEAR(nlohmann::json::parse(r.out)["robustness"].get<double>(), 0.2 - 0.5, 1e-12) << r.out;
}

// An unbounded spec: its window runs to the end of the trace (x = 0, 2, -1,
// 1, 0 at t = 0..4), the text says so in a note, the JSON in finite_trace;
// monitoring it needs no plan (and no horizon the trace must reach).
TEST(monitor_cli, UnboundedSpecIsCutAtTheTraceEnd) {
  auto dir = setup("unbounded");
  write(dir / "inf.stl", std::string(kSystem) + "spec safe = G[1,inf) x > -2\nspec late = F[6,inf) x < 1\n");
  auto r = run_hjc("monitor " + q(dir / "inf.stl") + " --spec safe " + q(dir / "tr.csv"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out, "safe on " + (dir / "tr.csv").string() +
                       " (5 samples, t in [0, 4])\n"
                       "  robustness at t = 0: 1\n"  // min x on [1, 4] is -1 (t = 2), plus 2
                       "  note: finite-trace robustness: each unbounded window [t + a, inf) is cut at the trace's "
                       "end (t = 4), its last sample held past it (docs/monitor.md)\n"
                       "  satisfied: robustness > 0, the trace meets safe with that margin\n");
  r = run_hjc("monitor " + q(dir / "inf.stl") + " --spec late --json " + q(dir / "tr.csv"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["robustness"].get<double>(), 1.0);  // [6, inf) starts after the end: 1 - x(4), held
  EXPECT_EQ(j["finite_trace"].get<bool>(), true);
  r = run_hjc("monitor " + q(dir / "two.stl") + " --spec a --json " + q(dir / "tr.csv"), dir);
  EXPECT_FALSE(nlohmann::json::parse(r.out).contains("finite_trace")) << r.out;  // bounded: as it was
}

TEST(monitor_cli, BadInputIsOneLineAndExitOne) {
  auto dir = setup("bad_input");
  const std::string two = q(dir / "two.stl"), one = q(dir / "one.stl"), tr = q(dir / "tr.csv");
  const std::string two_path = (dir / "two.stl").string();
  struct Expect {
    std::string args, err;
  };
  write(dir / "ragged.csv", "t,x\n0,1\n1\n");
  write(dir / "ycol.csv", "t,y\n0,1\n4,2\n");
  write(dir / "short.csv", "t,x\n0,1\n1.5,2\n");
  write(dir / "late.csv", "t,x\n1,1\n4,2\n");
  const Expect cases[] = {
      {two + " " + tr, two_path + " defines 2 specs (a, b); choose one with --spec NAME"},
      {two + " --spec c " + tr, two_path + ": no spec named 'c' (the file has: a, b)"},
      {one + " " + q(dir / "none.csv"), (dir / "none.csv").string() + ": cannot read the trace: no such file"},
      {one + " " + q(dir / "ragged.csv"), (dir / "ragged.csv").string() + ":3: 1 values, but the header has 2 columns"},
      {one + " " + q(dir / "ycol.csv"), (dir / "ycol.csv").string() + ": no column 'x' (the columns are t, y)"},
      {one + " " + q(dir / "short.csv"),
       (dir / "short.csv").string() +
           ": the trace ends at t = 1.5 but the spec looks at it until t = 2 (its horizon 2 from t = 0)"},
      {one + " " + q(dir / "late.csv"),
       (dir / "late.csv").string() + ": the trace starts at t = 1, after t = 0 where the spec is evaluated"},
  };
  for (const auto& c : cases) {
    auto r = run_hjc("monitor " + c.args, dir);
    EXPECT_EQ(r.rc, 1) << c.args;
    EXPECT_EQ(r.err, "hjc monitor: error: " + c.err + "\n") << c.args;
    EXPECT_EQ(r.out, "") << c.args;
  }
}

TEST(monitor_cli, SpecTextErrorsArePositioned) {
  auto dir = setup("spec_errors");
  write(dir / "bad.stl", std::string(kSystem) + "spec a = F[0,1] xx\n");
  const std::string bad = (dir / "bad.stl").string();
  auto r = run_hjc("monitor " + q(dir / "bad.stl") + " " + q(dir / "tr.csv"), dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(r.err, bad + ":6:17: error: undefined name 'xx' (did you mean 'x'?)\n"
                         "  spec a = F[0,1] xx\n"
                         "                  ^~\n");
  write(dir / "syntax.stl", std::string(kSystem) + "spec a = F[0,1 x\n");
  r = run_hjc("monitor " + q(dir / "syntax.stl") + " " + q(dir / "tr.csv"), dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(r.err.rfind((dir / "syntax.stl").string() + ":6:", 0), 0u) << r.err;
  r = run_hjc("monitor " + q(dir / "missing.stl") + " " + q(dir / "tr.csv"), dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(r.err, (dir / "missing.stl").string() + ": error: cannot open '" + (dir / "missing.stl").string() +
                       "' for reading\n");
}

TEST(monitor_cli, UsageErrorsExitTwo) {
  auto dir = setup("usage");
  auto r = run_hjc("monitor " + q(dir / "one.stl"), dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("trace is required"), std::string::npos) << r.err;
  r = run_hjc("monitor " + q(dir / "one.stl") + " " + q(dir / "tr.csv") + " --time soon", dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "hjc monitor: error: --time: 'soon' is not a finite number\n");
  r = run_hjc("monitor " + q(dir / "one.stl") + " " + q(dir / "tr.csv") + " --bogus", dir);
  EXPECT_EQ(r.rc, 2);
}

}  // namespace
