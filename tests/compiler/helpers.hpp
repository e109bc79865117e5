#pragma once
// Shared helpers of the compiler tests: spec text -> Model -> Plan, golden files.
#include "compiler/build/build_model.hpp"
#include "compiler/plan/planner.hpp"
#include "grammar/parse.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>
#include <utility>
#include <fstream>
#include <sstream>
#include <string>

namespace hjc::test {

inline std::string source_dir() { return HJC_SOURCE_DIR; }

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Parses and checks `text`; fails the test (with the rendered diagnostics) on error.
inline Model model_of(const std::string& text, const std::string& name = "<test>") {
  auto parsed = parse_string(text, name);
  if (!parsed.ok()) {
    ADD_FAILURE() << render(parsed.diagnostics, parsed.source.get());
    throw std::runtime_error("parse failed");
  }
  try {
    return build_model(*parsed.file);
  } catch (const DiagnosticError& e) {
    ADD_FAILURE() << render(e.diagnostics(), parsed.source.get());
    throw;
  }
}

inline Model model_of_file(const std::string& path) {
  auto parsed = parse_file(path);
  if (!parsed.ok()) {
    ADD_FAILURE() << render(parsed.diagnostics, parsed.source.get());
    throw std::runtime_error("parse failed");
  }
  return build_model(*parsed.file);
}

/// Compares `actual` with the golden file (relative to tests/compiler/golden);
/// HJC_UPDATE_GOLDEN=1 rewrites it instead.
inline void expect_golden(const std::string& name, const std::string& actual) {
  const std::string path = source_dir() + "/tests/compiler/golden/" + name;
  if (const char* u = std::getenv("HJC_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    std::ofstream(path) << actual;
    return;
  }
  std::ifstream in(path);
  ASSERT_TRUE(in.good()) << "missing golden file " << path << " (run with HJC_UPDATE_GOLDEN=1)";
  EXPECT_EQ(read_text(path), actual) << "golden " << name << " differs (HJC_UPDATE_GOLDEN=1 rewrites it)";
}

/// Runs `cmd` (stderr into stdout): its exit status and output.
inline std::pair<int, std::string> run_command(const std::string& cmd) {
  std::string out;
  FILE* f = popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, f)) out.append(buf, n);
  int rc = pclose(f);
  return {WEXITSTATUS(rc), out};
}

}  // namespace hjc::test
