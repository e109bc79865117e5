// Unbounded windows [a, inf), end to end: parse, plan (stages marked to
// converge), solve to convergence, file, eval and simulate. References are
// exact values of 1-D games (stated at each test), and a truncated window
// as the negative control.
#include "hjc/hjc.hpp"
#include "model_text.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

namespace {

// x' = u + d, |u| <= 1, |d| <= 0.5: the controller beats the disturbance by
// 0.5, so it can hold any x and reach any point.
constexpr const char* kLine = R"(
system line {
  state { x in [-3, 3] nodes 121 }
  control u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = u + d }
}
pred inside = 1 - abs(x)
pred pad = 0.2 - abs(x - 2)
spec hold = G[0, inf) inside
spec reach = F[0, inf) pad
spec reach_short = F[0, 1] pad
spec later = F[2, inf) pad
spec grows = F[0, inf) x
spec stay_until = inside U[1, inf) pad
)";
constexpr double kDx = 0.05;

hjc::Model model_of(const std::string& text) { return hjc::test::model_of(text, "line.stl"); }

hjc::Solution compile(const std::string& text, const std::string& spec, hjc::SolveOptions opts = {}) {
  const auto model = model_of(text);
  opts.threads = 2;
  return hjc::solve(model, hjc::plan(model, spec), opts);
}

/// The diagnostic `plan` throws for `spec` of `text`.
hjc::Diagnostic refusal(const std::string& text, const std::string& spec) {
  return hjc::test::refusal(text, spec, "line.stl");
}

}  // namespace

// G[0,inf) (1 - |x|): the controller holds any x, so V = 1 - |x| exactly;
// the kink at 0 costs about one cell.
TEST(Unbounded, AlwaysForeverIsTheHeldValue) {
  const auto sol = compile(kLine, "hold");
  const auto& axis = sol.axes()[0];
  for (std::size_t i = 0; i < axis.nodes; ++i) {
    const double x = axis.lo + static_cast<double>(i) * axis.spacing();
    if (std::abs(x) > 2.5) continue;  // the edges' extrapolation
    EXPECT_NEAR(sol.value({x}), 1 - std::abs(x), kDx) << "x = " << x;
  }
  const auto& st = sol.data().stages.at(0);
  ASSERT_TRUE(st.converged);
  EXPECT_EQ(st.t1, hjc::rt::kInf);
  EXPECT_LE(st.converged->residual, st.converged->tolerance);
  EXPECT_EQ(st.converged->tolerance, 1e-4);
  EXPECT_EQ(st.converged->window, 1.0);
  EXPECT_LE(st.converged->time, 100.0);
}

// F[0,inf) (0.2 - |x - 2|) from x = -1: the controller gets to x = 2 (in
// at most 6 s against the worst disturbance) and V = 0.2. The same window
// cut at 1 s cannot get there: V(-1) = 0.2 - (3 - 0.5) = -2.3 (the
// negative control: a solver that stopped early would be caught).
TEST(Unbounded, EventuallyForeverReachesAFarTarget) {
  const auto sol = compile(kLine, "reach");
  EXPECT_NEAR(sol.value({-1.0}), 0.2, 1e-3);
  EXPECT_NEAR(sol.value({2.5}), 0.2, 1e-3);
  const auto cut = compile(kLine, "reach_short");
  EXPECT_NEAR(cut.value({-1.0}), -2.3, kDx);
  // the value is time-invariant: V(., t) = V(., 0) at every later t
  EXPECT_EQ(sol.value({-1.0}, 7.5), sol.value({-1.0}, 0.0));
}

// F[2,inf): a stage on [2, inf) converging, then [0, 2] without a target;
// the answer is the same as F[0,inf) (the target is reachable from
// everywhere, so waiting 2 s first changes nothing).
TEST(Unbounded, EventuallyFromALaterStart) {
  const auto model = model_of(kLine);
  const auto p = hjc::plan(model, "later");
  ASSERT_EQ(p.stages.size(), 2u);
  EXPECT_TRUE(p.stages[0].converge);
  EXPECT_EQ(p.stages[0].t0, 2.0);
  EXPECT_FALSE(p.stages[1].converge);
  EXPECT_NE(hjc::to_text(p).find("t in [2, inf) (solved to convergence)"), std::string::npos) << hjc::to_text(p);
  const auto sol = hjc::solve(model, p, hjc::SolveOptions{.threads = 2});
  EXPECT_NEAR(sol.value({-1.0}), 0.2, 1e-3);
}

// inside U[1,inf) pad: the pad (|x - 2| < 0.2) lies outside `inside`
// (|x| < 1), so no path stays inside until it reaches the pad: V < 0
// everywhere (the sign is the exact answer here).
TEST(Unbounded, UntilForeverWithDisjointSetsIsViolated) {
  const auto sol = compile(kLine, "stay_until");
  EXPECT_LT(sol.value({0.0}), 0.0);
  EXPECT_LT(sol.value({0.9}), 0.0);
}

// F[0,inf) x grows without bound (the grid's edge lets the reachable x
// grow with the time left): the solve stops at the longest time allowed,
// with the time and the residual, and writes no file.
TEST(Unbounded, ANonConvergingValueIsRefusedAndWritesNothing) {
  const auto dir = std::filesystem::temp_directory_path() / "hjc_unbounded_test";
  std::filesystem::create_directories(dir);
  const auto out = (dir / "grows.h5").string();
  std::filesystem::remove(out);
  hjc::SolveOptions o;
  o.converge_max_time = 5;
  o.output_file = out;
  try {
    (void)compile(kLine, "grows", o);
    FAIL() << "a value that keeps growing converged";
  } catch (const hjc::SolveFailure& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("has not converged within 5"), std::string::npos) << m;
    EXPECT_NE(m.find("stage 1 (t in [0, inf)"), std::string::npos) << m;
    EXPECT_NE(m.find("above the tolerance 0.0001"), std::string::npos) << m;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

// A tolerance from the spec's solve block reaches the solver and the file.
TEST(Unbounded, TheSolveBlockSetsTheCriterion) {
  std::string text = kLine;
  text += "solve hold { converge 1e-3 converge_window 0.5 converge_max_time 40 }\n";
  const auto sol = compile(text, "hold");
  const auto& c = sol.data().stages.at(0).converged;
  ASSERT_TRUE(c);
  EXPECT_EQ(c->tolerance, 1e-3);
  EXPECT_EQ(c->window, 0.5);
  // a bad value is refused where it is written
  std::string bad = kLine;
  bad += "solve { converge 0 }\n";
  try {
    (void)model_of(bad);
    FAIL() << "converge 0 was accepted";
  } catch (const hjc::DiagnosticError& e) {
    const auto& d = e.diagnostics().at(0);
    EXPECT_NE(d.message.find("'converge' takes a number > 0"), std::string::npos) << d.message;
    EXPECT_EQ(d.span.line, 16u);
  }
}

// The file holds the stage as [t0, inf) with how it converged; a loaded
// file evaluates at any t >= 0 and simulates for the duration asked.
TEST(Unbounded, TheFileRoundTripsAndSimulates) {
  const auto dir = std::filesystem::temp_directory_path() / "hjc_unbounded_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "reach.h5").string();
  compile(kLine, "reach").save(path);
  const auto sol = hjc::Solution::load(path);
  const auto& st = sol.data().stages.at(0);
  ASSERT_TRUE(st.converged);
  EXPECT_EQ(st.t1, hjc::rt::kInf);
  EXPECT_NEAR(sol.value({-1.0}, 30.0), 0.2, 1e-3);
  // the residual at each node, float32 in the file: its largest is the reported one
  ASSERT_EQ(st.residual.size(), sol.axes()[0].nodes);
  EXPECT_NEAR(*std::max_element(st.residual.begin(), st.residual.end()), st.converged->largest_change,
              1e-6 * st.converged->largest_change + 1e-12);
  // without a duration: as long as the stage took to converge
  hjc::PlanController unbounded(sol);
  EXPECT_EQ(unbounded.horizon(), st.converged->time);
  hjc::PlanController controller(sol, 8.0);
  const auto sim = hjc::simulate(controller, {-1.0});
  const auto& t = sim.trace.column("t");
  const auto& x = sim.trace.column("x");
  EXPECT_NEAR(t.back(), 8.0, 1e-9);
  // the worst disturbance slows it to 0.5: at x = 2 by t = 6, and held there
  EXPECT_NEAR(x.back(), 2.0, 0.2 + kDx);
}

// An unbounded window needs a time-invariant problem: refused at the t.
TEST(Unbounded, TimeDependenceIsRefusedWhereItIsWritten) {
  std::string text = kLine;
  text.replace(text.find("x' = u + d"), 10, "x' = u + d + 0.1 * sin(t)");
  const auto d = refusal(text, "hold");
  EXPECT_NE(d.message.find("the dynamics depend on t here"), std::string::npos) << d.message;
  EXPECT_EQ(d.span.line, 6u);
  EXPECT_EQ(d.span.column, 37u);
  ASSERT_FALSE(d.notes.empty());
  EXPECT_EQ(d.notes[0].span.line, 10u);  // the window of `hold`
  std::string pred = kLine;
  pred += "spec clocked = G[0, inf) (t - abs(x))\n";
  const auto dp = refusal(pred, "clocked");
  EXPECT_NE(dp.message.find("a predicate depends on t here"), std::string::npos) << dp.message;
  EXPECT_EQ(dp.span.line, 16u);
  EXPECT_EQ(dp.span.column, 27u);
  // the bounded window of the same spec is fine
  std::string bounded = kLine;
  bounded += "spec clocked = G[0, 3] (t - abs(x))\n";
  EXPECT_NO_THROW((void)hjc::plan(model_of(bounded), "clocked"));
}

// Air3D forever (specs/air3d_forever.stl) against the same spec with the
// window cut at 20 s, long past the 3 s in which the zero set settles: the
// two agree in sign at every node and, near the zero set (|V| < 1), within
// the criterion's tolerance per window times a few windows.
TEST(Unbounded, Air3DForeverMatchesALongBoundedHorizon) {
  const std::string path = std::string(HJC_SOURCE_DIR) + "/specs/air3d_forever.stl";
  const auto forever_model = hjc::build_model(hjc::parse_file(path).take());
  const auto forever = hjc::solve(forever_model, hjc::plan(forever_model, "avoid"), hjc::SolveOptions{.threads = 2});
  const auto& c = forever.data().stages.at(0).converged;
  ASSERT_TRUE(c);
  EXPECT_LE(c->residual, 1e-3);
  EXPECT_LE(c->zero_set_time, c->time);
  std::printf("air3d forever: converged after %g s, zero set after %g s, residual %g in the band, %g anywhere\n",
              c->time, c->zero_set_time, c->residual, c->largest_change);
  std::string text = forever_model.source->text();
  text.replace(text.find("G[0, inf) far"), 13, "G[0, 20] far");
  const auto bounded = compile(text, "avoid");
  const auto& a = forever.data().answer.values;
  const auto& b = bounded.data().answer.values;
  ASSERT_EQ(a.size(), b.size());
  std::size_t signs = 0;
  double near = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    signs += (a[i] > 0) != (b[i] > 0);
    if (std::abs(b[i]) < 1) near = std::max(near, std::abs(a[i] - b[i]));
  }
  EXPECT_EQ(signs, 0u);
  EXPECT_LT(near, 5e-3);
}

// A nested target beside an unbounded G: what remains of G[0,inf) at the
// hand-over is G[0,inf), carried into the nested target. On the line
// (speed 0.5 against the worst disturbance), `G[0,inf) (1.1 - |x|) &
// F[0,6] (a & F[0,5] b)` with a = 0.25 - |x + 1|, b = 0.25 - |x - 1|: from
// x = 0 the controller visits a where a = safe (x = -0.925: 0.175), then b
// likewise (x = 0.925, 4 s later), then goes back towards 0 and holds
// (safe up to 1.1 forever). V(0) = 0.175; a kink of min(a, safe) costs
// about a cell. The min of separately solved values would claim 0.25 (b at
// its peak x = 1, where the G forever still asks 1.1 - 1 = 0.1 after).
TEST(Unbounded, ANestedTargetBesideAnUnboundedGCarriesItIn) {
  std::string text = kLine;
  text += "pred safe = 1.1 - abs(x)\npred a = 0.25 - abs(x + 1)\npred b = 0.25 - abs(x - 1)\n";
  text += "spec tour = G[0, inf) safe & F[0, 6] (a & F[0, 5] b)\n";
  const auto plan = hjc::plan(model_of(text), "tour");
  EXPECT_EQ(plan.clock_samples, 0u);  // no hand-over clock: the remainder is G[0,inf) for every hand-over
  bool nested_converges = false;
  for (const auto& st : plan.stages) nested_converges = nested_converges || (st.solve_once && st.converge);
  EXPECT_TRUE(nested_converges);
  const auto sol = compile(text, "tour");
  EXPECT_NEAR(sol.value({0.0}), 0.175, kDx);
  EXPECT_LT(sol.value({0.0}), 0.25 - kDx);
}
