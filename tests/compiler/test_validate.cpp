// validate(): semantic errors of spec files that parse, each with its
// message and line:column; several errors in one run; the examples are clean.
#include "compiler/build/build_model.hpp"
#include "compiler/build/validate.hpp"
#include "grammar/parse.hpp"
#include "tests/grammar/helpers.hpp"  // spec_files(), spec_path()

#include <gtest/gtest.h>

namespace hjc {
namespace {

// A correct base every case modifies in one place. Line numbers below count
// from the first line of the case text.
std::string base(const std::string& system_body, const std::string& rest = "") {
  return "system s {\n" + system_body + "\n}\n" + rest;
}

const char* kStates = "  state { x in [-1, 1] nodes 11; y in [0, 2] nodes 5 }";
const char* kInputs = "  control u[2] in ball(0, 1)\n  disturbance d in [-1, 1]";
const char* kDynamics = "  dynamics { x' = u[0] + d; y' = u[1] }";

std::string good_system() { return std::string(kStates) + "\n" + kInputs + "\n" + kDynamics; }

std::vector<Diagnostic> run(const std::string& text) {
  auto r = parse_string(text, "v.stl");
  EXPECT_TRUE(r.ok()) << render(r.diagnostics, r.source.get());
  if (!r.ok()) return r.diagnostics;
  return validate(*r.file);
}

TEST(Validate, BaseIsClean) {
  auto ds = run(base(good_system(), "pred p = x\nspec a = F[0,1] p\n"));
  EXPECT_TRUE(ds.empty()) << render(ds, nullptr);
}

TEST(Validate, ExamplesAreClean) {
  for (const auto& name : test::spec_files()) {
    auto r = parse_file(test::spec_path(name));
    ASSERT_TRUE(r.ok()) << name << "\n" << render(r.diagnostics, r.source.get());
    auto ds = validate(*r.file);
    EXPECT_TRUE(ds.empty()) << name << "\n" << render(ds, r.source.get());
  }
}

struct Case {
  std::string text;
  std::size_t line;
  std::size_t column;
  const char* message;
};

std::vector<Case> cases() {
  std::string sys = good_system();
  return {
      // names
      {base(sys, "pred p = z\n"), 7, 10, "undefined name 'z'"},
      {base(sys, "pred p = xx + 1\n"), 7, 10, "did you mean 'x'?"},
      {base(sys, "pred p = x\npred p = y\n"), 8, 6, "duplicate name 'p': already a predicate"},
      {base(sys, "pred x = 1\n"), 7, 6, "duplicate name 'x': already a state"},
      {base(sys, "spec p = F[0,1] x\nspec p = F[0,1] y\n"), 8, 6, "duplicate name 'p'"},
      {base(sys, "let pi = 3\n"), 7, 5, "'pi' is predefined"},
      {base(sys, "pred abs = x\n"), 7, 6, "'abs' is predefined"},
      {base(sys, "pred in = x\n"), 7, 6, "'in' is a keyword"},
      {base("  state { G in [0, 1] nodes 3 }\n  dynamics { G' = 1 }"), 2, 11, "'G' is a keyword"},
      {base(sys, "pred p = q\npred q = x\n"), 7, 10, "'q' is used before its definition"},
      {base(sys, "pred p = u[0]\n"), 7, 10, "cannot be used in a predicate: inputs appear only in dynamics"},
      {base(sys, "pred p = d\n"), 7, 10, "disturbance 'd' cannot be used in a predicate"},
      {base(sys, "spec a = F[0,1] b\nspec b = F[0,1] x\n"), 7, 17, "'b' is a spec"},
      {base(sys, "pred p = abs\n"), 7, 10, "'abs' is a function"},
      // vector sizes and indexing
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = u[2] + d; y' = u[1] }"), 5, 21,
       "index 2 is out of range: 'u' is a 2-vector (valid indices 0..1)"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = u[0] + d[0]; y' = u[1] }"), 5, 26,
       "'d' is a scalar input; it cannot be indexed"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = u + d; y' = u[1] }"), 5, 19,
       "'u' is a 2-vector: use its components u[0] .. u[1]"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = x[0]; y' = u[1] }"), 5, 19,
       "only control and disturbance vectors can be indexed"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = u[0.5]; y' = u[1] }"), 5, 21,
       "an index of 'u' must be an integer literal"},
      {base(std::string(kStates) + "\n  control u[2] in box([0, 0, 0], [1, 1])\n  dynamics { x' = u[0]; y' = u[1] }"), 3, 23,
       "'u' is a 2-vector but its set's lower bound has 3 components"},
      {base(std::string(kStates) + "\n  control u in box([0, 0], [1, 1])\n  dynamics { x' = u; y' = u }"), 3, 20,
       "'u' is a scalar but its set's lower bound is a 2-vector"},
      {base(std::string(kStates) + "\n  control u[2] in [0, 1]\n  dynamics { x' = u[0]; y' = u[1] }"), 3, 19,
       "an interval [lo, hi] is a 1-D set"},
      {base(std::string(kStates) + "\n  control u in [1, 0]\n  dynamics { x' = u; y' = u }"), 3, 16, "empty set for 'u'"},
      {base(std::string(kStates) + "\n  control u[2] in ball(0, -1)\n  dynamics { x' = u[0]; y' = u[1] }"), 3, 27,
       "radius cannot be negative"},
      {base(std::string(kStates) + "\n  control u[0] in ball(0, 1)\n  dynamics { x' = 1; y' = 1 }"), 3, 13,
       "needs a size of at least 1"},
      {base(std::string(kStates) + "\n  control u in [x, 1]\n  dynamics { x' = u; y' = u }"), 3, 17,
       "state 'x' cannot be used in a set"},
      // dynamics
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = u[0] }"), 2, 34, "no dynamics for state 'y'"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = u[0]; x' = 1; y' = 1 }"), 5, 25,
       "second equation for state 'x'"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = 1; y' = 1; z' = 1 }"), 5, 30,
       "'z' is not a state of system 's'"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = x < 1; y' = 1 }"), 5, 19,
       "a comparison can only be a whole predicate"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = foo(x); y' = 1 }"), 5, 19, "unknown function 'foo'"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = atan2(x); y' = 1 }"), 5, 19,
       "'atan2' takes 2 arguments, not 1"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = hill(x, 1); y' = 1 }"), 5, 19,
       "'hill' takes 3 arguments, not 2"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = min(x); y' = 1 }"), 5, 19,
       "'min' takes at least 2 arguments"},
      {base(std::string(kStates) + "\n" + kInputs + "\n  dynamics { x' = x(1); y' = 1 }"), 5, 19, "'x' is a state, not a function"},
      // bounds and nodes
      {base("  state { x in [1, -1] nodes 11 }\n  dynamics { x' = 1 }"), 2, 11, "empty range for state 'x'"},
      {base("  state { x in [0, 1] nodes 1 }\n  dynamics { x' = 1 }"), 2, 29, "needs at least 2 nodes, not 1"},
      {base("  state { x in [0, 1] nodes 2 periodic }\n  dynamics { x' = 1 }"), 2, 29,
       "needs at least 4 nodes on a periodic axis"},
      {base("  state { x in [0, 1] nodes 3 periodic }\n  dynamics { x' = 1 }"), 2, 29,
       "state 'x' needs at least 4 nodes on a periodic axis, not 3"},
      {base("  state { x in [0, y] nodes 3; y in [0, 1] nodes 3 }\n  dynamics { x' = 1; y' = 1 }"), 2, 20,
       "state 'y' cannot be used as a bound"},
      {base("  param a = b, b = 1\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = a }"), 2, 13,
       "parameter 'b' is used before its definition"},
      {base("  param f(x) = 1\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = 1 }"), 2, 11,
       "a parameter can be a function of time only"},
      {base("  param f(t) = 1\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = f(t, t) }"), 4, 19,
       "'f' takes 1 argument, not 2"},
      {base("  param f(t) = 1\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = f }"), 4, 19, "'f' is a function of t"},
      // parameter functions that call themselves (the model builder would inline them forever)
      {base("  param f(t) = f(t)\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = f(t) }"), 2, 16,
       "parameter function 'f' calls itself: f -> f"},
      {base("  param f(t) = 1 + g(t)\n  param g(t) = 2 * f(t)\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = g(t) }"),
       2, 20, "parameter function 'f' calls itself: f -> g -> f"},
      {base("  param f(t) = piecewise { 1 on [0, 0.5); f(t) on [0.5, 2] }\n  state { x in [0, 1] nodes 3 }\n"
            "  dynamics { x' = f(t) }"),
       2, 43, "parameter function 'f' calls itself: f -> f"},
      {base("  param f(t) = k\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = f(t) }", "let k = 2 * f(t)\n"), 2, 16,
       "parameter function 'f' calls itself: f -> k -> f"},
      {base("  param h(t) = t\n  param f(t) = h(g(t))\n  param g(t) = h(f(t))\n  state { x in [0, 1] nodes 3 }\n"
            "  dynamics { x' = f(t) }"),
       3, 18, "parameter function 'f' calls itself: f -> g -> f"},
      // intervals
      {base(sys, "pred p = x\nspec a = F[2,1] p\n"), 8, 11, "empty interval [2, 1]"},
      {base(sys, "pred p = x\nspec a = F[-1,1] p\n"), 8, 12, "an interval starts at a time >= 0"},
      {base(sys, "pred p = x\nspec a = F[0,x] p\n"), 8, 14, "state 'x' cannot be used as an interval bound"},
      {base(sys, "pred p = x\nspec a = p U[0, 1/0] p\n"), 8, 17, "is not a finite number"},
      // piecewise
      {base("  param w(t) = piecewise { 1 on [0, 2); 0 on [3, 4] }\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = w(t) }"), 2, 41,
       "gap between pieces: nothing covers (2, 3)"},
      {base("  param w(t) = piecewise { 1 on [0, 2]; 0 on [2, 4] }\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = w(t) }"), 2, 41,
       "pieces overlap at t = 2"},
      {base("  param w(t) = piecewise { 1 on [0, 2); 0 on (2, 4] }\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = w(t) }"), 2, 41,
       "t = 2 is in neither range"},
      {base("  param w(t) = piecewise { 1 on [0, 2); 0 on [2, 4] }\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = w(t) }",
            "pred p = x\nspec a = F[0, 5] p\n"), 2, 41, "the pieces end at t = 4 but the specs run to t = 5"},
      {base("  param w(t) = piecewise { 1 on [1, 4] }\n  state { x in [0, 1] nodes 3 }\n  dynamics { x' = w(t) }",
            "pred p = x\nspec a = F[0, 2] p\n"), 2, 28, "the pieces do not cover t = 0"},
      {base(sys, "pred p = piecewise { 1 on [0, 1] }\n"), 7, 10, "piecewise is a function of time"},
      // shapes
      {base(sys, "let s = box([0, 0], [1, 1])\npred p = s\n"), 8, 10, "a shape cannot be used in a predicate"},
      {base(sys, "pred p = sdf(x)\n"), 7, 14, "'sdf' takes shapes"},
      {base(sys, "pred p = sdf(box([0, 0], [1, 1, 1]))\n"), 7, 14, "box corners have different sizes (2 and 3)"},
      {base(sys, "pred p = sdf(polygon([[0, 0], [1, 0]]))\n"), 7, 22, "a polygon needs at least 3 vertices"},
      {base(sys, "pred p = norm(x, y, lo = 1)\n"), 7, 26, "named arguments are for box"},
      {base(sys, "pred p = sdf(ball(radius = 1, center = [0, 0]))\npred q = sdf(ball(centre = 0, radius = 1))\n"), 8, 28,
       "'ball' has no argument 'centre'"},
      // solve
      {base(sys, "solve nope { cfl 0.5 }\n"), 7, 7, "no spec named 'nope'"},
      {base(sys, "solve { scheme weno7 }\n"), 7, 16, "unknown scheme 'weno7'"},
      {base(sys, "solve { scheme weno5 rk4 }\n"), 7, 22, "unknown time integrator 'rk4'"},
      {base(sys, "solve { cfl 1.5 }\n"), 7, 13, "cfl 1.5 is outside (0, 1]"},
      {base(sys, "solve { output \"a.h5\" at -1 }\n"), 7, 26, "an output time is >= 0"},
      {base(sys, "solve { output \"a.h5\" at x }\n"), 7, 26, "state 'x' cannot be used as an output time"},
      {base(sys, "solve { output \"a.h5\" every 0 }\n"), 7, 29, "the time between snapshots (every) is > 0, not 0"},
      {base(sys, "solve { output \"a.h5\" every -0.5 }\n"), 7, 29, "the time between snapshots (every) is > 0, not -0.5"},
      {base(sys, "solve { output \"a.h5\" every 1/0 }\n"), 7, 29, "as the time between snapshots inf is not a finite number"},
      {base(sys, "solve { output \"a.h5\" every x }\n"), 7, 29, "state 'x' cannot be used as the time between snapshots"},
      {base(sys, "solve { store half }\n"), 7, 15, "store is 'single' (float32 values in the file) or 'double', not 'half'"},
      {base(sys, "solve { precision half }\n"), 7, 19, "precision is 'single' (V computed in float32) or 'double', not 'half'"},
      {base(sys, "solve { scheme eno3; precision float }\n"), 7, 32, "precision is 'single' (V computed in float32) or 'double', not 'float'"},
      {base(sys, "solve { error bars }\n"), 7, 15, "error is 'estimate' (solve on a coarser grid too and store each node's error estimate) or 'none', not 'bars'"},
      // a mistyped setting is an error with the setting meant: solving with another would go unnoticed
      {base(sys, "solve { threds 2 }\n"), 7, 9,
       "unknown solve setting 'threds' (did you mean 'threads'?); the settings are scheme, cfl, output, threads, "
       "dissipation, rk, store, precision and error"},
      {base(sys, "solve { colour blue }\n"), 7, 9, "unknown solve setting 'colour'; the settings are scheme"},
      {base(sys, "solve { output \"a.h5\" evry 0.1 }\n"), 7, 23,
       "unknown solve setting 'evry' (did you mean 'every'?): the time between snapshots follows an output's file name "
       "(output \"v.h5\" every 0.1)"},
      {base(sys, "solve { every 0.1 }\n"), 7, 9, "unknown solve setting 'every': the time between snapshots follows"},
      // the file
      {"pred p = 1\n", 0, 0, "a spec file needs a 'system' block"},
      {"system s { }\n", 1, 8, "system 's' has no states"},
  };
}

class ValidateCase : public ::testing::TestWithParam<Case> {};

TEST_P(ValidateCase, ReportsMessageAtPosition) {
  const Case& c = GetParam();
  auto ds = run(c.text);
  ASSERT_FALSE(ds.empty()) << c.text;
  const Diagnostic* hit = nullptr;
  for (const auto& d : ds) {
    if (d.message.find(c.message) != std::string::npos) hit = &d;
  }
  ASSERT_NE(hit, nullptr) << c.text << "\n  wanted: " << c.message << "\n  got:\n" << render(ds, nullptr);
  EXPECT_EQ(fmt::format("{}:{}", hit->span.line, hit->span.column), fmt::format("{}:{}", c.line, c.column))
      << "POS " << c.message << "\n" << c.text;
}

INSTANTIATE_TEST_SUITE_P(Table, ValidateCase, ::testing::ValuesIn(cases()));

TEST(Validate, SeveralErrorsInOneRun) {
  auto ds = run(base("  state { x in [1, 0] nodes 1 }\n  dynamics { z' = q }", "pred p = w\nspec a = F[3,1] p\n"));
  EXPECT_GE(ds.size(), 5u) << render(ds, nullptr);
  for (std::size_t i = 1; i < ds.size(); ++i) EXPECT_LE(ds[i - 1].span.begin, ds[i].span.begin);
}

TEST(Validate, DuplicateNameHasANoteAtTheFirstDefinition) {
  auto ds = run(base(good_system(), "pred p = x\npred p = y\n"));
  ASSERT_EQ(ds.size(), 1u);
  ASSERT_EQ(ds[0].notes.size(), 1u);
  EXPECT_EQ(ds[0].notes[0].span.line, 7u);
}

TEST(Validate, UnknownSettingIsAnError) {
  auto ds = run(base(good_system(), "solve { threds 2 }\n"));
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds[0].severity, Severity::error);
  EXPECT_TRUE(has_errors(ds));
}

// A cycle is reported once, with a note at each further step; the model
// builder is never reached (it would overflow the stack), whatever reads
// the spec: check, plan, compile, monitor, or a value file's spec text.
TEST(Validate, CallCycleHasANoteAtEveryStepAndStopsTheBuilder) {
  const std::string text = base("  param f(t) = g(t)\n  param g(t) = h(t)\n  param h(t) = f(t) + f(t)\n"
                                "  state { x in [0, 1] nodes 3 }\n  dynamics { x' = f(t) }");
  auto ds = run(text);
  ASSERT_EQ(ds.size(), 1u) << render(ds, nullptr);
  EXPECT_EQ(ds[0].message, "parameter function 'f' calls itself: f -> g -> h -> f");
  ASSERT_EQ(ds[0].notes.size(), 2u);
  EXPECT_EQ(ds[0].notes[0].message, "'g' refers to 'h' here");
  EXPECT_EQ(fmt::format("{}:{}", ds[0].notes[0].span.line, ds[0].notes[0].span.column), "3:16");
  EXPECT_EQ(ds[0].notes[1].message, "'h' refers to 'f' here");
  EXPECT_EQ(fmt::format("{}:{}", ds[0].notes[1].span.line, ds[0].notes[1].span.column), "4:16");
  auto parsed = parse_string(text, "v.stl");
  ASSERT_TRUE(parsed.ok());
  try {
    (void)build_model(*parsed.file);
    ADD_FAILURE() << "built";
  } catch (const DiagnosticError& e) {
    EXPECT_NE(std::string(e.what()).find("calls itself"), std::string::npos) << e.what();
  }
  // calls without a cycle are fine, in any order
  EXPECT_TRUE(run(base("  param f(t) = g(t) + g(t)\n  param g(t) = 2 * t\n  state { x in [0, 1] nodes 3 }\n"
                       "  dynamics { x' = f(t) }"))
                  .empty());
}

}  // namespace
}  // namespace hjc
