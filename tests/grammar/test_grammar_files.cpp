// Whole spec files: every statement form parses into the expected AST
// fields; syntax errors in statements report message and line:column; error
// recovery reports several errors in one run.
#include "grammar/parse.hpp"
#include "grammar/printer.hpp"
#include "helpers.hpp"

#include <gtest/gtest.h>

namespace hjc {
namespace {

using test::sexpr;

const char* kMinimal = R"(system s { state { x in [0, 1] nodes 11 } dynamics { x' = 1 } })";

ast::SpecFile parse_ok(const std::string& text) {
  auto r = parse_string(text, "test.stl");
  EXPECT_TRUE(r.ok()) << render(r.diagnostics, r.source.get());
  if (!r.ok()) return {};
  return std::move(r).take();
}

TEST(GrammarFiles, MinimalSystemOnOneLine) {
  auto f = parse_ok(kMinimal);
  ASSERT_TRUE(f.system);
  EXPECT_EQ(f.system->name, "s");
  ASSERT_EQ(f.system->states.size(), 1u);
  EXPECT_EQ(f.system->states[0].nodes, 11);
  ASSERT_EQ(f.system->dynamics.size(), 1u);
  EXPECT_EQ(f.system->dynamics[0].state, "x");
}

TEST(GrammarFiles, ResultConvertsToSpecFileOrThrowsItsDiagnostics) {
  ast::SpecFile f = parse_string(kMinimal, "test.stl");
  EXPECT_EQ(f.system->name, "s");
  try {
    ast::SpecFile g = parse_string("system s {", "bad.stl");
    FAIL() << "no exception for a syntax error";
  } catch (const DiagnosticError& e) {
    ASSERT_FALSE(e.diagnostics().empty());
    EXPECT_EQ(e.diagnostics().front().file, "bad.stl");
    EXPECT_EQ(e.diagnostics().front().span.line, 1u);
  }
}

TEST(GrammarFiles, StateAxesSeparatedBySemicolonsOrNewlines) {
  auto f = parse_ok("system s {\n state { a in [0,1] nodes 3; b in [0:2] nodes 4 periodic\n c in [-1, 1] nodes 5 ;; }\n}");
  ASSERT_EQ(f.system->states.size(), 3u);
  EXPECT_FALSE(f.system->states[0].periodic);
  EXPECT_TRUE(f.system->states[1].periodic);
  EXPECT_EQ(sexpr(f.system->states[2].lo), "(neg 1)");
  EXPECT_EQ(f.system->states[2].span.line, 3u);
}

TEST(GrammarFiles, ParamsConstantsAndFunctionsOfTime) {
  auto f = parse_ok("system s {\n param a = 0.5, b = 2 * pi\n param w(t) = piecewise { 1 on [0,2); 0 on [2,4] }\n}");
  ASSERT_EQ(f.system->params.size(), 3u);
  EXPECT_EQ(f.system->params[1].name, "b");
  EXPECT_EQ(sexpr(f.system->params[1].value), "(* 2 pi)");
  EXPECT_EQ(f.system->params[2].params, std::vector<std::string>{"t"});
  EXPECT_EQ(f.system->params[2].value.pieces.size(), 2u);
}

TEST(GrammarFiles, InputSetsAllForms) {
  auto f = parse_ok(R"(system s {
  control u[2] in ball(center = 0, radius = 1)
  control v[2] in ball([1, 2], 0.5)
  control w in [-1, 1]
  disturbance d[2] in box([-1.1, -1.1], [2.0, 2.0])
  disturbance e[2] in box(hi = 1, lo = -1)
})");
  const auto& in = f.system->inputs;
  ASSERT_EQ(in.size(), 5u);
  EXPECT_EQ(in[0].set.kind, ast::InputSet::Kind::ball);
  EXPECT_EQ(*in[0].size, 2);
  EXPECT_EQ(sexpr(in[0].set.radius), "1");
  EXPECT_EQ(sexpr(in[1].set.center), "[ 1 2 ]");
  EXPECT_EQ(in[2].set.kind, ast::InputSet::Kind::interval);
  EXPECT_FALSE(in[2].size.has_value());
  EXPECT_EQ(in[3].role, ast::InputRole::disturbance);
  EXPECT_EQ(in[3].set.kind, ast::InputSet::Kind::box);
  EXPECT_EQ(sexpr(in[4].set.lo), "(neg 1)");  // named arguments in any order
  EXPECT_EQ(sexpr(in[4].set.hi), "1");
}

TEST(GrammarFiles, DefinitionsSpecsAndSolve) {
  auto f = parse_ok(R"(
let r = 2
pred p = x - r ; pred q = x < 1
spec a = F[0,1] p; spec b = p U[0:2] q
solve a {
  scheme weno5 rk3 cfl 0.5
  output "out.h5" at 0, 0.5, 1
  threads 4
}
solve { scheme eno2; cfl 0.9 }
)");
  EXPECT_EQ(f.lets.size(), 1u);
  ASSERT_EQ(f.preds.size(), 2u);
  EXPECT_EQ(sexpr(f.preds[1].value), "(< x 1)");
  ASSERT_EQ(f.specs.size(), 2u);
  EXPECT_EQ(sexpr(f.specs[1].formula), "(U[0,2] p q)");
  ASSERT_EQ(f.solves.size(), 2u);
  const auto& s = f.solves[0];
  EXPECT_EQ(s.spec, "a");
  EXPECT_EQ(s.scheme, "weno5");
  EXPECT_EQ(s.integrator, "rk3");
  EXPECT_EQ(*s.cfl, 0.5);
  ASSERT_EQ(s.outputs.size(), 1u);
  EXPECT_EQ(s.outputs[0].path, "out.h5");
  EXPECT_EQ(s.outputs[0].times.size(), 3u);
  ASSERT_EQ(s.settings.size(), 1u);
  EXPECT_EQ(s.settings[0].key, "threads");
  EXPECT_EQ(s.settings[0].value, "4");
  EXPECT_TRUE(f.solves[1].spec.empty());
  EXPECT_EQ(*f.solves[1].cfl, 0.9);
}

// `every DT` is the other form of an output's times; `every` stays a usable
// name everywhere else (it is not reserved), and a later clause of the form
// replaces nothing in the grammar: both are kept, in order.
TEST(GrammarFiles, OutputEveryStoreAndPrecision) {
  auto f = parse_ok(R"(
let every = 2
solve {
  output "a.h5" every 0.25
  output "b.h5" every every / 40
  output "c.h5"
  store single
  precision double
}
)");
  ASSERT_EQ(f.solves.size(), 1u);
  const auto& o = f.solves[0].outputs;
  ASSERT_EQ(o.size(), 3u);
  ASSERT_TRUE(o[0].every.has_value());
  EXPECT_EQ(sexpr(*o[0].every), "0.25");
  EXPECT_TRUE(o[0].times.empty());
  ASSERT_TRUE(o[1].every.has_value());
  EXPECT_EQ(sexpr(*o[1].every), "(/ every 40)");
  EXPECT_EQ(o[1].every->span.line, 5u);
  EXPECT_EQ(o[1].every->span.column, 23u);
  EXPECT_FALSE(o[2].every.has_value());
  ASSERT_EQ(f.solves[0].settings.size(), 2u);
  EXPECT_EQ(f.solves[0].settings[0].key, "store");
  EXPECT_EQ(f.solves[0].settings[0].value, "single");
  EXPECT_EQ(f.solves[0].settings[1].key, "precision");
  EXPECT_EQ(f.solves[0].settings[1].value, "double");
  EXPECT_EQ(f.solves[0].settings[1].value_span.line, 8u);
  EXPECT_EQ(f.solves[0].settings[1].value_span.column, 13u);
  // the printer writes it back
  const std::string printed = ast::to_source(f);
  EXPECT_NE(printed.find("output \"a.h5\" every 0.25"), std::string::npos) << printed;
  EXPECT_NE(printed.find("precision double"), std::string::npos) << printed;
}

TEST(GrammarFiles, CommentsEverywhere) {
  auto f = parse_ok("# head\nsystem /* inline */ s { // tail\n state { x in [0,1] nodes 2 } # more\n}\n/* block\n over lines */ pred p = x");
  EXPECT_EQ(f.preds.size(), 1u);
  EXPECT_EQ(f.preds[0].span.line, 6u);
}

TEST(GrammarFiles, EmptyFileAndOnlyComments) {
  EXPECT_TRUE(parse_string("").ok());
  EXPECT_TRUE(parse_string("# nothing\n// here\n/* at all */ ;;").ok());
}

TEST(GrammarFiles, CrLfLineEndings) {
  auto f = parse_ok("pred p = x\r\nspec s = F[0,1] p\r\n");
  EXPECT_EQ(f.specs.at(0).span.line, 2u);
}

struct BadFile {
  const char* text;
  std::size_t line;
  std::size_t column;
  const char* message;
};

// clang-format off
const BadFile kBadFiles[] = {
    {"sistem s {}", 1, 1, "expected a statement: 'system', 'let', 'pred', 'spec' or 'solve'"},
    {"pred p = x\npred q = x\nspec s = p Until[0,6] q", 3, 12, "unknown temporal operator 'Until' (did you mean 'until'?)"},
    {"spec s = Always [0,6] q", 1, 10, "unknown temporal operator 'Always' (did you mean 'always'?)"},
    {"% a comment\npred p = x", 1, 1, "'%' is neither an operator nor a comment: comments start with '#'"},
    {"system s {\n  % the states\n  state { x in [0,1] nodes 3 }\n}", 2, 3, "'%' is neither an operator nor a comment"},
    {"system {", 1, 8, "expected a name"},
    {"system s", 1, 9, "expected '{'"},
    {"system s { state { x [0,1] nodes 3 } }", 1, 22, "expected 'in' after the name"},
    {"system s { state { x in 0, 1 nodes 3 } }", 1, 25, "expected bounds '[lo, hi]'"},
    {"system s { state { x in [0,1] 3 } }", 1, 31, "expected 'nodes'"},
    {"system s { state { x in [0,1] nodes 3.5 } }", 1, 37, "expected an integer node count, not '3.5'"},
    {"system s { state { x in [0,1] nodes 0.25 } }", 1, 37,
     "expected an integer node count, not '0.25': 'nodes' is how many grid nodes the axis has, not their spacing "
     "(e.g. nodes 101)"},
    {"system s { state { x in [0,1] nodes .5 } }", 1, 37, "expected an integer node count, not '.5'"},
    // a missing 'nodes' is reported on its line, not at the start of the next one
    {"system s {\n  state {\n    x in [-1, 1]\n    y in [-1, 1] nodes 3\n  }\n}", 3, 17, "expected 'nodes'"},
    {"system s {\n  state {\n    x in [-1, 1]   # across\n\n    y in [-1, 1] nodes 3\n  }\n}", 3, 17,
     "expected 'nodes'"},
    {"system s {\n  state {\n    x in [-1, 1]\n  }\n}", 3, 17, "expected 'nodes'"},
    {"system s { state { x in [0,1] nodes } }", 1, 37, "expected an integer"},
    {"system s { state { x in [0 1] nodes 3 } }", 1, 28, "expected ',' or ':'"},
    {"system s { state { x in [0,1] nodes 3 ", 1, 38, "closing 'state'"},
    {"system s { states { } }", 1, 12, "expected 'state', 'param', 'control', 'disturbance', 'dynamics' or '}'"},
    {"system s { control u in }", 1, 25, "expected a set"},
    {"system s { control u in norm(x) }", 1, 25, "expected a set: box(lo, hi), ball(center, radius)"},
    {"system s { control u in [0, 1, 2] }", 1, 25, "an interval set has two bounds"},
    {"system s { control u[2] in ball(0) }", 1, 28, "'ball' takes two arguments"},
    {"system s { control u[2] in ball(centre = 0, radius = 1) }", 1, 42, "'ball' has no argument 'centre'"},
    {"system s { control u[] in [0,1] }", 1, 22, "expected an integer"},
    {"system s { dynamics { x = 1 } }", 1, 25, "expected ' after the state name"},
    {"system s { dynamics { x' 1 } }", 1, 26, "expected '='"},
    {"system s { dynamics { x' = } }", 1, 28, "expected an expression or formula"},
    {"system s { dynamics { x' = u & d } }", 1, 28, "a formula cannot be used on the right of a dynamics equation"},
    {"system s { param = 1 }", 1, 18, "expected a parameter definition"},
    {"system s { param a = 1, }", 1, 25, "expected a parameter definition"},
    {"system s { param f(1) = 1 }", 1, 20, "expected a parameter name"},
    {"let = 1", 1, 5, "expected a name"},
    {"let a 1", 1, 7, "expected '='"},
    {"pred p = a & b", 1, 10, "a formula cannot be used as a predicate"},
    {"spec s =", 1, 9, "expected an expression or formula"},
    {"spec s = F[0,1]", 1, 16, "expected a formula after the prefix operator"},
    {"solve { output out.h5 }", 1, 16, "expected a file name in double quotes"},
    {"solve { output \"out.h5 }", 1, 16, "unterminated string"},
    {"solve { cfl }", 1, 13, "expected a number"},
    {"solve { scheme }", 1, 16, "expected a spatial scheme name"},
    {"solve { threads }", 1, 17, "expected a value for the setting"},
    {"solve { output \"a.h5\" at }", 1, 26, "expected an output time"},
    {"solve { output \"a.h5\" every }", 1, 29, "expected the time between snapshots after 'every'"},
    {"solve { + }", 1, 9, "closing 'solve'"},
    {"system a { }\nsystem b { }", 2, 8, "a spec file describes one system"},
    {"pred p = x\n\n  /* open", 3, 3, "unterminated comment"},
    {"pred p = x ==\n 1", 1, 12, "equality is not a robust predicate"},
};
// clang-format on

class RejectFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(RejectFile, ReportsMessageAtPosition) {
  const BadFile& c = GetParam();
  auto r = parse_string(c.text, "bad.stl");
  ASSERT_FALSE(r.ok()) << c.text;
  ASSERT_FALSE(r.diagnostics.empty());
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.file, "bad.stl");
  EXPECT_NE(d.message.find(c.message), std::string::npos) << c.text << "\n  got: " << d.message;
  EXPECT_EQ(d.span.line, c.line) << c.text << ": " << d.message;
  EXPECT_EQ(d.span.column, c.column) << c.text << ": " << d.message;
}

INSTANTIATE_TEST_SUITE_P(Table, RejectFile, ::testing::ValuesIn(kBadFiles));

TEST(GrammarFiles, RecoversAtTheNextStatement) {
  auto r = parse_string("pred a = x +\npred b = y\nspec s = F p\nspec ok = F[0,1] b\nlet = 3\n", "r.stl");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics.size(), 3u) << render(r.diagnostics, r.source.get());
  EXPECT_EQ(r.diagnostics[0].span.line, 1u);
  EXPECT_EQ(r.diagnostics[1].span.line, 3u);
  EXPECT_EQ(r.diagnostics[2].span.line, 5u);
}

TEST(GrammarFiles, RenderedDiagnosticHasCaretUnderTheSpot) {
  auto r = parse_string("pred p = x +\n", "caret.stl");
  ASSERT_FALSE(r.ok());
  std::string text = render(r.diagnostics, r.source.get());
  EXPECT_EQ(text, "caret.stl:1:13: error: expected an operand after '+' or '-'\n  pred p = x +\n              ^\n");
}

TEST(GrammarFiles, LongLinesAndControlBytesRenderReadably) {
  std::string text = "pred p = " + std::string(300, 'x') + " +";
  auto r = parse_string(text, "long.stl");
  ASSERT_FALSE(r.ok());
  std::string out = render(r.diagnostics, r.source.get());
  EXPECT_EQ(out, "long.stl:1:312: error: expected an operand after '+' or '-'\n  ..." + std::string(78, 'x') + " +\n" +
                     std::string(2 + 3 + 80, ' ') + "^\n");
  auto bin = parse_string(std::string("\x01\x02 pred", 7), "bin.stl");
  ASSERT_FALSE(bin.ok());
  EXPECT_EQ(render(bin.diagnostics, bin.source.get()),
            "bin.stl:1:1: error: expected a statement: 'system', 'let', 'pred', 'spec' or 'solve'\n  \\x01\\x02 pred\n  ^\n");
}

TEST(GrammarFiles, TakeThrowsDiagnosticError) {
  auto r = parse_string("oops", "t.stl");
  EXPECT_THROW((void)std::move(r).take(), DiagnosticError);
}

TEST(GrammarFiles, UnreadableFileIsADiagnostic) {
  auto r = parse_file("/nonexistent/dir/x.stl");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_NE(r.diagnostics[0].message.find("cannot open"), std::string::npos);
}

// A setting whose value is a string that is neither a name nor a number is
// printed quoted, so the printed text parses back to the same tree (the
// mutation test found `ouaput "drone.h5"` printed as `ouaput drone.h5`).
TEST(GrammarFiles, StringSettingsPrintQuoted) {
  auto f = parse_ok("system s { state { x in [0,1] nodes 2 } }\nsolve { label \"a b.h5\"; name \"weno5\"; n 3; k 0.5 }\n");
  const std::string printed = ast::to_source(f);
  EXPECT_NE(printed.find("label \"a b.h5\""), std::string::npos) << printed;
  EXPECT_NE(printed.find("name weno5"), std::string::npos) << printed;
  EXPECT_NE(printed.find("n 3"), std::string::npos) << printed;
  EXPECT_NE(printed.find("k 0.5"), std::string::npos) << printed;
  auto again = parse_string(printed, "printed.stl");
  ASSERT_TRUE(again.ok()) << printed;
  ASSERT_EQ(again.file->solves[0].settings.size(), 4u);
  EXPECT_EQ(again.file->solves[0].settings[0].value, "a b.h5");
}

}  // namespace
}  // namespace hjc

