// Recurrence through a clock, end to end: `G[0,inf) F[0,T] p` ("visit p at
// least every T") planned on the clock c, solved backward to convergence,
// stored on the clock's nodes, and followed by the controller. References
// are exact values of 1-D games, each stated at its test; the first
// window's value alone (F[0,T] p, what a solver that ignored the reset
// would give) is the negative control.
#include "hjc/hjc.hpp"
#include "model_text.hpp"
#include "compiler/lower/preflight.hpp"
#include "compiler/settings.hpp"
#include "run.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace {

// x' = u + d, |u| <= 1, |d| <= 0.5: the controller beats the disturbance by
// 0.5, so it holds any x and moves at 0.5 against the worst disturbance.
constexpr const char* kLine = R"(
system line {
  state { x in [-4, 4] nodes 161 }
  control u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = u + d }
}
pred p = 1 - abs(x)
pred inside = 3 - abs(x)
spec visit = G[0, inf) F[0, 2] p
spec visit_inside = G[0, inf) inside & G[0, inf) F[0, 2] p
spec first = F[0, 2] p
solve { converge 1e-4 }
)";
constexpr double kLineDx = 0.05;

// A ring of circumference 4 (x periodic in [-2, 2)), driven forward at
// x' = u + d, u in [1, 2.5], |d| <= 0.5: at most speed 2 against the
// disturbance, never standing still. p = 0.5 - |x| peaks at 0.
constexpr const char* kRing = R"(
system ring {
  state { x in [-2, 2] nodes 200 periodic }
  control u in [1, 2.5]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = u + d }
}
pred p = 0.5 - abs(x)
spec lap = G[0, inf) F[0, 1.75] p
spec short = G[0, inf) F[0, 1] p
spec first = F[0, 1.75] p
spec laps = G[0, 7] F[0, 1.75] p
spec one_visit = G[0, 0.5] F[0, 1.75] p
solve { converge 1e-3 }
)";
constexpr double kRingDx = 0.02;

hjc::Model model_of(const std::string& text) { return hjc::test::model_of(text, "rec.stl"); }

hjc::Solution compile(const std::string& text, const std::string& spec, std::size_t clock_steps) {
  const auto model = model_of(text);
  hjc::PlanOptions po;
  po.clock_samples = clock_steps;
  hjc::SolveOptions opts;
  opts.threads = 2;
  return hjc::solve(model, hjc::plan(model, spec, po), opts);
}

hjc::Diagnostic refusal(const std::string& text, const std::string& spec) {
  return hjc::test::refusal(text, spec, "rec.stl");
}

double node(const hjc::rt::Axis& a, std::size_t i) { return a.lo + static_cast<double>(i) * a.spacing(); }

}  // namespace

// G[0,inf) F[0,2] (1 - |x|) on the line: the controller goes to 0 at speed
// 0.5 and stays there, visiting with p = 1 ever after. Only the first window
// binds: a visit within 2 s reaches |y| = |x| - 1 at best, so V = min(1, 1 -
// |x| + 1) = min(1, 2 - |x|). The kinks at |x| = 1 cost about a cell.
TEST(Recurrence, AControllerThatCanHoldBindsOnlyTheFirstWindow) {
  const auto sol = compile(kLine, "visit", 32);
  const auto& axis = sol.axes()[0];
  for (std::size_t i = 0; i < axis.nodes; ++i) {
    const double x = node(axis, i);
    if (std::abs(x) > 3.5) continue;  // the edges' extrapolation
    EXPECT_NEAR(sol.value({x}), std::min(1.0, 2.0 - std::abs(x)), kLineDx) << "x = " << x;
  }
  // the stage on the clock's nodes, how it converged
  const auto& st = sol.data().stages.at(0);
  EXPECT_EQ(st.t0, 0.0);
  EXPECT_EQ(st.t1, 2.0);
  ASSERT_EQ(st.snapshots.size(), 33u);
  EXPECT_DOUBLE_EQ(st.snapshots[1].time, 2.0 / 32);
  ASSERT_TRUE(st.converged);
  EXPECT_LE(st.converged->residual, 1e-4);
  // V(x, c) falls with the clock
  // (the stage's times are the clock): at c = 2 only a visit now is left,
  // min(p, V(x, 0)); at c = 1 one second less to reach |y| = |x| - 0.5
  EXPECT_NEAR(sol.stage_value(0, {2.5}, 2.0), std::min(1 - 2.5, 2.0 - 2.5), kLineDx);
  EXPECT_NEAR(sol.stage_value(0, {2.5}, 1.0), std::min(1.0, 1.0 - 2.5 + 0.5), kLineDx);
}

// A G[0,inf) constraint is every period's q: min(3 - |x|, ...) holds along.
TEST(Recurrence, AnAlwaysBesideItIsTheConstraintOfEveryPeriod) {
  const auto plan = hjc::plan(model_of(kLine), "visit_inside");
  ASSERT_EQ(plan.stages.size(), 1u);
  EXPECT_TRUE(plan.stages[0].recur);
  EXPECT_EQ(hjc::to_string(plan.stages[0].constraint), "inside");
  const auto sol = compile(kLine, "visit_inside", 32);
  for (double x : {-2.5, -1.0, 0.0, 0.5, 2.0})
    EXPECT_NEAR(sol.value({x}), std::min({1.0, 2.0 - std::abs(x), 3.0 - std::abs(x)}), kLineDx) << "x = " << x;
}

// On the ring the controller cannot stop: after leaving {p >= l} = {|x| <=
// 0.5 - l} at x = 0.5 - l it must come back round to -(0.5 - l), a distance
// 4 - (1 - 2 l), at speed 2 at most: within T when l <= T - 1.5. Every
// state reaches the arc in time, so V = min(0.5, T - 1.5) everywhere:
// 0.25 for T = 1.75, and -0.5 for T = 1 (too short to come back). The value
// is set by min(p, V(., 0))'s kink carried a whole lap each period: the
// grid's error is first order, 0.10, 0.05 and 0.021 at 100, 200 and 400
// nodes (128 clock steps per 200 nodes), 2.5 cells here; the clock step
// (1.75 / 128, at speed 2) adds at most 0.03 from below.
TEST(Recurrence, OnARingTheGapBackToTheTargetSetsTheValue) {
  const auto lap = compile(kRing, "lap", 128);
  const auto shrt = compile(kRing, "short", 128);
  const auto first = compile(kRing, "first", 128);
  const auto& axis = lap.axes()[0];
  double first_max = -1e9;
  for (std::size_t i = 0; i < axis.nodes; ++i) {
    const double x = node(axis, i);
    EXPECT_NEAR(lap.value({x}), 0.25, 3 * kRingDx) << "x = " << x;
    EXPECT_LE(lap.value({x}), 0.25 + 1e-9) << "from below: x = " << x;
    EXPECT_NEAR(shrt.value({x}), -0.5, 3 * kRingDx) << "x = " << x;
    EXPECT_LT(shrt.value({x}), 0.0) << "x = " << x;
    first_max = std::max(first_max, first.value({x}));
  }
  // the negative control: the first window alone reaches p = 0.5
  EXPECT_GT(first_max, 0.45);
}

// The finite G[0,H] F[0,T] p: the same clock, solved over exactly H + T
// from where nothing is owed. Over H = 7 (four laps) every lap's gap binds
// as forever: V = 0.25 (the same 3 cells). Over H = 0.5 one visit in [0.5,
// 1.75] covers every window, so from x = -1.25 (0 at speed 1 by 1.25) V =
// 0.5: no recurrence value is that high.
TEST(Recurrence, AFiniteWindowIsSolvedOverItsHorizon) {
  const auto laps = compile(kRing, "laps", 128);
  const auto once = compile(kRing, "one_visit", 128);
  const auto& axis = laps.axes()[0];
  for (std::size_t i = 0; i < axis.nodes; ++i) {
    const double x = node(axis, i);
    EXPECT_NEAR(laps.value({x}), 0.25, 3 * kRingDx) << "x = " << x;
  }
  EXPECT_NEAR(once.value({-1.25}), 0.5, 3 * kRingDx);
  const auto& st = laps.data().stages.at(0);
  EXPECT_FALSE(st.converged);  // no convergence: a fixed horizon
  EXPECT_EQ(st.t1, 1.75);
}

// A problem that does not converge within converge_max_time stops with the
// time and the residual, and no solution.
TEST(Recurrence, NotConvergingInTimeIsAnErrorWithTheResidual) {
  std::string text = kRing;
  text.replace(text.find("converge 1e-3"), 13, "converge 1e-9 converge_max_time 4");
  try {
    (void)compile(text, "lap", 32);
    FAIL() << "solved";
  } catch (const hjc::SolveFailure& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the recurrence's value at clock 0 has not converged within"), std::string::npos) << m;
    EXPECT_NE(m.find("above the tolerance 1e-09"), std::string::npos) << m;
    EXPECT_NE(m.find("stage 1"), std::string::npos) << m;
  }
}

// The controller follows the clock: each visit restarts it, and the closed
// loop from x = 1.5 (V = 0.5) reaches 0 and stays, from x = 2.5 (V = -0.5)
// likewise but too late for the first window.
TEST(Recurrence, TheControllerRestartsTheClockAtEachVisit) {
  const auto sol = compile(kLine, "visit", 32);
  hjc::PlanController controller(sol, 8.0);
  EXPECT_EQ(hjc::PlanController(sol).horizon(), sol.data().stages[0].converged->time);
  const auto sim = hjc::simulate(controller, {1.5});
  const auto& t = sim.trace.column("t");
  const auto& x = sim.trace.column("x");
  EXPECT_NEAR(t.back(), 8.0, 1e-9);
  EXPECT_NEAR(x.back(), 0.0, kLineDx);
  // the clock never runs past T = 2: p >= 0.5 again within every 2 s
  double last_visit = 0.0, longest = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (1 - std::abs(x[i]) >= 0.5 - kLineDx) {
      longest = std::max(longest, t[i] - last_visit);
      last_visit = t[i];
    }
  EXPECT_LE(longest, 2.0 + 1e-9);
  EXPECT_FALSE(sim.events.empty());
  EXPECT_NE(sim.events[0].text.find("the clock restarts"), std::string::npos) << sim.events[0].text;
}

// A clock step too short for a solve (T = 1e-6 over 16 steps: the first
// window alone is 10^7 blocks) is refused before solving, at the interval,
// not left to run; the same spec with T = 2 is not.
TEST(Recurrence, AClockStepTooShortIsRefusedBeforeSolving) {
  std::string text = kLine;
  text += "spec tiny = G[0, inf) F[0, 0.000001] p\n";
  const auto model = model_of(text);
  for (const char* spec : {"tiny", "visit"}) {
    const auto plan = hjc::plan(model, spec);
    const auto refused = hjc::step_refusal(model, plan, hjc::resolve_settings(model, spec, {}));
    if (std::string(spec) == "visit") {
      EXPECT_FALSE(refused) << refused->message;
      continue;
    }
    ASSERT_TRUE(refused);
    EXPECT_NE(refused->message.find("the recurrence's clock steps of 6.25e-08 s (T = 1e-06 over --clock-samples 16) "
                                    "need at least"),
              std::string::npos)
        << refused->message;
    EXPECT_NE(refused->message.find("more than the 1e+07 a solve may take"), std::string::npos) << refused->message;
    EXPECT_EQ(refused->span.line, 14u);  // the spec's line
  }
}

// The compile summary says where a recurrence's snapshots are: at its
// clock's nodes (9 here, and V(., 0)), whatever --every asks (it named the
// ignored rule before).
TEST(Recurrence, TheSummarySaysTheSnapshotsAreAtTheClocksNodes) {
  const auto dir = hjc::test::scratch_dir("recurrence_summary");
  const std::string out = (dir / "p.h5").string();
  const auto r = hjc::test::run_hjc(
      "compile '" + hjc::test::spec_path("patrol_forever.stl") + "' --nodes 21 --clock-samples 8 --every 0.25 -o '" +
          out + "'",
      dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("on 9 clock nodes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("10 value arrays (snapshots at the clock's nodes)"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("every 0.25"), std::string::npos) << r.err;
}

// What the clock rule does not take, each with its reason.
TEST(Recurrence, ShapesOutsideTheClockRuleAreRefusedWithTheReason) {
  std::string text = kLine;
  text += "spec finite = G[0, 5] F[0.5, 2] p\n";
  text += "spec finite_beside = G[0, 5] inside & G[0, 5] F[0, 2] p\n";
  text += "spec late = G[1, inf) F[0, 2] p\n";
  text += "spec window = G[0, inf) F[1, 2] p\n";
  text += "spec beside = G[0, 3] inside & G[0, inf) F[0, 2] p\n";
  text += "spec two = G[0, inf) F[0, 2] p & G[0, inf) F[0, 3] inside\n";
  const auto finite = refusal(text, "finite");
  EXPECT_NE(finite.message.find("it needs a clock"), std::string::npos) << finite.message;
  EXPECT_NE(refusal(text, "finite_beside").message.find("over a finite window G[0,H] only state formulas"),
            std::string::npos);
  EXPECT_NE(refusal(text, "late").message.find("starts at 1 > 0"), std::string::npos);
  EXPECT_NE(refusal(text, "window").message.find("F[0,T] S with S a state formula"), std::string::npos);
  const auto beside = refusal(text, "beside");
  EXPECT_NE(beside.message.find("beside a recurrence only state formulas and G[0,inf) S"), std::string::npos)
      << beside.message;
  EXPECT_NE(refusal(text, "two").message.find("need a clock each"), std::string::npos);
  // time dependence: refused at the t, as every unbounded window
  std::string timed = kLine;
  timed.replace(timed.find("pred p = 1 - abs(x)"), 19, "pred p = 1 - abs(x) + t");
  const auto d = refusal(timed, "visit");
  EXPECT_NE(d.message.find("a predicate depends on t here"), std::string::npos) << d.message;
}
