// `hjc check` as a user runs it: exit codes 0 / 1 / 2, summaries, rendered
// diagnostics with file:line:col and a caret, --emit ast.
#include "helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hjc {
namespace {

using test::run_hjc;

std::string temp_spec(const std::string& name, const std::string& text) {
  auto path = std::filesystem::temp_directory_path() / ("hjc_check_" + name);
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

// One summary line per file, then one line per spec with what its solve
// takes (nothing else: no warning).
TEST(CheckCli, ExamplesAreCleanWithOneSummaryLineEach) {
  std::string args = "check";
  for (const auto& name : test::spec_files()) args += " \"" + test::spec_path(name) + "\"";
  auto r = run_hjc(args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("line.stl: system line, 1-D (x), 2 predicates, 3 specs (gra, reach, terminal_only)\n"
                          "  gra: at least 1080 time steps on the 1201 grid (a CFL step of at most 0.00375 s), under "
                          "a second of solving on "),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("system air3d, 3-D (x, y, psi), 1 predicate, 1 spec (avoid)\n  avoid: at least "),
            std::string::npos)
      << r.output;
  std::size_t summaries = 0, specs = 0;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) ++(line.rfind("  ", 0) == 0 ? specs : summaries);
  EXPECT_EQ(summaries, 5u) << r.output;
  EXPECT_EQ(specs, 7u) << r.output;  // air3d 1, drone 1, line 3, patient 1, warehouse 1
}

TEST(CheckCli, SyntaxErrorExitsOneWithCaret) {
  std::string path = temp_spec("syntax.stl", "pred p = x +\nspec s = F p\n");
  auto r = run_hjc("check \"" + path + "\"");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(path + ":1:13: error: expected an operand after '+' or '-'\n  pred p = x +\n              ^"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(path + ":2:12: error: expected a time interval"), std::string::npos) << r.output;
}

TEST(CheckCli, SemanticErrorsAllReported) {
  std::string path = temp_spec("semantic.stl", "system s {\n  state { x in [1, 0] nodes 1 }\n}\npred p = y\n");
  auto r = run_hjc("check \"" + path + "\"");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(":2:11: error: empty range for state 'x'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("2:29: error: state 'x' needs at least 2 nodes"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(":2:11: error: no dynamics for state 'x'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(":4:10: error: undefined name 'y'"), std::string::npos) << r.output;
}

TEST(CheckCli, OneBadFileAmongGoodOnesFailsButChecksAll) {
  std::string bad = temp_spec("bad.stl", "nonsense\n");
  auto r = run_hjc("check \"" + test::spec_path("line") + "\" \"" + bad + "\" \"" + test::spec_path("drone") + "\"");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("system line"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("system drone"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad.stl:1:1: error: expected a statement"), std::string::npos) << r.output;
}

TEST(CheckCli, MissingFileIsADiagnosticNotACrash) {
  auto r = run_hjc("check /nonexistent/spec.stl");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/spec.stl: error: cannot open"), std::string::npos) << r.output;
}

TEST(CheckCli, DirectoryAndBinaryFilesAreDiagnostics) {
  auto dir = run_hjc("check \"" + std::string(HJC_SOURCE_DIR) + "/specs\"");
  EXPECT_EQ(dir.exit_code, 1) << dir.output;
  EXPECT_NE(dir.output.find("is a directory"), std::string::npos) << dir.output;
  auto bin = run_hjc("check \"" + std::string(HJC_EXE) + "\"");
  EXPECT_EQ(bin.exit_code, 1) << bin.output.substr(0, 500);
  EXPECT_NE(bin.output.find(":1:1: error: expected a statement"), std::string::npos) << bin.output.substr(0, 500);
  for (char c : bin.output) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t');
}

// Bytes that are not printable (an escape sequence, bytes that are not
// UTF-8) print as \xNN, never raw; the caret still points at the column.
TEST(CheckCli, NonPrintableBytesAreEscaped) {
  std::string path = temp_spec("bytes.stl", "spec s = \xff\xfe\x1b[31m red\n");
  auto r = run_hjc("check \"" + path + "\"");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("  spec s = \\xff\\xfe\\x1b[31m red\n           ^"), std::string::npos) << r.output;
  for (char c : r.output) {
    auto u = static_cast<unsigned char>(c);
    EXPECT_FALSE((u < 0x20 && c != '\n' && c != '\t') || u >= 0x7f) << "raw byte " << int(u);
  }
}

// A grid too large for the machine is a warning with the estimate at check
// and plan time, not a surprise at compile time.
TEST(CheckCli, HugeGridWarnsWithTheMemoryEstimate) {
  std::string path = temp_spec("huge.stl",
                               "system s {\n  state {\n    x in [-1, 1] nodes 1000000\n    y in [-1, 1] nodes 1000000\n"
                               "  }\n  control u in [-1, 1]\n  dynamics { x' = u\n y' = u }\n}\n"
                               "pred p = 1 - abs(x)\nspec a = G[0,2] p\n");
  for (const char* cmd : {"check", "plan"}) {
    auto r = run_hjc(std::string(cmd) + " \"" + path + "\"");
    EXPECT_EQ(r.exit_code, 0) << cmd << "\n" << r.output;
    // 8 arrays of 10^12 doubles: 6 working (V, the RK buffers, the target r), V(., 0) and V1(., 0),
    // and the constraint p, which reads x only: its 10^6 values; `hjc compile` writes the 40
    // other default snapshots (every 2/40) to the file as they are computed
    EXPECT_NE(r.output.find(":3:5: warning: spec 'a' needs about 50.93 TiB on a 1000000 x 1000000 grid (1 stage), "
                            "more than this machine's memory"),
              std::string::npos)
        << cmd << "\n" << r.output;
  }
}

TEST(CheckCli, UsageErrorsExitTwo) {
  EXPECT_EQ(run_hjc("check").exit_code, 2);
  EXPECT_EQ(run_hjc("check --emit nonsense \"" + test::spec_path("line") + "\"").exit_code, 2);
  EXPECT_EQ(run_hjc("check --no-such-flag x.stl").exit_code, 2);
}

TEST(CheckCli, EmitAstPrintsTheTree) {
  auto r = run_hjc("check --emit ast \"" + test::spec_path("line") + "\"");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("  System line @3:1\n    State x nodes 1201 @4:11\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Spec gra"), std::string::npos) << r.output;
}

TEST(CheckCli, HelpAndVersion) {
  auto h = run_hjc("check --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.output.find("--emit"), std::string::npos) << h.output;
  auto v = run_hjc("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.output.find("hjc "), std::string::npos) << v.output;
}

TEST(CheckCli, NonAffineDynamicsAreReportedByTheModelCheck) {
  std::string path = temp_spec("affine.stl",
                               "system s {\n  state { x in [0, 1] nodes 3 }\n  control u in [0, 1]\n"
                               "  disturbance d in [0, 1]\n  dynamics { x' = u * d }\n}\n");
  auto r = run_hjc("check \"" + path + "\"");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(path + ":5:"), std::string::npos) << r.output;
}

// A bad compute precision is an error at its value, file:line:column.
TEST(CheckCli, BadPrecisionIsPositioned) {
  std::string text = test::read_text(test::spec_path("line"));
  const auto line = std::count(text.begin(), text.end(), '\n') + 2;
  text += "solve {\n  precision quad\n}\n";
  std::string path = temp_spec("precision.stl", text);
  auto r = run_hjc("check \"" + path + "\"");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(path + ":" + std::to_string(line) +
                          ":13: error: precision is 'single' (V computed in float32) or 'double', not 'quad'"),
            std::string::npos)
      << r.output;
}

TEST(CheckCli, WarningsDoNotFail) {
  std::string text = test::read_text(test::spec_path("line"));
  text.replace(text.find("nodes 1201"), 10, "nodes 5");
  auto r = run_hjc("check \"" + temp_spec("warn.stl", text) + "\"");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: state 'x' has 5 nodes, fewer than the 7 the weno5 scheme reads"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("warning: state 'x' has 5", r.output.find("warning: state 'x'") + 1), std::string::npos)
      << "one warning for the three specs\n" << r.output;
}

// A mistyped solve setting is an error at it, with the setting meant (it
// was a warning, and the compile went on without the setting).
TEST(CheckCli, MistypedSolveSettingFailsWithTheSettingMeant) {
  std::string text = test::read_text(test::spec_path("line"));
  const auto line = std::count(text.begin(), text.end(), '\n') + 1;
  text += "solve { threds 2 }\n";
  std::string path = temp_spec("threds.stl", text);
  auto r = run_hjc("check \"" + path + "\"");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(path + ":" + std::to_string(line) +
                          ":9: error: unknown solve setting 'threds' (did you mean 'threads'?)"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace hjc
