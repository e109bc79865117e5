// Golden AST dumps of every spec in specs/ (tests/grammar/golden/<name>.ast)
// and the round trip print -> parse -> same AST for each of them.
// Regenerate the golden files after an intended change with
//   HJC_UPDATE_GOLDEN=1 ctest -R GrammarGolden
#include "grammar/parse.hpp"
#include "grammar/printer.hpp"
#include "helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <cstdlib>
#include <fstream>

namespace hjc {
namespace {

class SpecExample : public ::testing::TestWithParam<std::string> {};

std::string golden_path(const std::string& name) {
  return std::string(HJC_SOURCE_DIR) + "/tests/grammar/golden/" + name + ".ast";
}

TEST_P(SpecExample, GrammarGoldenAstMatches) {
  auto r = parse_file(test::spec_path(GetParam()));
  ASSERT_TRUE(r.ok()) << render(r.diagnostics, r.source.get());
  // The dump names the file; use the path relative to the source tree.
  std::string text = ast::dump(*r.file);
  std::string absolute = test::spec_path(GetParam());
  std::string relative = "specs/" + GetParam() + ".stl";
  if (auto at = text.find(absolute); at != std::string::npos) text.replace(at, absolute.size(), relative);
  if (std::getenv("HJC_UPDATE_GOLDEN") != nullptr) {
    std::ofstream(golden_path(GetParam()), std::ios::binary) << text;
  }
  EXPECT_EQ(text, test::read_text(golden_path(GetParam())))
      << "golden file " << golden_path(GetParam()) << " differs; rerun with HJC_UPDATE_GOLDEN=1 if intended";
}

TEST_P(SpecExample, RoundTripsThroughThePrinter) {
  auto r = parse_file(test::spec_path(GetParam()));
  ASSERT_TRUE(r.ok()) << render(r.diagnostics, r.source.get());
  std::string printed = ast::to_source(*r.file);
  auto again = parse_string(printed, "printed.stl");
  ASSERT_TRUE(again.ok()) << printed << "\n" << render(again.diagnostics, again.source.get());
  EXPECT_EQ(ast::dump(*again.file, {.spans = false}).substr(ast::dump(*again.file, {.spans = false}).find('\n')),
            ast::dump(*r.file, {.spans = false}).substr(ast::dump(*r.file, {.spans = false}).find('\n')))
      << printed;
  // Printing is a fixed point after one round.
  EXPECT_EQ(ast::to_source(*again.file), printed);
}

TEST_P(SpecExample, EveryFormulaRoundTripsOnItsOwn) {
  auto r = parse_file(test::spec_path(GetParam()));
  ASSERT_TRUE(r.ok());
  for (const auto& spec : r.file->specs) {
    std::string printed = ast::to_source(spec.formula);
    auto again = parse_formula(printed);
    ASSERT_TRUE(again.formula.has_value()) << printed;
    EXPECT_EQ(ast::dump(*again.formula, {.spans = false}), ast::dump(spec.formula, {.spans = false})) << printed;
  }
  for (const auto& pred : r.file->preds) {
    std::string printed = ast::to_source(pred.value);
    auto again = parse_expr(printed);
    ASSERT_TRUE(again.expr.has_value()) << printed;
    EXPECT_EQ(ast::dump(*again.expr, {.spans = false}), ast::dump(pred.value, {.spans = false})) << printed;
  }
}

INSTANTIATE_TEST_SUITE_P(Specs, SpecExample, ::testing::ValuesIn(test::spec_files()));

// The whole specs shown in the documentation (fenced blocks that start with
// `system NAME {` line, after comments) are real: each parses without a diagnostic.
TEST(GrammarSpecs, EveryWholeSpecInTheDocsParses) {
  std::size_t checked = 0;
  for (const char* doc_name : {"/docs/language.md", "/README.md"}) {
    const std::string doc = test::read_text(std::string(HJC_SOURCE_DIR) + doc_name);
    ASSERT_FALSE(doc.empty()) << doc_name;
    for (std::size_t at = doc.find("```"); at != std::string::npos;) {
      const std::size_t body = doc.find('\n', at) + 1, end = doc.find("\n```", body);
      if (end == std::string::npos) break;
      const std::string block = doc.substr(body, end + 1 - body);
      at = doc.find("```", end + 4);
      std::size_t first = 0;  // the first line that is not a comment
      while (first < block.size() && block[first] == '#') first = block.find('\n', first) + 1;
      static const std::regex whole_spec(R"(^system [A-Za-z_][A-Za-z0-9_]* \{\n)");
      if (!std::regex_search(block.substr(first), whole_spec)) continue;  // a grammar or a list of words
      auto r = parse_string(block, doc_name);
      EXPECT_TRUE(r.ok()) << doc_name << ":\n" << block << render(r.diagnostics, r.source.get());
      ++checked;
    }
  }
  EXPECT_GE(checked, 2u);  // language.md's first example and README's reach.stl
}

}  // namespace
}  // namespace hjc
