// A nested temporal target beside an outer G: `G S & F[a,b] (A & F[c,d] B)`
// and its relatives. The value of the rest of the task at the hand-over is
// the nested formula together with what remains of the G then, not the min
// of the nested value and W (two different trajectories). These are the
// cases whose values are known in closed form on x' = u, |u| <= 1:
//  - an obstacle |x| < 1 between A (x = -2) and B (x = 2): V(-2) = -1, the
//    best is to cross (obs = -1 there); the old min rule gave +0.23;
//  - the same with a harmless arena: V(-2) = 0.25 (A's and B's peaks);
//  - a point hand-over window, and a self-contradictory spec (V <= 0);
//  - a hand-over clock whose step matters: V = 0.25 - h/2 for a clock
//    step h, from below, converging at first order (closed form below).
#include "compiler/lower/solve_plan.hpp"
#include "helpers.hpp"

#include <algorithm>
#include <cmath>

namespace hjc::test {
namespace {

const char* kLine = R"(
system line {
  state { x in [-4, 4] nodes 321 }
  control u in [-1, 1]
  dynamics { x' = u }
}
pred A     = 0.25 - abs(x + 2)
pred B     = 0.25 - abs(x - 2)
pred obs   = abs(x) - 1
pred arena = 3.5 - abs(x)
pred c     = 1.5 - abs(x)
pred q     = 0.5 - abs(x - 2.5)
)";

constexpr double kDx = 8.0 / 320;

/// V(x, 0) of `spec` on the line, linearly interpolated.
double value_at(const std::string& spec, double x, const PlanOptions& opt = {}) {
  Model m = model_of(std::string(kLine) + "spec s = " + spec + "\n");
  Plan pl = plan(m, "s", opt);
  EXPECT_TRUE(verify(pl).empty());
  EXPECT_FALSE(pl.bound) << to_text(pl);
  DriverOptions d;
  d.solver.threads = 2;
  const auto v = solve_plan(m, pl, d).answer;
  const double s = (x + 4) / kDx;
  const auto i = std::min<std::size_t>(static_cast<std::size_t>(s), v.size() - 2);
  const double f = s - static_cast<double>(i);
  return (1 - f) * v[i] + f * v[i + 1];
}

TEST(NestedUnderG, ObstacleBetweenTheTargets) {
  const double v = value_at("G[0,8] obs & F[0,4] (A & F[0,4] B)", -2);
  EXPECT_NEAR(v, -1.0, 0.05);
}

// The plan says how it is exact: its clock in a note and in JSON, every
// clocked stage in its text and its DOT label.
TEST(NestedUnderG, ThePlanNamesItsClock) {
  Model m = model_of(std::string(kLine) + "spec s = G[0,8] obs & F[0,4] (A & F[0,4] B)\n");
  PlanOptions o;
  o.clock_samples = 4;
  Plan pl = plan(m, "s", o);
  EXPECT_EQ(pl.clock_samples, 4u);
  EXPECT_EQ(to_json(pl)["clock_samples"], 4);
  ASSERT_EQ(pl.notes.size(), 1u);
  EXPECT_NE(pl.notes[0].find("cut into 4 steps of 1 s"), std::string::npos) << pl.notes[0];
  std::size_t clocked = 0;
  for (const auto& st : pl.stages)
    if (st.exactness.rfind("exact: up to the hand-over clock", 0) == 0) ++clocked;
  EXPECT_EQ(clocked, 4u) << to_text(pl);
  const std::string dot = to_dot(pl);
  std::size_t labels = 0;
  for (auto at = dot.find("exact (up to the hand-over clock)"); at != std::string::npos;
       at = dot.find("exact (up to the hand-over clock)", at + 1))
    ++labels;
  EXPECT_EQ(labels, 4u) << dot;
}

// The defect itself, kept visible: the min of separately solved values
// over-approximates (V > 0 where the value is -1).
TEST(NestedUnderG, NegativeControlTheMinOfValuesIsUnsound) {
  PlanOptions o;
  o.negative_control_nested_min = true;
  const double v = value_at("G[0,8] obs & F[0,4] (A & F[0,4] B)", -2, o);
  EXPECT_GT(v, 0.15) << "the old rule no longer over-approximates here: the control is void";
}

TEST(NestedUnderG, HarmlessArenaStaysExact) {
  // hand-over at 0 (A's peak), B's peak at t = 4; the clock's first step is exact at tau = 0
  EXPECT_NEAR(value_at("G[0,8] arena & F[0,4] (A & F[0,4] B)", -2), 0.25, 0.05);
}

TEST(NestedUnderG, PointHandOverWindow) {
  // the hand-over is at t = 2 exactly: what remains of the G is known (exact, no clock)
  Model m = model_of(std::string(kLine) + "spec s = G[0,4] obs & F[2,2] F[0,2] B\n");
  Plan pl = plan(m, "s");
  EXPECT_EQ(pl.clock_samples, 0u) << to_text(pl);
  EXPECT_NEAR(value_at("G[0,4] obs & F[2,2] F[0,2] B", -2), -1.0, 0.05);
  EXPECT_NEAR(value_at("G[0,4] obs & F[2,2] F[0,2] B", 2), 0.25, 0.05);
}

TEST(NestedUnderG, SelfContradictionIsNeverSatisfiable) {
  Model m = model_of(std::string(kLine) + "spec s = G[0,2] obs & F[0,1] F[0,1] !obs\n");
  DriverOptions d;
  d.solver.threads = 2;
  const auto v = solve_plan(m, plan(m, "s"), d).answer;
  EXPECT_LE(*std::max_element(v.begin(), v.end()), 1e-9);
}

TEST(NestedUnderG, NoGPastTheHandOverNeedsNoClock) {
  // the G is over before the hand-over window opens: the nested value alone is the rest of the task
  Model m = model_of(std::string(kLine) + "spec s = G[0,1] arena & F[2,4] (A & F[0,4] B)\n");
  Plan pl = plan(m, "s");
  EXPECT_EQ(pl.clock_samples, 0u) << to_text(pl);
  for (const auto& st : pl.stages) EXPECT_EQ(st.rule.find("carried"), std::string::npos) << to_text(pl);
}

// G of G is one G over the sum of the windows (simplify): planned exactly,
// where it was refused as "G over a temporal formula". G[0,1] G[0,2] c from
// x = 0: stay in c (|x| < 1.5) for 3 s: V = 1.5.
TEST(NestedUnderG, GOfGIsOneG) {
  EXPECT_NEAR(value_at("G[0,1] G[0,2] c", 0), 1.5, 2 * kDx);
  EXPECT_NEAR(value_at("!(F[0,1] F[0,2] !c)", 0), 1.5, 2 * kDx);
}

// G[0,2] c & F[0,2] F[0,1] q from x = 0: be inside c (|x| < 1.5) until 2,
// then reach q (x in (2, 3)) within a second of the hand-over, best at tau =
// 2: x(2) = 1.5 - m, x(3) = 2.5 - m, V = max_m min(m, 0.5 - m) = 0.25. With
// a clock step h, a hand-over in [2 - h, 2] carries c over h more, so V_h =
// (0.5 - h) / 2 = 0.25 - h / 2: from below, first order in h.
TEST(NestedUnderG, TheClockConvergesFromBelow) {
  const std::string spec = "G[0,2] c & F[0,2] F[0,1] q";
  double prev = -1;
  for (std::size_t k : {4u, 16u, 64u}) {
    PlanOptions o;
    o.clock_samples = k;
    const double h = 2.0 / static_cast<double>(k);
    const double v = value_at(spec, 0, o);
    fmt::print("  clock samples {:3}: h = {:.4f}, V(0) = {:.4f}, closed form {:.4f}\n", k, h, v, 0.25 - h / 2);
    EXPECT_NEAR(v, 0.25 - h / 2, 2 * kDx) << "k = " << k;
    EXPECT_LE(v, 0.25 + 2 * kDx) << "k = " << k;
    EXPECT_GE(v, prev - 1e-9) << "a finer clock carries less: V cannot drop";
    prev = v;
  }
}

}  // namespace
}  // namespace hjc::test
