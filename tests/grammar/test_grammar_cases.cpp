// Table tests of the grammar: formulas and expressions that parse (with the
// tree they must give, fully parenthesised), and inputs that must be rejected
// (with the message and the line:column of the error). Every accepted case
// also round-trips: to_source() parses back to the same tree.
#include "grammar/errors.hpp"
#include "grammar/parse.hpp"
#include "grammar/printer.hpp"
#include "grammar/rules.hpp"
#include "helpers.hpp"

#include <gtest/gtest.h>
#include <tao/pegtl/contrib/analyze.hpp>

namespace hjc {
namespace {

using test::sexpr;

TEST(Grammar, AnalyzeFindsNoInfiniteLoops) {
  EXPECT_EQ(tao::pegtl::analyze<grammar::rules::file>(1), 0u);
  EXPECT_EQ(tao::pegtl::analyze<grammar::rules::formula_only>(1), 0u);
}

struct Accept {
  const char* text;
  const char* tree;
};

// clang-format off
const Accept kFormulas[] = {
    // atoms and comparisons
    {"p", "p"},
    {"x > 0", "(> x 0)"},
    {"x >= 0", "(>= x 0)"},
    {"x < 1", "(< x 1)"},
    {"x <= 1", "(<= x 1)"},
    {"1 - abs(x)", "(- 1 (abs x))"},
    {"true", "true"},
    {"false | p", "(| false p)"},
    // precedence: unary < U/R < & < | < ->
    {"a | b & c", "(| a (& b c))"},
    {"a & b | c", "(| (& a b) c)"},
    {"a -> b -> c", "(-> a (-> b c))"},
    {"a -> b | c", "(-> a (| b c))"},
    {"a | b -> c", "(-> (| a b) c)"},
    {"!G[0,1] a U[0,2] b", "(U[0,2] (! (G[0,1] a)) b)"},
    {"!a & b", "(& (! a) b)"},
    {"!(a & b)", "(! (& a b))"},
    {"a U[0,1] b & c", "(& (U[0,1] a b) c)"},
    {"a & b U[0,1] c", "(& a (U[0,1] b c))"},
    {"F[0,4] target | F[4,4] terminal", "(| (F[0,4] target) (F[4,4] terminal))"},
    {"G[0,1] x > 0", "(G[0,1] (> x 0))"},
    {"!x > 0", "(! (> x 0))"},
    // associativity
    {"a & b & c", "(& (& a b) c)"},
    {"a | b | c", "(| (| a b) c)"},
    {"a U[0,1] b U[0,2] c", "(U[0,1] a (U[0,2] b c))"},
    {"a R[0,1] b U[0,2] c", "(R[0,1] a (U[0,2] b c))"},
    {"(a U[0,1] b) U[0,2] c", "(U[0,2] (U[0,1] a b) c)"},
    {"!!a", "(! (! a))"},
    {"G[0,1] F[2,3] a", "(G[0,1] (F[2,3] a))"},
    // word forms
    {"always[0,1] eventually[2,3] p", "(G[0,1] (F[2,3] p))"},
    {"not a and b or c implies d", "(-> (| (& (! a) b) c) d)"},
    {"a until[0,1] b", "(U[0,1] a b)"},
    {"a release[0,1] b", "(R[0,1] a b)"},
    {"a && b || c", "(| (& a b) c)"},
    // interval separators and bounds
    {"F[0:4] p", "(F[0,4] p)"},
    {"F[ 0 , 4 ] p", "(F[0,4] p)"},
    {"G[0, 2.8] far", "(G[0,2.8] far)"},
    {"F[1 + 1, 2 * pi] p", "(F[(+ 1 1),(* 2 pi)] p)"},
    // parentheses anywhere
    {"((0 + 0) + 0) >= 0", "(>= (+ (+ 0 0) 0) 0)"},
    {"(((p)))", "p"},
    {"(a | b) & c", "(& (| a b) c)"},
    {"((a)) U[0,1] ((b))", "(U[0,1] a b)"},
    {"(x) > (0)", "(> x 0)"},
    {"(in_range U[0,10] pad) | G[0,10] in_range", "(| (U[0,10] in_range pad) (G[0,10] in_range))"},
    // arithmetic
    {"a - b - c", "(- (- a b) c)"},
    {"a - (b - c)", "(- a (- b c))"},
    {"a / b * c", "(* (/ a b) c)"},
    {"a + b * c", "(+ a (* b c))"},
    {"-x^2", "(neg (^ x 2))"},
    {"x^y^z", "(^ x (^ y z))"},
    {"2^-3^2", "(^ 2 (neg (^ 3 2)))"},
    {"(-2)^2", "(^ (neg 2) 2)"},
    {"- -x", "(neg (neg x))"},
    {"a * -b", "(* a (neg b))"},
    {"1.5e-3 + .5 + 2.", "(+ (+ 0.0015 0.5) 2)"},
    {"u[0] + d[1]", "(+ u[0] d[1])"},
    {"norm(ax - bx, ay - by) - 0.5", "(- (norm (- ax bx) (- ay by)) 0.5)"},
    {"min(a, b, c)", "(min a b c)"},
    {"omega(t) * u[0]", "(* (omega t) u[0])"},
    {"sdf(union(box([-1, 5], [6, 6]), ball([0, 0], 1)))",
     "(sdf (union (box [ (neg 1) 5 ] [ 6 6 ]) (ball [ 0 0 ] 1)))"},
    {"ball(center = 0, radius = 1)", "(ball center=0 radius=1)"},
    {"polygon([[0, 0], [1, 0], [0, 1]])", "(polygon [ [ 0 0 ] [ 1 0 ] [ 0 1 ] ])"},
    {"piecewise { 1 on [0,2); 0 on [2,4] }", "(piecewise (1 [0 2)) (0 [2 4]))"},
    {"piecewise { -1 on (0, 1] \n 2 on (1, 3) }", "(piecewise ((neg 1) (0 1]) (2 (1 3)))"},
    // comments and white space
    {"a /* inline */ & b", "(& a b)"},
    {"a & # to the end of the line\n b", "(& a b)"},
    {"a & // to the end of the line\n b", "(& a b)"},
    {"\n\t a\n&\n b \n", "(& a b)"},
};
// clang-format on

class AcceptFormula : public ::testing::TestWithParam<Accept> {};

TEST_P(AcceptFormula, ParsesToTreeAndRoundTrips) {
  const Accept& c = GetParam();
  auto r = parse_formula(c.text);
  ASSERT_TRUE(r.formula.has_value()) << c.text << "\n" << render(r.diagnostics, r.source.get());
  EXPECT_EQ(sexpr(*r.formula), c.tree) << c.text;
  // Round trip: print, parse again, same tree.
  std::string printed = ast::to_source(*r.formula);
  auto again = parse_formula(printed);
  ASSERT_TRUE(again.formula.has_value()) << printed << "\n" << render(again.diagnostics, again.source.get());
  EXPECT_EQ(ast::dump(*again.formula, {.spans = false}), ast::dump(*r.formula, {.spans = false})) << printed;
}

INSTANTIATE_TEST_SUITE_P(Table, AcceptFormula, ::testing::ValuesIn(kFormulas));

struct Reject {
  const char* text;
  std::size_t line;
  std::size_t column;
  const char* message;  // a substring of the message
};

// clang-format off
const Reject kBadFormulas[] = {
    // operators hjc recognises but does not compile
    {"once[0,1] a", 1, 1, "past-time operator 'once' is not supported"},
    {"historically[0,1] a", 1, 1, "'historically' is not supported"},
    {"a since[0,1] b", 1, 3, "'since' is not supported"},
    {"X a", 1, 1, "'next' (X) is not supported"},
    {"next a", 1, 1, "'next' (X) is not supported"},
    {"prev a", 1, 1, "'prev' is not supported"},
    {"rise(a)", 1, 1, "'rise' and 'fall' are not supported"},
    {"a & fall(b)", 1, 5, "'rise' and 'fall' are not supported"},
    {"F[0, inf a", 1, 10, "expected ')' closing the unbounded interval [a, inf)"},
    {"G[inf, 2] a", 1, 3, "expected"},
    {"F a", 1, 3, "expected a time interval '[a, b]'"},
    {"a U b", 1, 5, "expected a time interval '[a, b]'"},
    {"F[0,1) a", 1, 6, "temporal intervals are closed"},
    {"x == 1", 1, 3, "equality is not a robust predicate"},
    {"x != 1", 1, 3, "equality is not a robust predicate"},
    {"a <-> b", 1, 3, "'<->' (equivalence) is not supported"},
    {"0 < x < 1", 1, 7, "chained comparisons are not supported"},
    // what was expected
    {"(a", 1, 3, "expected ')'"},
    {"(a | b", 1, 7, "expected ')'"},
    {"a +", 1, 4, "expected an operand after '+' or '-'"},
    {"a *", 1, 4, "expected an operand after '*' or '/'"},
    {"a ->", 1, 5, "expected a formula after '->'"},
    {"a |", 1, 4, "expected a formula after '|'"},
    {"a &", 1, 4, "expected a formula after '&'"},
    {"a U[0,1]", 1, 9, "expected a formula after the binary temporal operator"},
    {"G[0,1]", 1, 7, "expected a formula after the prefix operator"},
    {"!", 1, 2, "expected a formula after the prefix operator"},
    {"F[0 4] a", 1, 5, "expected ',' or ':' between the two bounds"},
    {"F[0, 4 a", 1, 8, "expected ']' closing the interval"},
    {"F[, 4] a", 1, 3, "expected an arithmetic expression"},
    {"a b", 1, 3, "expected an operator or the end of the input"},
    {"f(a, )", 1, 6, "expected a function argument after ','"},
    {"f(a b)", 1, 5, "expected ',' or ')' in the argument list"},
    {"u[0", 1, 4, "expected ']' closing the index"},
    // a mistyped temporal operator reads as an index: say what was meant
    {"Always[0,2] p", 1, 1, "unknown temporal operator 'Always' (did you mean 'always'?)"},
    {"eventualy[0,2] p", 1, 1, "unknown temporal operator 'eventualy' (did you mean 'eventually'?)"},
    {"g[0,2] p", 1, 1, "unknown temporal operator 'g' (did you mean 'G'?)"},
    {"a & untill[0: 2] p", 1, 5, "unknown temporal operator 'untill' (did you mean 'until'?)"},
    {"foo[0, 2] p", 1, 1, "'foo[' starts an index, which takes one number; a time interval"},
    // an operator in another case, or its long form mistyped, where the formula has ended
    {"p Until[0,6] q", 1, 3, "unknown temporal operator 'Until' (did you mean 'until'?)"},
    {"p UNTIL [0, 6] q", 1, 3, "unknown temporal operator 'UNTIL' (did you mean 'until'?)"},
    {"p Release q", 1, 3, "unknown temporal operator 'Release' (did you mean 'release'?)"},
    {"p u[0,6] q", 1, 3, "unknown temporal operator 'u' (did you mean 'U'?)"},
    {"p untl [0,6] q", 1, 3, "unknown temporal operator 'untl' (did you mean 'until'?)"},
    {"Eventually [0,2] p", 1, 1, "unknown temporal operator 'Eventually' (did you mean 'eventually'?)"},
    {"(a ALWAYS[0,1] b)", 1, 4, "unknown temporal operator 'ALWAYS' (did you mean 'always'?)"},
    // '%' is no comment
    {"a % b", 1, 3, "'%' is neither an operator nor a comment: comments start with '#' (or '//', or '/*' and end with '*/')"},
    {"[1, 2", 1, 6, "expected ']'"},
    {"2^", 1, 3, "expected a number, a name or a parenthesised expression"},
    {"a /* never closed", 1, 3, "unterminated comment"},
    {"piecewise { 1 [0, 1) }", 1, 15, "expected 'on'"},
    {"piecewise { 1 on 0, 1 }", 1, 18, "expected '[' or '('"},
    {"piecewise { 1 on [0, 1 }", 1, 24, "expected ']' or ')'"},
    // formulas where numbers belong
    {"true + 1", 1, 1, "a formula cannot be used as an operand of arithmetic"},
    {"(a & b) * 2", 1, 2, "a formula cannot be used as an operand of arithmetic"},
    {"F[0, G[0,1] a] b", 1, 6, "expected an arithmetic expression"},
    {"F[0, (G[0,1] a)] b", 1, 7, "a formula cannot be used as an interval bound"},
    {"1e400 > x", 1, 1, "out of range"},
    // keywords are not names
    {"G > 0", 1, 3, "expected a time interval"},
    {"spec & a", 1, 1, "expected a formula"},
    // line and column on later lines
    {"a &\n\n   (b |\n    c", 4, 6, "expected ')'"},
    // nesting
    {"((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((x", 1, 101, "nesting too deep"},
};
// clang-format on

class RejectFormula : public ::testing::TestWithParam<Reject> {};

TEST_P(RejectFormula, ReportsMessageAtPosition) {
  const Reject& c = GetParam();
  auto r = parse_formula(c.text);
  ASSERT_FALSE(r.formula.has_value()) << c.text << " => " << sexpr(*r.formula);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_NE(d.message.find(c.message), std::string::npos) << c.text << "\n  got: " << d.message;
  EXPECT_EQ(d.span.line, c.line) << c.text << ": " << d.message;
  EXPECT_EQ(d.span.column, c.column) << c.text << ": " << d.message;
}

INSTANTIATE_TEST_SUITE_P(Table, RejectFormula, ::testing::ValuesIn(kBadFormulas));

TEST(Grammar, DeepButLegalNestingParses) {
  std::string text = std::string(90, '(') + "x" + std::string(90, ')') + " > 0";
  auto r = parse_formula(text);
  ASSERT_TRUE(r.formula.has_value()) << render(r.diagnostics, r.source.get());
  EXPECT_EQ(sexpr(*r.formula), "(> x 0)");
}

TEST(Grammar, LongOperatorChainsAreRejectedNotOverflowed) {
  for (const std::string& text : {std::string(100000, '!') + "a", std::string(100000, '-') + "x"}) {
    auto r = parse_formula(text);
    ASSERT_FALSE(r.formula.has_value());
    ASSERT_EQ(r.diagnostics.size(), 1u);
    EXPECT_NE(r.diagnostics[0].message.find("nested too deeply"), std::string::npos) << r.diagnostics[0].message;
  }
}

TEST(Grammar, SpansPointAtTheSubformula) {
  auto r = parse_formula("a |\n  G[0,1] (x > 0)");
  ASSERT_TRUE(r.formula.has_value());
  const auto& g = r.formula->args.at(1);
  EXPECT_EQ(g.span.line, 2u);
  EXPECT_EQ(g.span.column, 3u);
  EXPECT_EQ(g.op_span.column, 3u);
  const auto& atom = g.args.at(0);
  EXPECT_EQ(atom.span.column, 11u);  // inside the parentheses
  EXPECT_EQ(atom.atom.span.begin, 14u);
  EXPECT_EQ(atom.atom.span.end, 19u);
}

}  // namespace
}  // namespace hjc
