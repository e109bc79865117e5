// The GRA stage solver against the paper: Counter-Example 1, Observation 1
// (special-case data = direct solves of the canonical tasks), Corollary 1
// (dynamic programming across a split), lockstep groups, determinism across
// thread counts, and the errors it reports.

#include "bench/problems.hpp"
#include "reference.hpp"
#include "runtime/solve_error.hpp"
#include "runtime/stage_solver.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <numbers>

using namespace hjc::bench;
using namespace hjc::test;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

namespace {

// ---- Counter-Example 1: x' = u + d, u in [0,1], d in [-1,1], T = 4 ----------

struct Line1D {
  Grid grid{{Axis{"x", -6, 6, 1201, false}}};
  std::shared_ptr<Dynamics> dyn;
  Line1D() {
    dyn = std::make_shared<Dynamics>(Dynamics::zeros(1, 1, 1));
    dyn->g(0, 0) = Source::constant(1.0);
    dyn->dcoef(0, 0) = Source::constant(1.0);
    dyn->U.factors = {SetFactor::box(0, {0.0}, {1.0})};
    dyn->Dset.factors = {SetFactor::box(0, {-1.0}, {1.0})};
  }
  double at(const std::vector<double>& v, double x) const {
    return v[static_cast<std::size_t>(std::lround((x + 6) / grid.spacing(0)))];
  }
};

TEST(CounterExample1, GraBeatsItsParts) {
  Line1D P;
  const auto target = Source::field(sample(P.grid, [](auto x) { return 1 - std::fabs(x[0]); }));
  const auto terminal = Source::field(sample(P.grid, [](auto x) { return 1 - x[0]; }));
  Stage gra{"gra", 0, 4, P.dyn, target, Source::constant(kInf), terminal, {}};
  Stage reach{"reach", 0, 4, P.dyn, target, Source::constant(kInf), Source::constant(-kInf), {}};
  Stage term{"terminal", 0, 4, P.dyn, Source::constant(-kInf), Source::constant(kInf), terminal, {}};
  const double vg = P.at(solve_stage(P.grid, gra).stages[0].value_t0, -2);
  const double vr = P.at(solve_stage(P.grid, reach).stages[0].value_t0, -2);
  const double vt = P.at(solve_stage(P.grid, term).stages[0].value_t0, -2);
  std::printf("[ CE1 ] V_GRA(-2,0) = %.5f  V_reach = %.5f  V_terminal = %.5f\n", vg, vr, vt);
  EXPECT_NEAR(vg, 1.0, 0.02);
  EXPECT_NEAR(vr, -1.0, 0.02);
  EXPECT_NEAR(vt, -1.0, 0.02);
}

// ---- Observation 1 -----------------------------------------------------------

ReferenceProblem reference_problem() {
  ReferenceProblem P;
  P.f0x = [](double, double y) { return -0.5 * y; };
  P.f0y = [](double x, double) { return 0.5 * x; };
  P.r = [](double x, double y, double) { return 0.3 - std::hypot(x - 0.4, y); };
  P.q = [](double x, double y, double t) {
    return std::hypot(x + 0.2 - 0.3 * std::cos(t), y - 0.3 * std::sin(t)) - 0.25;
  };
  P.l = [](double x, double y) { return 0.5 - std::hypot(x + 0.5, y + 0.3); };
  return P;
}

Stage gra_stage(const Grid& g, const ReferenceProblem& P, Task task) {
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(2, 2, 2));
  dyn->f0[0] = Source::field(sample(g, [&](auto x) { return P.f0x(x[0], x[1]); }));
  dyn->f0[1] = Source::field(sample(g, [&](auto x) { return P.f0y(x[0], x[1]); }));
  dyn->g(0, 0) = dyn->g(1, 1) = Source::constant(1.0);
  dyn->dcoef(0, 0) = dyn->dcoef(1, 1) = Source::constant(1.0);
  dyn->U.factors = {SetFactor::ball(0, {0.0, 0.0}, P.a)};
  dyn->Dset.factors = {SetFactor::box(0, {-P.b, -P.b}, {P.b, P.b})};
  Stage st;
  st.t0 = P.t0;
  st.t1 = P.t1;
  st.dynamics = dyn;
  const auto r = Source::field(sample(g, [&](auto x) { return P.r(x[0], x[1], 0.0); }));
  const auto rl = Source::field(sample(g, [&](auto x) { return P.r(x[0], x[1], 0.0) - 1.0; }));  // l <= r
  const auto q = Source::time_field([&g, P](double t, std::span<double> out) {
    std::vector<double> x(2);
    for (std::size_t i = 0; i < g.size(); ++i) {
      g.point(i, x);
      out[i] = P.q(x[0], x[1], t);
    }
  });
  const auto l = Source::field(sample(g, [&](auto x) { return P.l(x[0], x[1]); }));
  switch (task) {
    case Task::terminal: st.terminal = l; break;                                    // r = -inf, q = +inf
    case Task::reach: st.target = r; st.terminal = rl; break;                       // q = +inf, l <= r(T)
    case Task::avoid: st.constraint = q; st.terminal = Source::constant(kInf); break;  // r = -inf, l >= q(T)
    case Task::constrained_terminal: st.constraint = q; st.terminal = l; break;     // r = -inf
    case Task::reach_avoid: st.target = r; st.constraint = q; st.terminal = Source::constant(-kInf); break;
  }
  return st;
}

class Observation1 : public ::testing::TestWithParam<Task> {};

TEST_P(Observation1, SpecialCaseDataReproducesTheDirectSolve) {
  const ReferenceProblem P = reference_problem();
  const Grid g = square_grid(P.n, 1.0);
  const Stage st = gra_stage(g, P, GetParam());
  const auto got = solve_stage(g, st).stages[0].value_t0;
  const auto want = reference_solve(P, GetParam());
  double scale = 0;
  for (double w : want) scale = std::max(scale, std::fabs(w));
  const double diff = max_abs_diff(got, want);
  std::printf("[ Obs1 ] task %d: max |GRA - direct| = %.3e (values up to %.2f)\n", static_cast<int>(GetParam()), diff,
              scale);
  EXPECT_LT(diff, 1e-12 * scale);
}

std::string task_name(const ::testing::TestParamInfo<Task>& info) {
  static const char* const names[] = {"terminal", "reach", "avoid", "constrained_terminal", "reach_avoid"};
  return names[static_cast<int>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(Tasks, Observation1,
                         ::testing::Values(Task::terminal, Task::reach, Task::avoid, Task::constrained_terminal,
                                           Task::reach_avoid),
                         task_name);

// ---- Corollary 1 -------------------------------------------------------------

TEST(Corollary1, SplittingAtAStepBoundaryChangesNothing) {
  const ReferenceProblem P = reference_problem();
  const Grid g = square_grid(41, 1.0);
  Stage full = gra_stage(g, P, Task::reach_avoid);
  full.terminal = Source::field(sample(g, [&](auto x) { return P.l(x[0], x[1]); }));  // a real GRA: r, q and l
  full.t0 = 0.0;
  full.t1 = 0.8;
  const double S = 0.3;
  full.output_times = {S};
  const GroupResult whole = solve_stage(g, full);
  ASSERT_EQ(whole.stages[0].outputs.size(), 1u);

  Stage late = full;
  late.t0 = S;
  late.output_times = {};
  const GroupResult a = solve_stage(g, late);
  Stage early = full;
  early.t1 = S;
  early.output_times = {};
  early.terminal = Source::field(a.stages[0].value_t0);
  early.terminal_bounds = a.stages[0].step_bounds;  // as lowering hands a stage's value over
  const GroupResult b = solve_stage(g, early);

  const double d_mid = max_abs_diff(a.stages[0].value_t0, whole.stages[0].outputs[0].values);
  const double d0 = max_abs_diff(b.stages[0].value_t0, whole.stages[0].value_t0);
  std::printf("[ Cor1 ] |V(S) split - whole| = %.3e, |V(0) split - whole| = %.3e, steps %zu = %zu + %zu\n", d_mid, d0,
              whole.steps, a.steps, b.steps);
  EXPECT_LE(d_mid, 1e-13);
  EXPECT_LE(d0, 1e-13);
  EXPECT_EQ(whole.steps, a.steps + b.steps);
}

TEST(Corollary1, EdgeGhostsAreMadeOnlyForAStageThatIsReadAsATerminal) {
  // they are what a downstream stage extends l with; a stage nobody reads
  // that way skips them (3 doubles per end-face node) and solves the same
  const ReferenceProblem P = reference_problem();
  const Grid g = square_grid(41, 1.0);
  Stage st = gra_stage(g, P, Task::reach_avoid);
  st.t0 = 0.0;
  st.t1 = 0.3;
  const GroupResult kept = solve_stage(g, st);
  ASSERT_TRUE(kept.stages[0].edge_ghosts);
  ASSERT_EQ(kept.stages[0].edge_ghosts->lo.size(), 2u);  // stored: its tubes change, its ceilings are not lazy
  EXPECT_EQ(kept.stages[0].edge_ghosts->lo[0][2].size(), 41u);
  st.keep_edge_ghosts = false;
  const GroupResult skipped = solve_stage(g, st);
  EXPECT_FALSE(skipped.stages[0].edge_ghosts);
  EXPECT_EQ(skipped.stages[0].value_t0, kept.stages[0].value_t0);
}

TEST(Corollary1, TracedGhostsSolveTheDownstreamStageAsStoredOnesDo) {
  // A stage with fixed tubes and a constant terminal hands its value on with
  // traced ghosts (edge_bounds.hpp); the stage that reads that value as its
  // terminal recomputes the ceilings of the blocks' axis from them. V is the
  // same bit for bit as with the stored ghosts of the same value, with fewer
  // bytes of edge bounds.
  const ReferenceProblem P = reference_problem();
  const Grid g = square_grid(41, 1.0);
  Stage late = gra_stage(g, P, Task::reach);
  late.terminal = Source::constant(-kInf);
  late.constraint = Source::field(sample(g, [&](auto x) { return P.q(x[0], x[1], 0.0); }));
  late.t0 = 0.3;
  late.t1 = 0.6;
  late.output_times = {};
  const GroupResult a = solve_stage(g, late);
  ASSERT_TRUE(a.stages[0].edge_ghosts);
  ASSERT_TRUE(a.stages[0].edge_ghosts->traced());
  Stage early = late;
  early.t0 = 0.0;
  early.t1 = 0.3;
  early.terminal = Source::field(a.stages[0].value_t0);
  early.terminal_bounds = a.stages[0].step_bounds;
  early.terminal_ghosts = a.stages[0].edge_ghosts;
  const GroupResult traced = solve_stage(g, early);
  early.terminal_ghosts = std::make_shared<const EdgeGhosts>(stored_ghosts(g, *a.stages[0].edge_ghosts));
  const GroupResult stored = solve_stage(g, early);
  const auto& vt = traced.stages[0].value_t0;
  const auto& vs = stored.stages[0].value_t0;
  ASSERT_EQ(vt.size(), vs.size());
  EXPECT_EQ(std::memcmp(vt.data(), vs.data(), vt.size() * sizeof(double)), 0);
  EXPECT_LT(traced.memory.edges, stored.memory.edges);
  // and the value at t = 0.3 hands over as it did: the split solves as the whole
  Stage whole = late;
  whole.t0 = 0.0;
  whole.output_times = {0.3};  // its steps land on the split too
  const GroupResult w = solve_stage(g, whole);
  EXPECT_LE(max_abs_diff(vt, w.stages[0].value_t0), 1e-13);
}

// ---- lockstep groups -------------------------------------------------------

// Stage 1 reaches stage 0's value tube: r1(x, s) = V0(x, s). For a reach
// stage 0, V1 = V0 exactly (DPP), step by step and bit for bit.
TEST(Lockstep, TubeReadsTheOtherStageAtTheSameTime) {
  const Grid g = square_grid(41, 2.0);
  Stage s0;
  s0.name = "inner";
  s0.t0 = 0;
  s0.t1 = 0.5;
  s0.dynamics = single_integrator(2, 1.0, 0.3);
  s0.target = Source::field(sample(g, [](auto x) { return 0.5 - std::hypot(x[0], x[1]); }));
  Stage s1 = s0;
  s1.name = "outer";
  s1.target = Source::stage_value(0);
  s1.output_times = {0.25};
  s0.output_times = {0.1};
  std::vector<Stage> group{s0, s1};
  const GroupResult res = solve_group(g, group);
  ASSERT_EQ(res.stages.size(), 2u);
  EXPECT_EQ(res.stages[0].value_t0, res.stages[1].value_t0);
  ASSERT_EQ(res.stages[0].outputs.size(), 1u);
  ASSERT_EQ(res.stages[1].outputs.size(), 1u);
  EXPECT_EQ(res.stages[0].outputs[0].t, 0.1);
  EXPECT_EQ(res.stages[1].outputs[0].t, 0.25);
  // the group's time grid lands on both output times
  const GroupResult alone = solve_stage(g, s0);
  EXPECT_GE(res.steps, alone.steps);
}

// Composite tubes: r1 = max(V0, r0) with V0 a reach value of target r0, so
// r1 = V0 (V0 >= r0) and V1 = V0 again, bit for bit; and r2 = min(S2, V0) as
// the reach-always-avoid rule needs it, which can only lower the value.
TEST(Lockstep, MinMaxOfAStageValueAndAField) {
  const Grid g = square_grid(41, 2.0);
  Stage s0;
  s0.t0 = 0;
  s0.t1 = 0.5;
  s0.dynamics = single_integrator(2, 1.0, 0.3);
  s0.target = Source::field(sample(g, [](auto x) { return 0.5 - std::hypot(x[0], x[1]); }));
  Stage s1 = s0;
  s1.target = Source::max_of({Source::stage_value(0), s0.target});
  Stage s2 = s0;
  const auto s2field = Source::field(sample(g, [](auto x) { return 0.2 - 0.3 * x[0]; }));
  s2.target = Source::min_of({s2field, Source::stage_value(0)});
  Stage s3 = s0;  // the same min(S2, V0) through a callback that reads stage 0
  const auto s2v = *s2field.data;
  s3.target = Source::stage_field({0}, [s2v](double, std::span<const std::span<const double>> v, std::span<double> out) {
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::min(s2v[i], v[0][i]);
  });
  std::vector<Stage> group{s0, s1, s2, s3};
  const GroupResult res = solve_group(g, group);
  EXPECT_EQ(res.stages[0].value_t0, res.stages[1].value_t0);
  EXPECT_EQ(res.stages[2].value_t0, res.stages[3].value_t0);
  const auto& v0 = res.stages[0].value_t0;
  const auto& v2 = res.stages[2].value_t0;
  // (up to the non-monotone wiggle of WENO5: the scheme is not monotone)
  double above = 0;
  for (std::size_t i = 0; i < v0.size(); ++i) above = std::max(above, v2[i] - v0[i]);
  std::printf("[ lockstep ] max(V_min - V0) = %.3e, max |V_min - V0| = %.3e\n", above, max_abs_diff(v0, v2));
  EXPECT_LE(above, 1e-3);
  EXPECT_GT(max_abs_diff(v0, v2), 0.1);
}

TEST(Sources, MinMaxFoldConstantsAndTerminalsMayBeComposite) {
  EXPECT_EQ(Source::min_of({Source::constant(1.0), Source::constant(2.0)}).value, 1.0);
  EXPECT_TRUE(Source::max_of({Source::constant(1.0), Source::constant(-3.0)}).is_constant());
  const auto f = Source::field(std::vector<double>{1.0, 2.0});
  const auto m = Source::min_of({f, Source::constant(kInf)});  // +inf is neutral under min
  EXPECT_EQ(m.kind, Source::Kind::field);
  EXPECT_EQ(Source::max_of({f, Source::constant(0.5)}).kind, Source::Kind::max_of);

  const Grid g = square_grid(21, 1.0);
  const auto l1 = sample(g, [](auto x) { return 0.3 - std::hypot(x[0], x[1]); });
  const auto l2 = sample(g, [](auto x) { return 0.2 - std::hypot(x[0] - 0.4, x[1]); });
  std::vector<double> lmax(l1.size());
  for (std::size_t i = 0; i < l1.size(); ++i) lmax[i] = std::max(l1[i], l2[i]);
  Stage a;
  a.t0 = 0;
  a.t1 = 0.3;
  a.dynamics = single_integrator(2, 1.0, 0.2);
  a.terminal = Source::max_of({Source::field(l1), Source::field(l2)});
  Stage b = a;
  b.terminal = Source::field(lmax);
  EXPECT_EQ(solve_stage(g, a).stages[0].value_t0, solve_stage(g, b).stages[0].value_t0);
}

TEST(Lockstep, ATubeMayOnlyReadAnEarlierStage) {
  const Grid g = square_grid(11, 1.0);
  Stage s0;
  s0.t0 = 0;
  s0.t1 = 0.1;
  s0.dynamics = single_integrator(2, 1.0, 0.0);
  s0.terminal = Source::constant(0.0);
  s0.target = Source::stage_value(0);
  std::vector<Stage> group{s0};
  try {
    solve_group(g, group);
    FAIL() << "expected a SolveError";
  } catch (const SolveError& e) {
    EXPECT_EQ(e.stage(), 0u);
    EXPECT_NE(std::string(e.what()).find("earlier stage"), std::string::npos) << e.what();
  }
}

// ---- determinism -------------------------------------------------------------

// air3d_grid, air3d_stage: bench/problems.hpp

TEST(Determinism, OneAndTwoThreadsAreBitwiseEqual) {
  const Grid g = air3d_grid(21, 16, 12);
  const Stage st = air3d_stage(g, 0.5);
  for (Dissipation dis : {Dissipation::global_lf, Dissipation::local_lf}) {
    SolverSettings s1, s2, s3;
    s1.dissipation = s2.dissipation = s3.dissipation = dis;
    s2.threads = 2;
    s3.threads = 3;
    const auto a = solve_stage(g, st, s1).stages[0].value_t0;
    const auto b = solve_stage(g, st, s2).stages[0].value_t0;
    const auto c = solve_stage(g, st, s3).stages[0].value_t0;
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(a.data(), c.data(), a.size() * sizeof(double)));
  }
}

TEST(Air3D, AvoidSetShapeIsPlausible) {
  // The capture set grows backward in time: V(., 0) <= V(., T) = q, and the
  // node straight ahead of a head-on pursuer (x = 6, y = 0, psi = pi) is
  // captured, one far behind (x = 20) is safe.
  const Grid g = air3d_grid(27, 21, 16);
  const Stage st = air3d_stage(g, 1.0);
  const auto v = solve_stage(g, st).stages[0].value_t0;
  const auto q = *st.constraint.data;
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_LE(v[i], q[i] + 1e-12);
  const std::size_t ix_near = 12, ix_far = 26, iy = 10, ipsi = 8;  // x = 6, 20; y = 0; psi = pi
  EXPECT_LT(v[g.flat({ix_near, iy, ipsi})], 0.0);
  EXPECT_GT(v[g.flat({ix_far, iy, ipsi})], 0.0);
}

// ---- block layouts ----------------------------------------------------------

// The solver cuts slabs into contiguous blocks (all axes after m in one block,
// padded copies along the inner axes). The same 4-D problem on two axis
// orders that give different block plans (m = 1 for 11x21x21x11, m = 0 for
// 21x11x11x21) must give the same values, node for node, to rounding.
TEST(Layout, AxisPermutationGivesThePermutedValue) {
  const Axis ax[4] = {Axis{"a", -1, 1, 11, false}, Axis{"b", -2, 2, 21, false}, Axis{"c", 0, 3, 21, false},
                      Axis{"d", 0, 2 * std::numbers::pi, 11, true}};
  const int perm[4] = {1, 0, 3, 2};  // axis k of B is axis perm[k] of A
  const double lo[4] = {-1.0, -0.5, -0.2, -1.0}, hi[4] = {1.0, 0.7, 0.4, 0.5};
  auto make = [&](bool permuted) {
    std::vector<Axis> axes;
    for (int k = 0; k < 4; ++k) axes.push_back(ax[permuted ? perm[k] : k]);
    Grid g(axes);
    // the A-coordinates of a node of this grid
    auto A = [permuted, perm](std::span<const double> x) {
      std::array<double, 4> a{};
      for (int k = 0; k < 4; ++k) a[static_cast<std::size_t>(permuted ? perm[k] : k)] = x[static_cast<std::size_t>(k)];
      return a;
    };
    auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(4, 4, 4));
    std::vector<double> ulo, uhi;
    for (int k = 0; k < 4; ++k) {
      const int a = permuted ? perm[k] : k;
      dyn->f0[static_cast<std::size_t>(k)] = Source::field(sample(g, [&](auto x) {
        const auto y = A(x);
        return 0.3 * std::sin(y[0] + 2 * y[1] + static_cast<double>(a)) + 0.2 * std::cos(y[3] - y[2]);
      }));
      dyn->g(static_cast<std::size_t>(k), static_cast<std::size_t>(k)) = Source::constant(1.0);
      dyn->dcoef(static_cast<std::size_t>(k), static_cast<std::size_t>(k)) = Source::constant(1.0);
      ulo.push_back(lo[a]);
      uhi.push_back(hi[a]);
    }
    dyn->U.factors = {SetFactor::box(0, ulo, uhi)};
    dyn->Dset.factors = {SetFactor::ball(0, {0.0, 0.0, 0.0, 0.0}, 0.3)};
    Stage st;
    st.t0 = 0;
    st.t1 = 0.3;
    st.dynamics = dyn;
    st.terminal = Source::field(sample(g, [&](auto x) {
      const auto y = A(x);
      return std::sin(2 * y[0]) * std::cos(y[1]) + 0.3 * y[2] + 0.2 * std::sin(y[3]);
    }));
    st.target = Source::field(sample(g, [&](auto x) {
      const auto y = A(x);
      return 0.4 - std::hypot(y[0] - 0.2, y[1] + 0.5, y[2] - 1.5);
    }));
    return std::make_pair(g, st);
  };
  const auto [ga, sa] = make(false);
  const auto [gb, sb] = make(true);
  SolverSettings set;
  set.dissipation = Dissipation::local_lf;
  const auto va = solve_stage(ga, sa, set).stages[0].value_t0;
  const auto vb = solve_stage(gb, sb, set).stages[0].value_t0;
  double diff = 0;
  for (std::size_t i = 0; i < ga.size(); ++i) {
    const MultiIndex ia = ga.multi(i);
    MultiIndex ib{};
    for (int k = 0; k < 4; ++k) ib[static_cast<std::size_t>(k)] = ia[static_cast<std::size_t>(perm[k])];
    diff = std::max(diff, std::fabs(va[i] - vb[gb.flat(ib)]));
  }
  std::printf("[ layout ] max |V_A - V_B o perm| = %.3e\n", diff);
  EXPECT_LT(diff, 1e-12);
}

// ---- time-dependent sources, infinite tube entries ---------------------------

// x' = cos(t) (a time field), terminal-only: V(x, 0) = l(x + sin T). The
// coefficient is evaluated at every Runge-Kutta stage time, so the time
// discretization stays third order, and the CFL bound is taken over the
// whole step (here |f| grows from cos(1.5) = 0.07 to 1 as t decreases: a
// bound from the step's start alone would allow steps 14 times too long).
TEST(TimeDependence, DriftCallbackIsEvaluatedPerRungeKuttaStage) {
  const Grid g({Axis{"theta", 0, 2 * std::numbers::pi, 128, true}});
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(1, 0, 0));
  std::size_t calls = 0;
  dyn->f0[0] = Source::time_field([&calls](double t, std::span<double> out) {
    ++calls;
    for (double& x : out) x = std::cos(t);
  });
  Stage st;
  st.t0 = 0;
  st.t1 = 1.5;
  st.dynamics = dyn;
  st.terminal = Source::field(sample(g, [](auto x) { return std::sin(x[0]); }));
  const GroupResult res = solve_stage(g, st);
  const auto want = sample(g, [](auto x) { return std::sin(x[0] + std::sin(1.5)); });
  const double err = max_abs_diff(res.stages[0].value_t0, want);
  std::printf("[ time ] %zu steps, %zu callback calls, Linf %.3e\n", res.steps, calls, err);
  EXPECT_LT(err, 5e-5);
  // per step: the CFL bound at t, t - dt/2, t - dt, and the three RK stages
  EXPECT_LE(calls, 6 * res.steps + 1);
  EXPECT_GE(calls, 3 * res.steps);
}

// Tubes may hold +-inf at some nodes (a target only inside a region): no NaN,
// and the value equals the solve with a very negative finite stand-in.
TEST(InfiniteTubes, InfiniteEntriesStayClean) {
  const Grid g = square_grid(41, 2.0);
  auto r_with = [&](double outside) {
    return Source::field(sample(g, [outside](auto x) {
      const double d = 0.5 - std::hypot(x[0], x[1]);
      return d > -0.5 ? d : outside;
    }));
  };
  Stage st;
  st.t0 = 0;
  st.t1 = 0.5;
  st.dynamics = single_integrator(2, 1.0, 0.2);
  st.terminal = Source::field(sample(g, [](auto x) { return -1.0 - 0.1 * x[0]; }));
  st.target = r_with(-kInf);
  st.constraint = Source::field(sample(g, [](auto x) { return x[1] > 1.5 ? kInf : 3.0 - x[1]; }));
  const auto a = solve_stage(g, st).stages[0].value_t0;
  st.target = r_with(-1e300);
  const auto b = solve_stage(g, st).stages[0].value_t0;
  for (double v : a) ASSERT_TRUE(std::isfinite(v));
  EXPECT_EQ(a, b);
}

// ---- dimensions ----------------------------------------------------------------

// 1-D to 6-D: a reach problem under x' = u + d runs, the value only grows
// backward in time (reach), and 1 and 2 threads agree bit for bit.
TEST(Dimensions, OneToSixRunAndAreDeterministic) {
  const std::size_t nodes[] = {0, 41, 21, 13, 9, 7, 5};
  for (std::size_t n = 1; n <= 6; ++n) {
    std::vector<Axis> axes;
    for (std::size_t k = 0; k < n; ++k)
      axes.push_back(Axis{std::string(1, static_cast<char>('a' + k)), -1, 1, nodes[n] + (k == n - 1 ? 1 : 0), k == 1});
    const Grid g(axes);
    Stage st;
    st.t0 = 0;
    st.t1 = 0.2;
    st.dynamics = single_integrator(n, 1.0, 0.2);
    st.target = Source::field(sample(g, [](auto x) {
      double r = 0;
      for (double c : x) r += c * c;
      return 0.5 - std::sqrt(r);
    }));
    SolverSettings s1, s2;
    s2.threads = 2;
    const auto a = solve_stage(g, st, s1);
    const auto b = solve_stage(g, st, s2);
    const auto& v = a.stages[0].value_t0;
    const auto& r = *st.target.data;
    for (std::size_t i = 0; i < g.size(); ++i) ASSERT_GE(v[i], r[i]) << n << "-D node " << i;
    EXPECT_GT(max_abs_diff(v, r), 0.1) << n << "-D: the value must have moved";
    EXPECT_EQ(0, std::memcmp(v.data(), b.stages[0].value_t0.data(), v.size() * sizeof(double))) << n << "-D";
  }
}

// ---- errors ------------------------------------------------------------------

TEST(Errors, MemoryOverTheLimitIsRefusedWithTheFigure) {
  const Grid g = square_grid(101, 1.0);
  Stage st;
  st.t0 = 0;
  st.t1 = 1;
  st.dynamics = single_integrator(2, 1.0, 0.0);
  st.terminal = Source::constant(0.0);
  SolverSettings set;
  set.max_memory_bytes = 100000;
  const std::uint64_t need = estimate_memory_bytes(g, std::span<const Stage>(&st, 1), set);
  EXPECT_GE(need, 3u * 101 * 101 * 8);
  MemoryCounts counts;  // the same from counts: one stage, no fields, no snapshots, constant tubes
  counts.changing_tubes = 0;
  counts.lazy_edges = 1;  // and a constant terminal: the edge bounds keep no face arrays
  EXPECT_EQ(estimate_memory_bytes(g, counts, set), need);
  EXPECT_EQ(memory_breakdown(g, counts, set).edges, 0u);
  counts.lazy_edges = 0;  // a terminal field: 4 doubles per node of each end face
  EXPECT_EQ(memory_breakdown(g, counts, set).edges, 2u * 2 * 4 * 101 * 8);
  EXPECT_EQ(estimate_memory_bytes(g, counts, set), need + 2u * 2 * 4 * 101 * 8);
  counts.fields = 2;
  EXPECT_EQ(estimate_memory_bytes(g, counts, set), need + 2u * 2 * 4 * 101 * 8 + 2u * 101 * 101 * 8);
  // where the bytes go: the parts add up to the estimate, each part what it counts
  const MemoryBreakdown parts = memory_breakdown(g, counts, set);
  EXPECT_EQ(parts.total(), estimate_memory_bytes(g, counts, set));
  EXPECT_EQ(parts.values, 3u * 101 * 101 * 8);  // V and two RK buffers (RK3)
  EXPECT_EQ(parts.fields, 2u * 101 * 101 * 8);
  EXPECT_EQ(parts.masks, 2u * 101 * 101);       // binding and near, a byte each
  EXPECT_EQ(parts.snapshots, 0u);
  EXPECT_GT(parts.edges, 0u);
  // tubes that change in time: the edge bounds keep their running maxima too, three times the doubles
  MemoryCounts changing = counts;
  changing.changing_tubes = 1;
  EXPECT_EQ(memory_breakdown(g, changing, set).edges, 3 * parts.edges);
  counts.snapshots = 3;
  EXPECT_EQ(memory_breakdown(g, counts, set).snapshots, 3u * 101 * 101 * 8);
  EXPECT_NE(parts.per_node(101 * 101).find("V and RK buffers 24 B, fields 16 B, masks 2 B"), std::string::npos)
      << parts.per_node(101 * 101);
  try {
    solve_stage(g, st, set);
    FAIL() << "expected a SolveError";
  } catch (const SolveError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("memory"), std::string::npos) << m;
    EXPECT_NE(m.find(std::to_string(need)), std::string::npos) << m;
  }
}

TEST(Errors, NaNInACoefficientNamesTheStage) {
  const Grid g = square_grid(11, 1.0);
  Stage ok;
  ok.t0 = 0;
  ok.t1 = 0.1;
  ok.dynamics = single_integrator(2, 1.0, 0.0);
  ok.terminal = Source::constant(1.0);
  Stage bad = ok;
  auto dyn = std::make_shared<Dynamics>(*ok.dynamics);
  auto f = sample(g, [](auto) { return 0.0; });
  f[17] = std::nan("");
  dyn->f0[1] = Source::field(f);
  bad.dynamics = dyn;
  std::vector<Stage> group{ok, bad};
  try {
    solve_group(g, group);
    FAIL() << "expected a SolveError";
  } catch (const SolveError& e) {
    EXPECT_EQ(e.stage(), 1u);
    EXPECT_NE(std::string(e.what()).find("f0[1]"), std::string::npos) << e.what();
  }
}

TEST(Errors, NaNFromATimeFieldIsCaughtWhenItAppears) {
  const Grid g = square_grid(11, 1.0);
  Stage st;
  st.t0 = 0;
  st.t1 = 1.0;
  st.dynamics = single_integrator(2, 1.0, 0.0);
  st.terminal = Source::constant(1.0);
  st.target = Source::time_field([](double t, std::span<double> out) {
    for (double& x : out) x = t < 0.5 ? std::nan("") : -1.0;
  });
  try {
    solve_stage(g, st);
    FAIL() << "expected a SolveError";
  } catch (const SolveError& e) {
    EXPECT_NE(std::string(e.what()).find("target"), std::string::npos) << e.what();
  }
}

TEST(Errors, InfiniteTerminalValueIsRefused) {
  const Grid g = square_grid(11, 1.0);
  Stage st;
  st.t0 = 0;
  st.t1 = 1.0;
  st.dynamics = single_integrator(2, 1.0, 0.0);
  st.terminal = Source::constant(kInf);  // with r = -inf and q = +inf: V = +inf
  EXPECT_THROW(solve_stage(g, st), SolveError);
}

TEST(Errors, BlowUpFromAHugeCflIsANaNError) {
  SolverSettings set;
  const BenchProblem p = blow_up(set);
  EXPECT_THAT([&] { solve_stage(p.grid, p.stage, set); }, ThrowsMessage<SolveError>(HasSubstr("NaN")));
}

TEST(Errors, MalformedInputs) {
  const Grid g = square_grid(11, 1.0);
  Stage st;
  st.t0 = 0;
  st.t1 = 1.0;
  st.dynamics = single_integrator(2, 1.0, 0.0);
  st.terminal = Source::constant(0.0);
  Stage s = st;
  s.t1 = 0.0;
  EXPECT_THROW(solve_stage(g, s), SolveError);
  s = st;
  s.output_times = {2.0};
  EXPECT_THROW(solve_stage(g, s), SolveError);
  s = st;
  s.terminal = Source::field(std::vector<double>(5, 0.0));
  EXPECT_THROW(solve_stage(g, s), SolveError);
  SolverSettings set;
  set.rk_order = 4;
  EXPECT_THROW(solve_stage(g, st, set), SolveError);
  EXPECT_THROW(Grid({Axis{"x", 1, 0, 10, false}}), std::invalid_argument);
  EXPECT_THROW(Grid(std::vector<Axis>(7, Axis{"x", 0, 1, 3, false})), std::invalid_argument);
}

// ---- output times, settings ----------------------------------------------------

TEST(Outputs, StepsLandOnEveryOutputTime) {
  const Grid g = square_grid(21, 2.0);
  Stage st;
  st.t0 = 0;
  st.t1 = 1.0;
  st.dynamics = single_integrator(2, 1.0, 0.0);
  st.target = Source::field(sample(g, [](auto x) { return 0.5 - std::hypot(x[0], x[1]); }));
  st.output_times = {0.33, 1.0, 0.0, 0.7071, 0.33};
  std::vector<double> seen;
  SolverSettings set;
  set.progress = [&](std::size_t, double t, std::size_t) { seen.push_back(t); };
  const GroupResult res = solve_stage(g, st, set);
  const auto& out = res.stages[0].outputs;
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].t, 1.0);
  EXPECT_EQ(out[1].t, 0.7071);
  EXPECT_EQ(out[2].t, 0.33);
  EXPECT_EQ(out[3].t, 0.0);
  EXPECT_EQ(out[3].values, res.stages[0].value_t0);
  EXPECT_EQ(seen.size(), res.steps);
  EXPECT_EQ(seen.back(), 0.0);
  for (double t : {0.7071, 0.33}) EXPECT_NE(std::find(seen.begin(), seen.end(), t), seen.end());
}

TEST(Outputs, ASinkGetsEverySnapshotBitwiseAndNoneIsKept) {
  const Grid g = square_grid(21, 2.0);
  Stage st;
  st.t0 = 0;
  st.t1 = 1.0;
  st.dynamics = single_integrator(2, 1.0, 0.0);
  st.target = Source::field(sample(g, [](auto x) { return 0.5 - std::hypot(x[0], x[1]); }));
  st.output_times = {0.33, 1.0, 0.0, 0.7071};
  for (Precision p : {Precision::float64, Precision::float32}) {
    SolverSettings kept;
    kept.precision = p;
    const GroupResult a = solve_stage(g, st, kept);
    SolverSettings sunk = kept;
    std::vector<Snapshot> got;
    sunk.snapshot_sink = [&](std::size_t k, double t, std::span<const double> v) {
      EXPECT_EQ(k, 0u);
      got.push_back(Snapshot{t, std::vector<double>(v.begin(), v.end())});
    };
    const GroupResult b = solve_stage(g, st, sunk);
    EXPECT_TRUE(b.stages[0].outputs.empty());
    ASSERT_EQ(got.size(), a.stages[0].outputs.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].t, a.stages[0].outputs[i].t);
      EXPECT_EQ(0, std::memcmp(got[i].values.data(), a.stages[0].outputs[i].values.data(),
                               got[i].values.size() * sizeof(double)));
    }
    EXPECT_EQ(0, std::memcmp(a.stages[0].value_t0.data(), b.stages[0].value_t0.data(),
                             a.stages[0].value_t0.size() * sizeof(double)));
    // the estimate counts what is kept: nothing in double, one conversion buffer in single
    EXPECT_EQ(a.memory.snapshots, 4u * g.size() * sizeof(double));
    EXPECT_EQ(b.memory.snapshots, p == Precision::float32 ? g.size() * sizeof(double) : 0u);
  }
}

TEST(Outputs, OwnedStagesLoseTheirTerminalBeforeTheRkBuffersAndSolveAlike) {
  const Grid g = square_grid(21, 2.0);
  auto terminal = std::make_shared<const std::vector<double>>(sample(g, [](auto x) { return 0.3 - std::abs(x[0]); }));
  std::weak_ptr<const std::vector<double>> watch = terminal;
  Stage st;
  st.t0 = 0;
  st.t1 = 0.5;
  st.dynamics = single_integrator(2, 1.0, 0.2);
  st.constraint = Source::field(sample(g, [](auto x) { return 1.5 - std::abs(x[1]); }));
  st.terminal = Source::field(terminal);
  terminal.reset();  // the stage holds the only reference
  SolverSettings set;
  bool held_during = false;
  set.progress = [&](std::size_t, double, std::size_t) { held_during = held_during || !watch.expired(); };
  const GroupResult kept = solve_stage(g, st, set);  // a const stage: l stays
  EXPECT_TRUE(held_during);
  held_during = false;
  std::vector<Stage> owned{st};
  st = Stage{};  // the vector's copy is now the only holder
  const GroupResult released = solve_group(g, std::move(owned), set);
  EXPECT_FALSE(held_during) << "the terminal field outlived V(., t1)";
  EXPECT_TRUE(watch.expired());
  EXPECT_EQ(0, std::memcmp(kept.stages[0].value_t0.data(), released.stages[0].value_t0.data(),
                           kept.stages[0].value_t0.size() * sizeof(double)));
  // the estimate: the terminal's bytes are not held together with the RK buffers
  EXPECT_EQ(kept.memory.released, 0u);
  EXPECT_EQ(released.memory.released, g.size() * sizeof(double));
  EXPECT_EQ(released.memory.total() + g.size() * sizeof(double), kept.memory.total());
}

TEST(Settings, EveryCombinationRunsAndAgrees) {
  const Grid g = square_grid(41, 2.0);
  Stage st;
  st.t0 = 0;
  st.t1 = 0.5;
  st.dynamics = single_integrator(2, 1.0, 0.0);
  st.target = Source::field(sample(g, [](auto x) { return 0.5 - std::hypot(x[0], x[1]); }));
  const auto ref = solve_stage(g, st).stages[0].value_t0;
  for (int rk = 1; rk <= 3; ++rk)
    for (Dissipation d : {Dissipation::global_lf, Dissipation::local_lf})
      for (Scheme s : {Scheme::upwind1, Scheme::eno2, Scheme::eno3, Scheme::weno5}) {
        SolverSettings set;
        set.rk_order = rk;
        set.dissipation = d;
        set.scheme = s;
        const auto v = solve_stage(g, st, set).stages[0].value_t0;
        EXPECT_LT(max_abs_diff(v, ref), 0.15) << "rk" << rk << " " << to_string(s);
      }
}

}  // namespace
