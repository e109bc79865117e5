// Robustness: thousands of mutated versions of the example specs (random byte
// edits, insertions, deletions, duplicated chunks, truncations) and
// pathological inputs (10,000 open brackets, huge chains, NUL bytes) must
// each end with success or a diagnostic, quickly: no crash, no hang, no
// exception. Whatever parses must print back to text that parses to the same
// tree, and must survive validate().
//
// The default run does a few thousand inputs; the `slow` test (and
// scripts/sanitize.sh, under AddressSanitizer and UBSan) does many more.
// HJC_FUZZ_ITERATIONS overrides the count.
#include "compiler/build/build_model.hpp"
#include "compiler/build/validate.hpp"
#include "grammar/parse.hpp"
#include "grammar/printer.hpp"
#include "helpers.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace hjc {
namespace {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_UNDEFINED__)
// A hang detector, not a performance bound: generous enough for a loaded
// 2-core CI machine running tests in parallel.
constexpr double kSecondsPerInput = 60.0;  // sanitized code is 10-20x slower
#else
constexpr double kSecondsPerInput = 10.0;
#endif

std::vector<std::string> seeds() {
  std::vector<std::string> out;
  for (const auto& name : test::spec_files()) out.push_back(test::read_text(test::spec_path(name)));
  return out;
}

std::string mutate(const std::string& seed, std::mt19937& rng) {
  static const std::string kInteresting = "()[]{};,'\"#/*!&|<>=-+^.:_0123456789eEGFURXtu \n\t";
  std::string s = seed;
  std::uniform_int_distribution<int> edits(1, 8);
  int n = edits(rng);
  for (int k = 0; k < n && !s.empty(); ++k) {
    std::uniform_int_distribution<std::size_t> pos(0, s.size() - 1);
    std::uniform_int_distribution<int> kind(0, 6);
    std::size_t p = pos(rng);
    switch (kind(rng)) {
      case 0: s[p] = kInteresting[rng() % kInteresting.size()]; break;    // replace with a syntax char
      case 1: s[p] = static_cast<char>(rng() % 256); break;                 // replace with any byte
      case 2: s.insert(p, 1, kInteresting[rng() % kInteresting.size()]); break;
      case 3: s.erase(p, 1 + rng() % 8); break;                             // delete a few bytes
      case 4: {                                                              // duplicate a chunk
        std::size_t len = std::min<std::size_t>(1 + rng() % 40, s.size() - p);
        std::string chunk = s.substr(p, len);
        s.insert(pos(rng), chunk);
        break;
      }
      case 5: s.resize(p); break;                                           // truncate
      default: {                                                             // swap two bytes
        std::size_t q = pos(rng);
        std::swap(s[p], s[q]);
        break;
      }
    }
  }
  return s;
}

/// Parses `text` and checks the invariants; returns false (with a message
/// already reported) on a violation.
void check_input(const std::string& text, const std::string& label) {
  auto start = std::chrono::steady_clock::now();
  ParseResult r = parse_string(text, "fuzz.stl");
  std::string rendered = render(r.diagnostics, r.source.get());
  if (r.ok()) {
    std::vector<Diagnostic> ds = validate(*r.file);
    rendered += render(ds, r.source.get());
    if (!has_errors(ds)) {
      // The typed model must take whatever validate() lets through: a
      // result or diagnostics, never another exception.
      try {
        (void)build_model(*r.file);
      } catch (const DiagnosticError&) {
      } catch (const std::exception& e) {
        FAIL() << label << ": build_model() threw " << e.what() << "\n--- input\n" << text;
      }
    }
    std::string printed = ast::to_source(*r.file);
    ParseResult again = parse_string(printed, "printed.stl");
    ASSERT_TRUE(again.ok()) << label << ": printed text does not parse\n--- input\n"
                            << text << "\n--- printed\n" << printed << "\n" << render(again.diagnostics, again.source.get());
    std::string a = ast::dump(*r.file, {.spans = false}), b = ast::dump(*again.file, {.spans = false});
    ASSERT_EQ(a.substr(a.find('\n')), b.substr(b.find('\n'))) << label << "\n--- input\n" << text;
  } else {
    ASSERT_FALSE(r.diagnostics.empty()) << label;
    for (const auto& d : r.diagnostics) {
      ASSERT_FALSE(d.message.empty()) << label;
      ASSERT_LE(d.span.begin, text.size()) << label;
      ASSERT_GE(d.span.line, 1u) << label << ": " << d.message;
    }
  }
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_LT(seconds, kSecondsPerInput) << label << " took " << seconds << " s";
}

int iterations(int fallback) {
  if (const char* env = std::getenv("HJC_FUZZ_ITERATIONS")) return std::max(1, std::atoi(env));
  return fallback;
}

void fuzz(int count, unsigned seed) {
  auto base = seeds();
  std::mt19937 rng(seed);
  for (int i = 0; i < count; ++i) {
    const std::string& s = base[static_cast<std::size_t>(i) % base.size()];
    std::string text = mutate(s, rng);
    check_input(text, "mutation " + std::to_string(i) + " (seed " + std::to_string(seed) + ")");
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(GrammarRobustness, MutatedExamples) { fuzz(iterations(10000), 20261212u); }

TEST(GrammarRobustness, Truncations) {
  for (const auto& s : seeds()) {
    for (std::size_t n = 0; n <= s.size(); n += 7) {
      check_input(s.substr(0, n), "truncation at " + std::to_string(n));
      if (HasFatalFailure()) return;
    }
  }
}

TEST(GrammarRobustness, PathologicalInputs) {
  const std::vector<std::pair<std::string, std::string>> inputs = {
      {"10000 '('", "spec s = " + std::string(10000, '(')},
      {"10000 '(' bare", std::string(10000, '(')},
      {"10000 '['", "pred p = " + std::string(10000, '[')},
      {"10000 calls", "pred p = " + [] { std::string s; for (int i = 0; i < 10000; ++i) s += "f("; return s; }()},
      {"10000 piecewise", "system s { param w(t) = " + [] { std::string s; for (int i = 0; i < 10000; ++i) s += "piecewise { "; return s; }()},
      {"balanced 10000", "spec s = " + std::string(10000, '(') + "x" + std::string(10000, ')')},
      {"100000 '!'", "spec s = " + std::string(100000, '!') + "x"},
      {"100000 '-'", "pred p = " + std::string(100000, '-') + "x"},
      {"long sum", "pred p = x" + [] { std::string s; for (int i = 0; i < 20000; ++i) s += " + x"; return s; }()},
      {"long until chain", "spec s = x" + [] { std::string s; for (int i = 0; i < 10000; ++i) s += " U[0,1] x"; return s; }()},
      {"long power chain", "pred p = 2" + [] { std::string s; for (int i = 0; i < 20000; ++i) s += "^2"; return s; }()},
      {"huge number", "pred p = " + std::string(100000, '9')},
      {"huge integer", "system s { state { x in [0,1] nodes " + std::string(1000, '9') + " } }"},
      {"huge name", "pred " + std::string(1000000, 'a') + " = x"},
      {"NUL bytes", std::string("pred p = x\0\0\0 + 1", 17)},
      {"unterminated comment", "pred p = x /* " + std::string(10000, '*')},
      {"unterminated string", "solve { output \"" + std::string(10000, 'a')},
      {"only separators", std::string(10000, ';')},
      {"many statements", [] { std::string s; for (int i = 0; i < 5000; ++i) s += "pred p" + std::to_string(i) + " = x\n"; return s; }()},
      {"many errors", [] { std::string s; for (int i = 0; i < 5000; ++i) s += "pred p = +\n"; return s; }()},
      {"binary garbage", [] { std::string s; std::mt19937 g(7); for (int i = 0; i < 100000; ++i) s += static_cast<char>(g() % 256); return s; }()},
  };
  for (const auto& [label, text] : inputs) {
    check_input(text, label);
    if (HasFatalFailure()) return;
  }
}

TEST(GrammarRobustness, DeepNestingSaysNestingTooDeep) {
  auto r = parse_string("spec s = " + std::string(10000, '('), "deep.stl");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_NE(r.diagnostics[0].message.find("nesting too deep"), std::string::npos) << r.diagnostics[0].message;
}

TEST(GrammarRobustness, MutatedFilesThroughTheCli) {
  // A sample through the real executable: exit 0 or 1, never a signal or an
  // internal error.
  auto base = seeds();
  std::mt19937 rng(99);
  auto dir = std::filesystem::temp_directory_path();
  std::string args = "check";
  std::vector<std::string> paths;
  for (int i = 0; i < 40; ++i) {
    auto path = (dir / ("hjc_fuzz_" + std::to_string(i) + ".stl")).string();
    std::ofstream(path, std::ios::binary) << mutate(base[static_cast<std::size_t>(i) % base.size()], rng);
    args += " \"" + path + "\"";
    paths.push_back(path);
  }
  auto r = test::run_hjc(args);
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << "exit " << r.exit_code << "\n" << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  for (const auto& p : paths) std::filesystem::remove(p);
}

// The long run: labelled `slow` (see CMakeLists.txt), excluded by default.
TEST(GrammarRobustnessSlow, ManyMutatedExamples) { fuzz(iterations(300000), 7u); }

}  // namespace
}  // namespace hjc
