// The memory construction end to end (docs/memory.md): `hjc plan` shows the
// memory states, the .h5 file labels every memory state's V, `hjc eval`
// gives V_{} by default and any memory state with --memory, and the limits
// refuse with their figures.
#include "run.hpp"

#include "hjc/hjc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

using namespace hjc::test;

namespace {

// The 1-D visit-both check of tests/compiler/test_memory.cpp: V(0) = 1/6;
// with a achieved only b remains, 2 - 0.3 + e <= 5.6 for e = 0.3: V_{a}(0) = 0.3.
const char* kSpec = R"(system line {
  state { x in [-4, 4] nodes 161 }
  control     u in [-1, 1]
  disturbance d in [-0.2, 0.2]
  dynamics { x' = u + d }
}
pred a = 0.3 - abs(x - 2)
pred b = 0.3 - abs(x + 2)
spec both = F[0,7] a & F[0,7] b
)";

fs::path write_spec(const fs::path& dir) {
  const fs::path p = dir / "both.stl";
  std::ofstream(p) << kSpec;
  return p;
}

TEST(CliMemory, PlanCompileEvalAndLabels) {
  auto dir = scratch_dir("memory_cli");
  const fs::path spec = write_spec(dir), out = dir / "both.h5";
  auto r = run_hjc("plan '" + spec.string() + "'", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("memory of 2 reach tasks"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("memory  m = {a} achieved"), std::string::npos) << r.out;
  r = run_hjc("plan '" + spec.string() + "' --format dot", dir);
  EXPECT_NE(r.out.find("m = {b}"), std::string::npos) << r.out;
  r = run_hjc("compile '" + spec.string() + "' -o '" + out.string() + "' --threads 2 --every 0.5", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  auto vf = hjc::rt::read_value_file(out.string());
  std::vector<std::string> labels;
  for (const auto& st : vf.stages) labels.push_back(st.memory);
  EXPECT_EQ(labels, (std::vector<std::string>{"{a}", "{b}", "{}"}));
  EXPECT_NEAR(eval_json(out, "x=0", dir)["value"].get<double>(), 1.0 / 6, 0.03);
  auto ja = eval_json(out, "x=0", dir, "--memory a");
  EXPECT_NEAR(ja["value"].get<double>(), 0.3, 0.03);
  EXPECT_EQ(ja["memory"], "{a}");
  EXPECT_NEAR(eval_json(out, "x=0", dir, "--memory b")["value"].get<double>(), 0.3, 0.03);
  EXPECT_NEAR(eval_json(out, "x=0", dir, "--memory ''")["value"].get<double>(), 1.0 / 6, 0.03);
  // V_{a} at t = 5: from x = 0 the robot needs 1.7 + e <= 0.8 * 2: V = -0.1
  EXPECT_NEAR(eval_json(out, "x=0", dir, "--memory a --time 5")["value"].get<double>(), -0.1, 0.03);
  r = run_hjc("eval '" + out.string() + "' --at x=0 --memory b,a", dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("with {a, b} achieved"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("V = inf"), std::string::npos) << r.out;
  r = run_hjc("eval '" + out.string() + "' --at x=0 --memory c", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("'c' is not a task of the memory; its tasks are a, b"), std::string::npos) << r.err;
}

TEST(CliMemory, LimitsRefuseWithTheirFigures) {
  auto dir = scratch_dir("memory_cli_limits");
  const fs::path spec = write_spec(dir);
  auto r = run_hjc("plan '" + spec.string() + "' --max-memory-tasks 1", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("2^2 = 4 value functions, more than the limit of 1 tasks"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--max-memory-tasks 2"), std::string::npos) << r.err;
  r = run_hjc("compile '" + spec.string() + "' -o '" + (dir / "x.h5").string() + "' --max-memory 4K", dir);
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("a memory of 2 tasks: 2^2 = 4 value functions, up to 3 of them in one lockstep group"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.h5"));
}

}  // namespace

// A memory of more tasks than the default limit, compiled with the limit
// raised: simulate (and anything else that re-plans the file) takes the
// limit from the stored memory, not from the default of 4.
TEST(CliMemory, AFileWithARaisedLimitReplans) {
  auto dir = scratch_dir("memory_cli_five");
  const fs::path spec = dir / "five.stl", out = dir / "five.h5";
  std::ofstream(spec) << R"(system line {
  state { x in [-4, 4] nodes 41 }
  control u in [-1, 1]
  dynamics { x' = u }
}
pred a = 0.5 - abs(x + 2)
pred b = 0.5 - abs(x + 1)
pred c = 0.5 - abs(x)
pred d = 0.5 - abs(x - 1)
pred e = 0.5 - abs(x - 2)
spec five = F[0,6] a & F[0,6] b & F[0,6] c & F[0,6] d & F[0,6] e
)";
  auto r = run_hjc("compile '" + spec.string() + "' --max-memory-tasks 5 -q -o '" + out.string() + "'", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  auto s = run_hjc("simulate '" + out.string() + "' --from x=0", dir);
  EXPECT_EQ(s.rc, 0) << s.err;
  EXPECT_NE(s.out.find(": satisfied"), std::string::npos) << s.out;
}
