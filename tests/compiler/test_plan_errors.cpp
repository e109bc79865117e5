// "Not exactly decomposable" diagnostics: each pattern gives the expected
// message at the expected line:column, naming the rule and why, with the
// suggestion where there is one; and the checker's affinity diagnostics.
#include "compiler/build/build_model.hpp"
#include "compiler/plan/reasons.hpp"
#include "helpers.hpp"

namespace hjc::test {
namespace {

// 9 lines; the spec under test is line 10.
const char* kPrelude = R"(system line {
  state { x in [-2.5, 2.5] nodes 201 }
  control     u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = u + d }
}
pred p = 0.5 - abs(x - 1)
pred c = 1.5 - abs(x)
pred r = 0.5 - abs(x + 1)
)";

const char* kTimeVarying = R"(system line {
  param w(t) = piecewise { 1 on [0,1); 0.5 on [1,2); 1 on [2,3] }
  state { x in [-2.5, 2.5] nodes 201 }
  control     u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = w(t) * u + d }
}
pred p = 0.5 - abs(x - 1)
pred c = 1.5 - abs(x)
)";

struct Expected {
  std::size_t line, column;
  std::vector<std::string> contains;  // in the message and notes
};

std::string all_text(const Diagnostic& d) {
  std::string s = d.message;
  for (auto& n : d.notes) s += "\n" + n.message;
  return s;
}

void expect_plan_error(const std::string& prelude, const std::string& spec, const Expected& e,
                       const PlanOptions& options = {}) {
  Model m = model_of(prelude + "spec bad = " + spec + "\n", "bad.stl");
  try {
    Plan p = plan(m, "bad", options);
    ADD_FAILURE() << "planned, expected a diagnostic:\n" << to_text(p);
  } catch (const DiagnosticError& err) {
    ASSERT_EQ(err.diagnostics().size(), 1u);
    const Diagnostic& d = err.diagnostics()[0];
    EXPECT_EQ(d.span.line, e.line) << render(d, m.source.get());
    EXPECT_EQ(d.span.column, e.column) << render(d, m.source.get());
    for (auto& c : e.contains) EXPECT_NE(all_text(d).find(c), std::string::npos) << "missing `" << c << "` in\n"
                                                                                  << render(d, m.source.get());
  }
}

TEST(NotExact, AlwaysOfEventually) {
  expect_plan_error(kPrelude, "G[0,10] F[0.5,1] p",
                    {10, 12,
                     {"`G[0,10] F[0.5,1] p` is not exactly decomposable", "G needs a state formula inside",
                      "rule tried: always: G[a,b] S", "`G[0.5,10.5] p` is a stronger formula"}});
}

TEST(NotExact, AlwaysOfEventuallyInsideConjunction) {
  expect_plan_error(kPrelude, "c & G[0,10] F[0.5,1] p", {10, 16, {"`G[0,10] F[0.5,1] p`", "G needs a state formula"}});
}

TEST(NotExact, DisjunctionOfUntilsWithDifferentConstraints) {
  expect_plan_error(kPrelude, "(c U[0,2] p) | (r U[0,3] p)",
                    {10, 12,
                     {"`(c U[0,2] p) | (r U[0,3] p)` is not exactly decomposable",
                      "`c U[0,2] p` has constraint `c` but `r U[0,3] p` has constraint `r`",
                      "rule tried: disjunction of untils sharing their constraint", "--bound under"}});
}

// k = 5 reach tasks: over the memory limit (2^5 value functions), which the message states.
TEST(NotExact, ConjunctionOfFiveReachTasksIsOverTheMemoryLimit) {
  expect_plan_error(kPrelude, "F[0,2] p & F[0,3] r & F[0,4] c & (c U[0,5] p) & F[1,5] (x - 2)",
                    {10, 12,
                     {"a conjunction of 5 reach tasks is planned through a memory of which tasks were achieved",
                      "2^5 = 32 value functions, more than the limit of 4 tasks (16 value functions)",
                      "rule tried: memory: conjunction of reach tasks", "--max-memory-tasks 5",
                      "`F[0,2] (p & F[0,3] r)` compiles exactly"}});
}

TEST(NotExact, MemoryLimitIsAnOption) {
  PlanOptions o;
  o.max_memory_tasks = 1;
  expect_plan_error(kPrelude, "(c U[0,2] p) & (r U[0,3] p)",
                    {10, 12, {"a conjunction of 2 reach tasks", "2^2 = 4 value functions", "limit of 1 tasks",
                              "--max-memory-tasks 2"}},
                    o);
  o.max_memory_tasks = 2;
  Model m = model_of(std::string(kPrelude) + "spec ok = (c U[0,2] p) & (r U[0,3] p)\n");
  EXPECT_EQ(plan(m, "ok", o).memories.size(), 1u);
}

// A task whose target is temporal starts windows relative to when it is
// reached: a clock, not a finite memory.
TEST(NotExact, MemoryTaskWithTemporalTarget) {
  expect_plan_error(kPrelude, "F[0,3] (p & F[0,1] r) & F[0,4] c",
                    {10, 12,
                     {"every task's target must be a state formula", "the target `p & F[0,1] r`",
                      "cannot track s (that needs a clock)", "rule tried: memory",
                      "give each part its own task with windows from the spec's start"}});
}

// Recurrence: G over an eventually needs a clock, and says so.
TEST(NotExact, RecurrenceNeedsAClock) {
  expect_plan_error(kPrelude, "G[0,4] F[0.5,1] p",
                    {10, 12, {"G needs a state formula inside", "nor a finite memory of achieved tasks (it needs a clock)"}});
}

// Over an unbounded window the clock rule (docs/recurrence.md) takes
// G[0,inf) F[0,T] S; a window that does not start at 0 is refused, quoted
// and positioned as written.
TEST(NotExact, RecurrenceForeverOutsideTheClockRule) {
  expect_plan_error(kPrelude, "G[0,inf) F[1,2] p",
                    {10, 12, {"`G[0,inf) F[1,2] p` is not exactly decomposable",
                              "the clock rule needs F[0,T] S with S a state formula and 0 < T < inf"}});
}

// The ')' closing `[a, inf)` is no parenthesis: the refused member is
// quoted and positioned as written.
TEST(NotExact, UnboundedWindowsKeepTheQuoteInPlace) {
  expect_plan_error(kPrelude, "(G[1,inf) (!p)) & (p R[0.5,inf) (!r))",
                    {10, 12, {"`(G[1,inf) (!p)) & (p R[0.5,inf) (!r))` is not exactly decomposable",
                              "but `p R[0.5,inf) !r` is neither"}});
}

// A conjunction member that is neither a G of a state formula nor a reach task.
TEST(NotExact, ConjunctionMemberNeitherGNorReach) {
  expect_plan_error(kPrelude, "(p R[0,2] r) & F[0,3] p & F[0,3] r",
                    {10, 12, {"several through a memory of the tasks achieved", "`p R[0,2] r` is neither"}});
}

// A disjunction of conjunctions whose disjuncts do not fit one memory.
TEST(NotExact, DisjunctionOfConjunctionsWithAGPart) {
  expect_plan_error(kPrelude, "(G[0,2] c & F[0,2] p) | (F[0,2] r & F[0,3] p)",
                    {10, 12, {"planned through one memory when all its tasks share one constraint", "`G[0,2] c & F[0,2] p`",
                              "--bound under"}});
}

TEST(NotExact, NestedTargetUnderTimeVaryingDynamics) {
  expect_plan_error(kTimeVarying, "F[0,1] (c U[0,1] p)",
                    {10, 12, {"the dynamics jump in t (at 1, 2)", "needs one solve per start time",
                              "rule tried: nested target"}});
}

TEST(NotExact, UntilWithTemporalConstraint) {
  expect_plan_error(kPrelude, "(G[0,1] c) U[0,2] p",
                    {10, 12, {"the constraint (left of U) must be a state formula", "rule tried: until"}});
}

TEST(NotExact, ReleaseWithTemporalSide) {
  expect_plan_error(kPrelude, "p R[0,2] F[0,1] r", {10, 12, {"both sides of R must be state formulas"}});
}

TEST(NotExact, DisjunctionWithDelayedAlways) {
  expect_plan_error(kPrelude, "G[1,2] c | F[0,2] p", {10, 12, {"`G[1,2] c` is not an until", "--bound under"}});
}

TEST(NotExact, BoundUnderPlansTheDisjunctionAndMarksIt) {
  Model m = model_of(std::string(kPrelude) + "spec bad = (c U[0,2] p) | (r U[0,3] p)\n");
  PlanOptions o;
  o.bound_under = true;
  Plan p = plan(m, "bad", o);
  EXPECT_TRUE(p.bound);
  EXPECT_EQ(to_string(p.answer), "max(V1(x, 0), V2(x, 0))");
  for (auto& s : p.stages) EXPECT_TRUE(s.bound);
  EXPECT_NE(to_text(p).find("UNDER-APPROXIMATION"), std::string::npos);
  EXPECT_EQ(to_json(p)["bound"], true);
  EXPECT_NE(to_dot(p).find("BOUND"), std::string::npos);
}

TEST(NotExact, BoundUnderDoesNotApplyToConjunctions) {
  PlanOptions o;
  o.bound_under = true;
  o.max_memory_tasks = 1;
  expect_plan_error(kPrelude, "(c U[0,2] p) & (r U[0,3] p)", {10, 12, {"a conjunction of 2 reach tasks", "--bound under does not apply"}}, o);
}

// `--bound under` on a spec it cannot help says so, and why: a note on the
// error where no bound exists, a warning where the plan is exact anyway.
TEST(NotExact, BoundUnderSaysWhyItDoesNotApply) {
  PlanOptions o;
  o.bound_under = true;
  expect_plan_error(kPrelude, "G[0,10] F[0.5,1] p",
                    {10, 12, {"--bound under does not apply here", "not such a disjunction"}}, o);
  Model m = model_of(std::string(kPrelude) + "spec ok = c U[0,2] p\n", "ok.stl");
  Plan exact = plan(m, "ok", o);
  EXPECT_FALSE(exact.bound);
  ASSERT_EQ(exact.warnings.size(), 1u);
  EXPECT_EQ(exact.warnings[0].severity, Severity::warning);
  EXPECT_EQ(exact.warnings[0].span.line, 10u);
  EXPECT_NE(exact.warnings[0].message.find("--bound under does not apply to 'ok': it is exactly decomposable"),
            std::string::npos)
      << exact.warnings[0].message;
  EXPECT_TRUE(plan(m, "ok").warnings.empty());
}

TEST(NotExact, UnknownSpec) {
  Model m = model_of(std::string(kPrelude) + "spec s = F[0,1] p\n");
  try {
    plan(m, "nope");
    ADD_FAILURE();
  } catch (const DiagnosticError& e) {
    EXPECT_NE(e.diagnostics()[0].message.find("no spec named 'nope' (the file has: s)"), std::string::npos);
  }
}

// --- the checker: affinity in u and d --------------------------------------

void expect_check_error(const std::string& dynamics, std::size_t column, const std::string& term) {
  std::string text = "system s {\n  state { x in [-1, 1] nodes 11 }\n  control u in [-1, 1]\n"
                     "  disturbance d in [-1, 1]\n  dynamics { x' = " +
                     dynamics + " }\n}\nspec a = G[0,1] (1 - abs(x))\n";
  auto parsed = parse_string(text, "affine.stl");
  ASSERT_TRUE(parsed.ok()) << render(parsed.diagnostics, parsed.source.get());
  try {
    build_model(*parsed.file);
    ADD_FAILURE() << "checked, expected a diagnostic for " << dynamics;
  } catch (const DiagnosticError& e) {
    const Diagnostic& d = e.diagnostics().at(0);
    EXPECT_EQ(d.span.line, 5u) << render(d, parsed.source.get());
    EXPECT_EQ(d.span.column, column) << render(d, parsed.source.get());
    EXPECT_NE(d.message.find("must be affine in the control and in the disturbance, but `" + term + "` is not"),
              std::string::npos)
        << render(d, parsed.source.get());
  }
}

// "  dynamics { x' = " is 18 characters: the right-hand side starts at column 19.
TEST(Affine, ProductOfControlAndDisturbance) { expect_check_error("x + u * d", 23, "u * d"); }
TEST(Affine, SquareOfControl) { expect_check_error("2 * x + u^2", 27, "u^2"); }
TEST(Affine, SineOfDisturbance) { expect_check_error("u + sin(d)", 23, "sin(d)"); }
TEST(Affine, AbsOfControl) { expect_check_error("abs(u) - x", 19, "abs(u)"); }
TEST(Affine, DivisionByControl) { expect_check_error("x / (1 + u)", 19, "x / (1 + u)"); }

}  // namespace
}  // namespace hjc::test

namespace hjc::test {
namespace {

TEST(Classify, ExactOrWhyNot) {
  Model m = model_of(std::string(kPrelude) + "spec ok = (c U[0,2] p) | G[0,2] c\nspec bad = G[0,10] F[0.5,1] p\n");
  Classification ok = classify(m, "ok");
  EXPECT_TRUE(ok.exact);
  EXPECT_EQ(ok.stages, 1u);
  EXPECT_EQ(ok.rule, rules::gra);
  Classification bad = classify(m, "bad");
  EXPECT_FALSE(bad.exact);
  ASSERT_TRUE(bad.reason.has_value());
  EXPECT_EQ(bad.reason->rule, rules::always);
  EXPECT_EQ(bad.reason->where->span.column, 12u);
}

}  // namespace
}  // namespace hjc::test
