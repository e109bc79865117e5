// preflight (compiler/lower/preflight.hpp): what a solve is told before it
// starts. The step estimate is a lower bound of the steps the solver takes
// (checked against solves); a horizon that takes more steps than a solve may
// is refused at its interval; predicates that are not finite on the grid are
// refused at their definition; axes coarser than the scheme's stencil warn;
// and the solver itself stops, with its message, where t - dt == t.
#include "compiler/lower/preflight.hpp"
#include "compiler/settings.hpp"
#include "compiler/solve.hpp"
#include "helpers.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace hjc::test {
namespace {

/// A 1-D system whose CFL rate is 11 (|u + d| <= 1.1 over a spacing 0.1)
/// and whose predicates `pred_p` (the target), q, are given.
std::string line_spec(const std::string& pred_p, const std::string& spec, const std::string& extra = "") {
  return "system s {\n"
         "  state { x in [-1, 1] nodes 21 }\n"
         "  control u in [-1, 1]\n"
         "  disturbance d in [-0.1, 0.1]\n"
         "  dynamics { x' = u + d }\n"
         "}\n"
         "pred p = " + pred_p + "\n"
         "pred q = 0.9 - abs(x)\n"
         "spec a = " + spec + "\n" + extra;
}

struct Planned {
  Model model;
  Plan plan;
  ResolvedSettings settings;
};

Planned planned(const std::string& text, const SolveOptions& options = {.threads = 1}) {
  Planned p{model_of(text, "pre.stl"), {}, {}};
  p.plan = hjc::plan(p.model, p.model.specs.front().name);
  p.settings = resolve_settings(p.model, p.plan.spec, options);
  return p;
}

std::string at(const Diagnostic& d) { return fmt::format("{}:{}", d.span.line, d.span.column); }

// The estimate never exceeds the steps the solver takes: constant
// dynamics (exact up to the snapshot landmarks), state-dependent ones
// (Air3D: cos(psi), w * y) under both dissipations, and piecewise-in-t
// dynamics (the patient).
TEST(Preflight, StepEstimateIsALowerBoundOfTheSolversSteps) {
  struct Case {
    std::string name, text;
    SolveOptions options;
    double tight;  // actual / estimate at most this
  };
  const std::string air3d = read_text(source_dir() + "/specs/air3d.stl");
  const std::string patient = read_text(source_dir() + "/specs/patient.stl");
  std::vector<Case> cases = {
      {"line", line_spec("0.5 - abs(x)", "q U[0,2] p"), {.threads = 1}, 1.05},
      {"air3d global", air3d, {.threads = 2, .axis_nodes = {{"x", 21}, {"y", 17}, {"psi", 12}}}, 2.0},
      {"air3d local", air3d + "solve { dissipation local }\n",
       {.threads = 2, .axis_nodes = {{"x", 21}, {"y", 17}, {"psi", 12}}}, 3.0},
      {"patient", patient, {.threads = 2, .nodes = 7}, 3.0},
  };
  for (const auto& c : cases) {
    Planned p = planned(c.text, c.options);
    const StepEstimate e = estimate_steps(p.model, p.plan, p.settings);
    const Solution sol = solve(p.model, p.plan, p.settings, c.options);
    const double actual = static_cast<double>(sol.stats.steps);
    EXPECT_GT(e.steps, 0) << c.name;
    EXPECT_LE(e.steps, actual) << c.name << ": the estimate " << e.steps << " is above the solver's " << actual;
    EXPECT_LE(actual, c.tight * e.steps + 2) << c.name << ": the estimate " << e.steps << " is far below " << actual;
  }
}

TEST(Preflight, DescribeSaysStepsGridStepAndTime) {
  Planned p = planned(line_spec("0.5 - abs(x)", "q U[0,3] p"));
  const StepEstimate e = estimate_steps(p.model, p.plan, p.settings);
  EXPECT_EQ(e.grid, "21");
  EXPECT_NEAR(e.max_dt, 0.75 / 11.0, 1e-12);
  // 3 * 11 / 0.75 = 44 steps of 0.0682, but the snapshots every 3/40 = 0.075 take two steps each
  EXPECT_EQ(describe(e), "at least 80 time steps on the 21 grid (a CFL step of at most 0.0682 s), under a second of "
                         "solving on 1 thread");
  // no dynamics: one step per snapshot (the default 40 of them)
  Planned still = planned("system s {\n  state { x in [0, 1] nodes 11 }\n  dynamics { x' = 0 }\n}\n"
                          "pred p = x\nspec a = F[0,1e300] p\n");
  const StepEstimate none = estimate_steps(still.model, still.plan, still.settings);
  EXPECT_EQ(none.steps, 40);
  EXPECT_NE(describe(none).find("the dynamics do not move V: one step per snapshot"), std::string::npos)
      << describe(none);
  EXPECT_FALSE(step_refusal(still.model, still.plan, still.settings));
}

// U[0,1e300] would loop forever (t - dt == t) and U[0,1e9] run for ages:
// both refused at their interval, with the count and the step.
TEST(Preflight, HugeHorizonIsRefusedAtItsInterval) {
  for (const char* hi : {"1e300", "1e9"}) {
    Planned p = planned(line_spec("0.5 - abs(x)", fmt::format("q U[0,{}] p", hi)));
    const auto d = step_refusal(p.model, p.plan, p.settings);
    ASSERT_TRUE(d) << hi;
    EXPECT_EQ(d->severity, Severity::error);
    EXPECT_EQ(at(*d), "9:13") << d->message;
    EXPECT_NE(d->message.find(fmt::format("the interval [0, {:g}] needs at least", std::stod(hi))), std::string::npos)
        << d->message;
    EXPECT_NE(d->message.find("time steps on this grid (a CFL step of at most 0.0682 s), more than the 1e+07 a solve "
                              "may take: shorten the interval, or coarsen the grid"),
              std::string::npos)
        << d->message;
  }
  // the furthest interval is the one named: nested, its offset counts
  Planned nested = planned(line_spec("0.5 - abs(x)", "F[0,1] (q U[0,1e9] p)"));
  const auto d = step_refusal(nested.model, nested.plan, nested.settings);
  ASSERT_TRUE(d);
  EXPECT_EQ(at(*d), "9:21") << d->message;
  // a long but feasible one is not
  Planned fine = planned(line_spec("0.5 - abs(x)", "q U[0,1e5] p"));
  EXPECT_FALSE(step_refusal(fine.model, fine.plan, fine.settings));
  EXPECT_NEAR(estimate_steps(fine.model, fine.plan, fine.settings).steps, 1e5 * 11 / 0.75, 40);  // + one per snapshot
}

// The solver's own guard: even when no preflight ran (solve() called
// directly), a step below the resolution of t is an error, not a hang.
TEST(Preflight, SolverRefusesAStepThatDoesNotChangeT) {
  Planned p = planned(line_spec("0.5 - abs(x)", "q U[0,1e300] p"));
  try {
    (void)solve(p.model, p.plan, p.settings, SolveOptions{.threads = 1});
    ADD_FAILURE() << "solved";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("does not change t = 1e+300 (t - dt == t): the slice [0, 1e+300] is too long "
                                         "for its CFL step on this grid"),
              std::string::npos)
        << e.what();
  }
}

// 1/(x - x) is +inf everywhere (monitor and simulate refuse it): so does
// compile, at the predicate; also where it is not finite at one node only,
// and NaN; the first of the spec's predicates is named.
TEST(Preflight, PredicatesThatAreNotFiniteAreRefusedAtTheirDefinition) {
  struct Case {
    const char* pred;
    const char* message;
  };
  const Case cases[] = {
      {"1/(x-x)", "predicate 'p' is +inf at every node of the grid: a predicate's value (its robustness) must be a "
                  "finite number"},
      {"1/(x + 1)", "predicate 'p' is +inf at (x=-1) (1 of the grid's 21 nodes): a predicate's value"},
      {"-1/abs(x + 1)", "predicate 'p' is -inf at (x=-1) (1 of the grid's 21 nodes)"},
      {"sqrt(x)", "predicate 'p' is not a number at (x=-1) (10 of the grid's 21 nodes)"},
      {"0.5 - abs(x) + 1/(t - 1)", "predicate 'p' is +inf at every node of the grid at t = 1"},
  };
  for (const auto& c : cases) {
    // `c U p`: the terminal value is finite, so the runtime alone would have solved it
    Planned p = planned(line_spec(c.pred, "q U[0,1] p"));
    const auto d = predicate_refusal(p.model, p.plan, p.settings);
    ASSERT_TRUE(d) << c.pred;
    EXPECT_NE(d->message.find(c.message), std::string::npos) << c.pred << "\n" << d->message;
    EXPECT_EQ(at(*d), "7:10") << c.pred;
  }
  Planned fine = planned(line_spec("0.5 - abs(x)", "q U[0,1] p"));
  EXPECT_FALSE(predicate_refusal(fine.model, fine.plan, fine.settings));
  // a predicate the spec does not read is not the spec's business
  Planned unused = planned(line_spec("0.5 - abs(x)", "F[0,1] q", "pred r = 1/(x-x)\n"));
  EXPECT_FALSE(predicate_refusal(unused.model, unused.plan, unused.settings));
}

// `nodes 2` with WENO5: every derivative reads extrapolated ghosts. A
// warning at the node count, naming what would do; none where it fits.
TEST(Preflight, AxesCoarserThanTheStencilWarn) {
  const std::string text =
      "system s {\n  state {\n    x in [-1, 1] nodes 2\n    y in [-1, 1] nodes 5\n    z in [-1, 1] nodes 7\n  }\n"
      "  control u in [-1, 1]\n  dynamics { x' = u\n y' = u\n z' = u }\n}\npred p = 1 - abs(x)\nspec a = F[0,1] p\n";
  Planned p = planned(text);
  auto ws = stencil_warnings(p.model, p.settings);
  ASSERT_EQ(ws.size(), 2u);
  EXPECT_EQ(ws[0].severity, Severity::warning);
  EXPECT_EQ(at(ws[0]), "3:24");
  EXPECT_EQ(ws[0].message,
            "state 'x' has 2 nodes, fewer than the 7 the weno5 scheme reads around a node (3 on each side): every "
            "node's derivative reads values extrapolated beyond the grid's ends, so V is not meaningful; use at "
            "least 7 nodes");
  EXPECT_EQ(at(ws[1]), "4:24");
  EXPECT_NE(ws[1].message.find("state 'y' has 5 nodes, fewer than the 7 the weno5 scheme reads"), std::string::npos);
  EXPECT_NE(ws[1].message.find("use at least 7 nodes, or a scheme that reads fewer: upwind1 (3 nodes), eno2 (5 nodes)"),
            std::string::npos)
      << ws[1].message;
  // eno2 reads 5: only x warns; nodes from the options point at the axis
  Planned eno2 = planned(text, {.threads = 1, .scheme = rt::Scheme::eno2});
  ws = stencil_warnings(eno2.model, eno2.settings);
  ASSERT_EQ(ws.size(), 1u);
  EXPECT_NE(ws[0].message.find("fewer than the 5 the eno2 scheme reads around a node (2 on each side)"),
            std::string::npos)
      << ws[0].message;
  Planned fine = planned(text, {.threads = 1, .nodes = 9});
  EXPECT_TRUE(stencil_warnings(fine.model, fine.settings).empty());
  Planned coarse = planned(text, {.threads = 1, .axis_nodes = {{"z", 3}}});
  ws = stencil_warnings(coarse.model, coarse.settings);
  ASSERT_EQ(ws.size(), 3u);
  EXPECT_EQ(at(ws[2]), "5:5");  // not the 7 written there: the axis
}

// With the error estimate, e comes from V on a grid of (n + 1) / 2 nodes per
// axis: an axis whose coarser grid is narrower than the stencil warns at
// its node count (the 11 nodes of y give 6), naming the nodes that do. The
// same spec without the estimate, or with 13 nodes on y and z (7 on the
// coarser grid), does not; an axis already warned of (z, 5 nodes) is not
// warned of twice.
TEST(Preflight, AnErrorEstimateOnACoarserGridNarrowerThanTheStencilWarns) {
  const std::string text =
      "system s {\n  state {\n    x in [-1, 1] nodes 41\n    y in [-1, 1] nodes 11\n    z in [-1, 1] nodes 5\n  }\n"
      "  control u in [-1, 1]\n  dynamics { x' = u\n y' = u\n z' = u }\n}\npred p = 1 - abs(x)\nspec a = F[0,1] p\n";
  Planned p = planned(text, {.threads = 1, .error_estimate = true});
  auto ws = stencil_warnings(p.model, p.settings);
  ASSERT_EQ(ws.size(), 2u);
  EXPECT_NE(ws[0].message.find("state 'z' has 5 nodes, fewer than the 7"), std::string::npos) << ws[0].message;
  EXPECT_EQ(ws[1].severity, Severity::warning);
  EXPECT_EQ(at(ws[1]), "4:24");
  EXPECT_EQ(ws[1].message,
            "state 'y' has 6 nodes on the error estimate's coarser grid (11 here, (n + 1) / 2 there), fewer than the "
            "7 the weno5 scheme reads around a node: the coarser grid's V is not meaningful, and so is the error bar "
            "e computed from it; use at least 13 nodes for --error-estimate");
  Planned without = planned(text);
  EXPECT_EQ(stencil_warnings(without.model, without.settings).size(), 1u);  // no estimate: z only
  Planned enough = planned(text, {.threads = 1, .axis_nodes = {{"y", 13}, {"z", 13}}, .error_estimate = true});
  EXPECT_TRUE(stencil_warnings(enough.model, enough.settings).empty());
  // eno2 reads 5: 9 nodes (5 on the coarser grid) are enough
  Planned eno2 =
      planned(text, {.threads = 1, .scheme = rt::Scheme::eno2, .axis_nodes = {{"y", 9}, {"z", 9}},
                     .error_estimate = true});
  EXPECT_TRUE(stencil_warnings(eno2.model, eno2.settings).empty());
}

}  // namespace
}  // namespace hjc::test
