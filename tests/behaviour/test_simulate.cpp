// The plan-following controller and the closed loop (behaviour/controller.hpp,
// simulate.hpp): the paper's Counter-Example 1 and Example 1 as the issue
// states them, hand-overs at slice ends, nested targets and commitments, and
// the integrator against exact solutions.
#include "behaviour/monitor.hpp"
#include "behaviour/simulate.hpp"
#include "compiler/solve.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

using hjc::DisturbancePolicy;
using hjc::PlanController;
using hjc::SimulationOptions;

struct Compiled {
  hjc::Model model;
  hjc::Solution sol;
};

Compiled compile_file(const std::string& path, const std::string& spec, double T, int snapshots,
                      hjc::SolveOptions opts = {}, hjc::PlanOptions popts = {}) {
  auto model = hjc::build_model(hjc::parse_file(path).take());
  opts.threads = 2;
  opts.output_every = T / snapshots;  // the time history the controller reads
  auto sol = hjc::solve(model, hjc::plan(model, spec, popts), opts);
  return {std::move(model), std::move(sol)};
}


std::string spec_path(const std::string& f) { return std::string(HJC_SOURCE_DIR) + "/specs/" + f; }

double run(const Compiled& c, const std::string& spec, std::vector<double> x0, const std::string& disturbance,
           hjc::Simulation* out = nullptr) {
  PlanController ctl(c.sol);
  SimulationOptions o;
  o.disturbance = DisturbancePolicy::parse(disturbance);
  auto sim = hjc::simulate(ctl, x0, o);
  double r = hjc::robustness(c.model, spec, sim.trace);
  if (out) *out = std::move(sim);
  return r;
}

// Counter-Example 1: from x = -2, V_GRA = 1; the closed loop satisfies `gra`
// under every disturbance with robustness >= 0.9, and the worst case makes
// `reach` fail (V = -1 there).
TEST(Simulate, CounterExampleOneSatisfiesTheGraTaskUnderEveryDisturbance) {
  auto c = compile_file(spec_path("line.stl"), "gra", 4, 40);
  for (const char* d : {"worst", "zero", "random:1", "random:2", "random:3"})
    EXPECT_GE(run(c, "gra", {-2.0}, d), 0.9) << d;
  auto reach = compile_file(spec_path("line.stl"), "reach", 4, 40);
  EXPECT_LT(run(reach, "reach", {-2.0}, "worst"), 0.0);
}

// Example 1 (the drone): from (3, 3) the worst case cannot stop it; from
// (0, 0), a symmetry line of the problem, V = -0.39 and the worst case makes
// it fail (the look-ahead of worst_disturbance takes a side of the ridge).
TEST(Simulate, DroneWorstCaseAgreesWithTheSignOfV) {
  auto c = compile_file(spec_path("drone.stl"), "comm_or_land", 10, 40);
  hjc::Simulation sim;
  const double good = run(c, "comm_or_land", {3.0, 3.0}, "worst", &sim);
  EXPECT_GT(good, 0.0);
  EXPECT_GT(sim.value_at_start, 0.0);
  const double bad = run(c, "comm_or_land", {0.0, 0.0}, "worst", &sim);
  EXPECT_LT(bad, 0.0);
  EXPECT_LT(sim.value_at_start, 0.0);
  // The worst case realises about what V promised (a cell of error).
  EXPECT_NEAR(bad, sim.value_at_start, 0.1);
}

// The trace: one row per step, inputs held over the step; for x' = u + d the
// RK4 step is exact, so consecutive states differ by h (u + d).
TEST(Simulate, TraceColumnsAndHeldInputsIntegrateExactly) {
  auto c = compile_file(spec_path("line.stl"), "gra", 4, 40);
  hjc::Simulation sim;
  run(c, "gra", {-2.0}, "random:7", &sim);
  const auto& tr = sim.trace;
  ASSERT_EQ(tr.columns(), (std::vector<std::string>{"t", "x", "u[0]", "d[0]", "V", "stage"}));
  EXPECT_DOUBLE_EQ(tr.time().front(), 0.0);
  EXPECT_DOUBLE_EQ(tr.time().back(), 4.0);
  const auto &t = tr.time(), &x = tr.column("x"), &u = tr.column("u[0]"), &d = tr.column("d[0]");
  double max_step = 0;
  for (std::size_t i = 0; i + 1 < tr.samples(); ++i) {
    const double h = t[i + 1] - t[i];
    max_step = std::max(max_step, h);
    EXPECT_NEAR(x[i + 1] - x[i], h * (u[i] + d[i]), 1e-12);
    EXPECT_GE(u[i], 0.0);
    EXPECT_LE(u[i], 1.0);
    EXPECT_GE(d[i], -1.0);
    EXPECT_LE(d[i], 1.0);
  }
  // No longer than the CFL step: cfl / (alpha / dx) = 0.75 * 0.01 / 2.
  EXPECT_LE(max_step, 0.75 * 0.01 / 2.0 + 1e-15);
  EXPECT_DOUBLE_EQ(sim.dt, 0.75 * 0.01 / 2.0);
}

TEST(Simulate, RandomDisturbancesAreReproducibleBySeed) {
  auto c = compile_file(spec_path("drone.stl"), "comm_or_land", 10, 20);
  hjc::Simulation a, b, other;
  run(c, "comm_or_land", {3.0, 3.0}, "random:5", &a);
  run(c, "comm_or_land", {3.0, 3.0}, "random:5", &b);
  run(c, "comm_or_land", {3.0, 3.0}, "random:6", &other);
  EXPECT_EQ(a.trace.column("d[0]"), b.trace.column("d[0]"));
  EXPECT_NE(a.trace.column("d[0]"), other.trace.column("d[0]"));
  // Uniform on the box [-1.1, 2] x [-1.1, 2]: inside it, and its mean near 0.45.
  double mean = 0;
  for (double v : a.trace.column("d[1]")) {
    EXPECT_GE(v, -1.1);
    EXPECT_LE(v, 2.0);
    mean += v;
  }
  mean /= static_cast<double>(a.trace.samples());
  EXPECT_NEAR(mean, 0.45, 0.15);  // 401 draws of sd 0.9: 3 standard errors
}

TEST(Simulate, DisturbanceFromAFileIsHeldAndChecked) {
  auto c = compile_file(spec_path("line.stl"), "gra", 4, 40);
  auto dir = std::filesystem::temp_directory_path() / "hjc_sim_test";
  std::filesystem::create_directories(dir);
  const auto f = (dir / "d.csv").string();
  {
    std::ofstream out(f);
    out << "t,d[0]\n0,1\n1,-1\n";
  }
  hjc::Simulation sim;
  run(c, "gra", {-2.0}, f, &sim);
  const auto &t = sim.trace.time(), &d = sim.trace.column("d[0]");
  for (std::size_t i = 0; i < sim.trace.samples(); ++i) EXPECT_EQ(d[i], t[i] < 1.0 - 1e-12 ? 1.0 : -1.0) << t[i];
  {
    std::ofstream out(f);
    out << "t,d[0]\n0,1.5\n";
  }
  try {
    run(c, "gra", {-2.0}, f);
    FAIL();
  } catch (const hjc::TraceError& e) {
    EXPECT_EQ(std::string(e.what()), f + ": at t = 0: d[0] = 1.5 is outside [-1, 1]");
  }
  {
    std::ofstream out(f);
    out << "t,w\n0,1\n";
  }
  try {
    run(c, "gra", {-2.0}, f);
    FAIL();
  } catch (const hjc::TraceError& e) {
    EXPECT_EQ(std::string(e.what()), f + ": no column 'd[0]' (the disturbance has 1 components, d[0] ... d[0])");
  }
  std::filesystem::remove_all(dir);
}

// A plan split at jump times (Algorithm 1): the loop follows stage 5 on
// [0, 2), stage 4 from t = 2, ..., exactly where the plan hands over, until
// the target is reached.
TEST(Simulate, PatientHandsOverAtEverySliceEnd) {
  hjc::SolveOptions o;
  o.nodes = 13;
  auto c = compile_file(spec_path("patient.stl"), "dosing", 10, 50, o);
  hjc::Simulation sim;
  const double r = run(c, "dosing", {0.0, 0.0, 0.0, 0.0}, "worst", &sim);
  const auto &t = sim.trace.time(), &stage = sim.trace.column("stage");
  ASSERT_GT(sim.value_at_start, 0.0);
  EXPECT_GT(r, 0.0);
  bool reached = false;
  for (const auto& e : sim.events) reached = reached || e.text.find("its task is done") != std::string::npos;
  ASSERT_TRUE(reached);
  double reach_time = 0;
  for (const auto& e : sim.events)
    if (e.text.find("its task is done") != std::string::npos) reach_time = e.t;
  ASSERT_GT(reach_time, 2.0) << "the start must need a hand-over for this test";
  for (std::size_t i = 0; i < sim.trace.samples(); ++i) {
    if (t[i] >= reach_time) break;
    const double expected = 5.0 - std::floor(t[i] / 2.0 + 1e-9);
    EXPECT_EQ(stage[i], expected) << "t = " << t[i];
  }
  int handovers = 0;
  for (const auto& e : sim.events) handovers += e.text.find("goes on with") != std::string::npos;
  EXPECT_EQ(handovers, static_cast<int>(std::floor(reach_time / 2.0)));
}

// The planner's rule specs (tests/compiler/specs): a 1-D line with targets p
// near x = 1 and r near x = -1, constraints c (|x| < 1.5) and g (|x| < 0.3).
std::string rule_specs(const std::string& file) {
  return std::string(HJC_SOURCE_DIR) + "/tests/compiler/specs/" + file;
}

// A nested target: reaching V1 >= V2 hands over to the inner until's stage,
// whose clock starts at the hand-over.
TEST(Simulate, NestedTargetHandsOverToTheInnerStage) {
  auto c = compile_file(rule_specs("rules.stl"), "nested", 1.5, 30);
  hjc::Simulation sim;
  const double r = run(c, "nested", {-0.5}, "worst", &sim);
  ASSERT_GT(sim.value_at_start, 0.0);
  EXPECT_GT(r, 0.0);
  ASSERT_FALSE(sim.events.empty());
  EXPECT_NE(sim.events.front().text.find("hands over to stage 1"), std::string::npos) << sim.events.front().text;
  const auto &t = sim.trace.time(), &stage = sim.trace.column("stage");
  for (std::size_t i = 0; i < sim.trace.samples(); ++i)
    if (t[i] > sim.events.front().t + 1e-12 && t[i] < sim.events.front().t + 0.5) {
      EXPECT_EQ(stage[i], 1.0) << t[i];
    }
}

// Reach-always-avoid: the reach stage hands over to W (the G part) when it
// reaches p, and the trace keeps c on the whole [0, 2.5].
TEST(Simulate, ReachAlwaysAvoidHandsOverToTheAvoidStage) {
  auto c = compile_file(rule_specs("rules.stl"), "raa", 2.5, 50);
  hjc::Simulation sim;
  const double r = run(c, "raa", {0.0}, "worst", &sim);
  ASSERT_GT(sim.value_at_start, 0.0);
  EXPECT_GT(r, 0.0);
  bool to_w = false;
  for (const auto& e : sim.events) to_w = to_w || e.text.find("hands over to stage 2") != std::string::npos;
  EXPECT_TRUE(to_w);
}

// A conjunction of reach tasks (docs/memory.md): the loop starts in the
// memory state {} and switches to {p} or {r} when it achieves one, then is
// done when it achieves the other; the trace satisfies the spec with about
// the robustness V promised (V(0) = 1/6 exactly, the worst disturbance).
TEST(Simulate, MemorySwitchesWhenATaskIsAchieved) {
  auto c = compile_file(rule_specs("memory.stl"), "k2", 4, 80);
  hjc::Simulation sim;
  const double r = run(c, "k2", {0.0}, "worst", &sim);
  ASSERT_GT(sim.value_at_start, 0.0);
  EXPECT_GT(r, 0.0);
  EXPECT_GT(r, sim.value_at_start - 0.1);
  std::vector<std::string> switches;
  for (const auto& e : sim.events)
    if (e.text.find("memory ") != std::string::npos) switches.push_back(e.text);
  ASSERT_EQ(switches.size(), 2u) << (switches.empty() ? std::string() : switches[0]);
  EXPECT_TRUE(switches[0].find("memory {} -> {p}") != std::string::npos ||
              switches[0].find("memory {} -> {r}") != std::string::npos)
      << switches[0];
  EXPECT_NE(switches[1].find("-> done"), std::string::npos) << switches[1];
}

// With a G part the finished memory state is W: the loop switches to it and
// keeps c to the end.
TEST(Simulate, MemoryWithAGPartEndsOnW) {
  auto c = compile_file(rule_specs("memory.stl"), "until_g", 4, 80);
  hjc::Simulation sim;
  const double r = run(c, "until_g", {0.0}, "worst", &sim);
  ASSERT_GT(sim.value_at_start, 0.0);
  EXPECT_GT(r, 0.0);
  bool to_w = false;
  for (const auto& e : sim.events) to_w = to_w || e.text.find("-> {p, r}") != std::string::npos;
  EXPECT_TRUE(to_w);
}

// A max of separately solved values (--bound under): the controller commits
// to the larger at the start, and says so.
TEST(Simulate, CommitsToTheLargerBranchOfAMax) {
  hjc::PlanOptions po;
  po.bound_under = true;
  auto c = compile_file(rule_specs("bound.stl"), "different_constraints", 2, 40, {}, po);
  PlanController ctl(c.sol);
  std::string choice;
  auto mode = ctl.start({0.2}, &choice);
  ASSERT_EQ(mode.tasks.size(), 1u);
  const double v1 = c.sol.stage_value(0, {0.2}, 0), v2 = c.sol.stage_value(1, {0.2}, 0);
  EXPECT_EQ(mode.tasks[0].stage, v1 >= v2 ? 0u : 1u);
  EXPECT_NE(choice.find("commits to V" + std::to_string(mode.tasks[0].stage + 1)), std::string::npos) << choice;
  EXPECT_GT(run(c, "different_constraints", {0.2}, "worst"), 0.0);
}

// Solution::value between snapshots is the linear blend of the two.
TEST(Simulate, ValuesBetweenSnapshotsAreInterpolatedInTime) {
  auto c = compile_file(spec_path("drone.stl"), "comm_or_land", 10, 4);  // snapshots every 2.5 s
  const std::vector<double> x{1.3, -2.1};
  const double a = c.sol.value(x, 2.5), b = c.sol.value(x, 5.0);
  EXPECT_NEAR(c.sol.value(x, 3.0), 0.8 * a + 0.2 * b, 1e-14);
  EXPECT_THROW((void)c.sol.value(x, 11.0), std::invalid_argument);
}

TEST(Simulate, BadStartsAreRefusedByName) {
  auto c = compile_file(spec_path("line.stl"), "gra", 4, 4);
  PlanController ctl(c.sol);
  try {
    hjc::simulate(ctl, {7.0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "the start x = 7 is outside the grid's [-6, 6]");
  }
  EXPECT_THROW(DisturbancePolicy::parse("random:x"), std::invalid_argument);
  EXPECT_THROW(DisturbancePolicy::parse("gusty"), std::invalid_argument);
  EXPECT_EQ(DisturbancePolicy::parse("random:42").seed, 42u);
}

}  // namespace

namespace {

// Outside the grid's box V is extended below the edge's value by the
// distance: the gradient there points back in, with a slope that dominates.
TEST(Simulate, ValueOutsideTheBoxFallsWithTheDistance) {
  auto c = compile_file(spec_path("line.stl"), "gra", 4, 4);
  PlanController ctl(c.sol);
  const hjc::ControlTask task{0, 0.0};
  const double edge = c.sol.stage_value(0, {6.0}, 0.0);
  const double slope = 1.0 + std::abs(c.sol.stage_gradient(0, {6.0}, 0.0)[0]);
  EXPECT_DOUBLE_EQ(ctl.task_value(task, {6.0}, 0.0), edge);
  EXPECT_NEAR(ctl.task_value(task, {6.5}, 0.0), edge - 0.5 * slope, 1e-12);
  EXPECT_NEAR(ctl.task_gradient(task, {6.5}, 0.0)[0], -slope, 1e-12);
  const double west = 1.0 + std::abs(c.sol.stage_gradient(0, {-6.0}, 0.0)[0]);
  EXPECT_NEAR(ctl.task_gradient(task, {-6.5}, 0.0)[0], west, 1e-12);
  // Inside, the stage's own gradient.
  EXPECT_EQ(ctl.task_gradient(task, {1.0}, 0.0)[0], c.sol.stage_gradient(0, {1.0}, 0.0)[0]);
}

}  // namespace

#include "behaviour/certify.hpp"

namespace {

// Certification of a plan with stages (the dosing spec, split at four jump
// times): every certified state's closed loop goes through the hand-overs,
// and the sign of V holds on the traces. The same answer on 1 and 2 threads.
TEST(Certify, DosingAcrossItsStages) {
  hjc::SolveOptions o;
  o.nodes = 13;
  auto c = compile_file(spec_path("patient.stl"), "dosing", 10, 40, o);
  PlanController ctl(c.sol);
  hjc::CertifyOptions co;
  co.samples = 60;
  co.margin = 0.1;
  co.random_disturbances = 1;
  co.threads = 2;
  auto rob = [&](const hjc::Trace& tr) { return hjc::robustness(c.model, "dosing", tr); };
  const hjc::Certificate a = hjc::certify(ctl, rob, co);
  EXPECT_EQ(a.samples, 60u);
  EXPECT_EQ(a.traces, 120u);
  ASSERT_GT(a.positive, 10u);
  ASSERT_GT(a.negative, 10u);
  EXPECT_GE(static_cast<double>(a.satisfied), 0.95 * static_cast<double>(a.positive));
  EXPECT_GE(static_cast<double>(a.falsified), 0.95 * static_cast<double>(a.negative));
  co.threads = 1;
  const hjc::Certificate b = hjc::certify(ctl, rob, co);
  EXPECT_EQ(a.satisfied, b.satisfied);
  EXPECT_EQ(a.falsified, b.falsified);
  ASSERT_EQ(a.counterexamples.size(), b.counterexamples.size());
  for (std::size_t i = 0; i < a.counterexamples.size(); ++i)
    EXPECT_EQ(a.counterexamples[i].state, b.counterexamples[i].state);
}

}  // namespace
