// One wording per message: grammar/messages.hpp is the table of every
// message the front end (grammar, validate, build_model) and the planner
// produce. This test reads the sources and shows that
//  - every id of the table is used (say<msg::id>) in exactly one place;
//  - no two entries of the table, or of the parser's rule messages
//    (grammar/errors.hpp), share a wording;
//  - no error, warning, note or reason in those sources is built from a
//    sentence-like string literal (one that bypasses the table).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const fs::path root = HJC_SOURCE_DIR;

/// The C++ sources of the front end and the planner (and the CLI, which must
/// not reuse their messages either).
std::vector<fs::path> sources() {
  std::vector<fs::path> out;
  for (const char* dir : {"grammar", "compiler", "compiler/model", "compiler/build", "compiler/plan", "compiler/lower", "cli"})
    for (const auto& e : fs::directory_iterator(root / dir))
      if (e.path().extension() == ".cpp" || e.path().extension() == ".hpp") out.push_back(e.path());
  return out;
}

/// Adjacent string literals joined: "a " "b" -> a b.
std::string joined(const std::string& literals) {
  static const std::regex piece(R"re("((?:[^"\\]|\\.)*)")re");
  std::string out;
  for (std::sregex_iterator it(literals.begin(), literals.end(), piece), end; it != end; ++it) out += (*it)[1].str();
  return out;
}

/// id -> wording, from a table of `MACRO(id, "text" "text");` entries.
std::map<std::string, std::string> table(const fs::path& header, const std::string& macro) {
  const std::string text = read(header);
  const std::regex entry(macro + R"re(\((\w+),\s*((?:"(?:[^"\\]|\\.)*"\s*)+)\);)re");
  std::map<std::string, std::string> out;
  for (std::sregex_iterator it(text.begin(), text.end(), entry), end; it != end; ++it)
    out[(*it)[1].str()] = joined((*it)[2].str());
  return out;
}

std::string without_comments(const std::string& s) {
  static const std::regex comment(R"re(//[^\n]*)re");
  // keep string literals intact: "//" inside a literal is rare in these sources, and a
  // literal cut short only makes the check below stricter
  return std::regex_replace(s, comment, "");
}

TEST(Messages, TheTableIsRead) {
  auto msgs = table(root / "grammar/messages.hpp", "HJC_MESSAGE");
  auto rules = table(root / "grammar/errors.hpp", "HJC_ERROR");
  EXPECT_GT(msgs.size(), 100u);
  EXPECT_GT(rules.size(), 30u);
  EXPECT_EQ(msgs.at("undefined_name"), "undefined name '{}'{}");
}

TEST(Messages, EveryIdIsUsedInExactlyOnePlace) {
  std::map<std::string, std::vector<std::string>> uses;
  static const std::regex use(R"re(say<msg::(\w+)>)re");
  for (const auto& p : sources()) {
    if (p.filename() == "messages.hpp") continue;
    const std::string text = without_comments(read(p));
    for (std::sregex_iterator it(text.begin(), text.end(), use), end; it != end; ++it)
      uses[(*it)[1].str()].push_back(fs::relative(p, root).string());
  }
  for (const auto& [id, text] : table(root / "grammar/messages.hpp", "HJC_MESSAGE")) {
    auto it = uses.find(id);
    if (it == uses.end()) {
      ADD_FAILURE() << "msg::" << id << " (\"" << text << "\") is never used: remove it";
      continue;
    }
    EXPECT_EQ(it->second.size(), 1u) << "msg::" << id << " (\"" << text << "\") is produced in "
                                     << it->second.size() << " places, first " << it->second[0]
                                     << ": one place should own it";
    uses.erase(it);
  }
  for (const auto& [id, where] : uses) ADD_FAILURE() << "msg::" << id << " used in " << where[0] << " is not in the table";
}

TEST(Messages, NoTwoEntriesShareAWording) {
  std::map<std::string, std::string> by_text;
  for (const auto* file : {"HJC_MESSAGE", "HJC_ERROR"}) {
    const fs::path header = root / (std::string(file) == "HJC_MESSAGE" ? "grammar/messages.hpp" : "grammar/errors.hpp");
    for (const auto& [id, text] : table(header, file)) {
      auto [it, fresh] = by_text.emplace(text, id);
      EXPECT_TRUE(fresh) << id << " and " << it->second << " have the same wording \"" << text << "\"";
    }
  }
}

// A statement that reports something (error / warning / note / reason /
// internal error) holds no literal of three words or more: its wording is
// in the table.
TEST(Messages, NoWordingBypassesTheTable) {
  static const std::regex report(
      R"re((\berror\(|\bwarning\(|\bfail\(|\bfatal\(|notes\.push_back\(|suggestions\.push_back\(|\.message = |\.why = |logic_error\(|runtime_error\(|invalid_argument\())re");
  static const std::regex literal(R"re("((?:[^"\\]|\\.)*)")re");
  const std::set<std::string> front_end = {"validate.cpp", "build_model.cpp", "reasons.cpp", "planner.cpp",
                                           "slices.cpp",   "memory_chain.cpp", "plan_builder.cpp", "lemma2.cpp",  "solve_block.cpp",
                                           "constant.cpp", "simplify.cpp",     "build_ast.cpp", "parse.cpp",
                                           "validate_internal.hpp", "validate_names.cpp", "validate_expressions.cpp",
                                           "validate_system.cpp", "validate_formulas.cpp", "validate_solve.cpp",
                                           "build_model_internal.hpp", "build_model_expressions.cpp",
                                           "build_model_shapes.cpp", "build_model_formulas.cpp"};
  for (const auto& p : sources()) {
    if (!front_end.count(p.filename().string())) continue;
    const std::string text = without_comments(read(p));
    for (std::sregex_iterator it(text.begin(), text.end(), report), end; it != end; ++it) {
      const std::size_t from = static_cast<std::size_t>(it->position());
      const std::string statement = text.substr(from, text.find(';', from) - from);
      for (std::sregex_iterator l(statement.begin(), statement.end(), literal); l != end; ++l) {
        const std::string s = (*l)[1].str();
        const auto spaces = std::count(s.begin(), s.end(), ' ');
        EXPECT_LT(spaces, 2) << fs::relative(p, root).string() << ": \"" << s
                             << "\" is a wording outside grammar/messages.hpp";
      }
    }
  }
}

}  // namespace
