// Golden AST dumps of every spec in specs/ (tests/grammar/golden/<name>.ast)
// and the round trip print -> parse -> same AST for each of them.
// Regenerate the golden files after an intended change with
//   HJC_UPDATE_GOLDEN=1 ctest -R GrammarGolden
#include "grammar/parse.hpp"
#include "grammar/printer.hpp"
#include "helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

TEST(GrammarSpecs, EveryExampleOfLanguageMdIsInSpecs) {
  // LANGUAGE.md's code blocks are the stable core: each must be a spec file
  // here, byte for byte (outside checks rely on it).
  std::string doc = test::read_text(std::string(HJC_SOURCE_DIR) + "/../shared/design/LANGUAGE.md");
  if (doc.empty()) GTEST_SKIP() << "LANGUAGE.md is not next to the checkout";
  std::vector<std::string> blocks;
  for (std::size_t at = doc.find("```\n"); at != std::string::npos;) {
    std::size_t end = doc.find("```", at + 4);
    if (end == std::string::npos) break;
    blocks.push_back(doc.substr(at + 4, end - at - 4));
    at = doc.find("```\n", end + 3);
  }
  ASSERT_EQ(blocks.size(), test::spec_files().size());
  std::vector<std::string> specs;
  for (const auto& name : test::spec_files()) specs.push_back(test::read_text(test::spec_path(name)));
  for (const auto& block : blocks) {
    EXPECT_NE(std::find(specs.begin(), specs.end(), block), specs.end()) << "not in specs/:\n" << block;
  }
}

}  // namespace
}  // namespace hjc
