// The documentation against the program: every `hjc <command> ... --flag`
// written in README.md and docs/ names a flag that command has.
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// here, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "run.hpp"

#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <set>

using namespace hjc::test;

namespace {

/// (command, flag) -> where it is written, for every hjc command line of the docs.
std::map<std::pair<std::string, std::string>, std::string> documented_flags() {
  std::vector<fs::path> files = {fs::path(HJC_SOURCE_DIR) / "README.md"};
  for (const auto& e : fs::directory_iterator(fs::path(HJC_SOURCE_DIR) / "docs"))
    if (e.path().extension() == ".md") files.push_back(e.path());
  const std::regex command(R"(\bhjc (check|plan|compile|eval|export|bench|monitor|plot|simulate|certify)\b([^`]*))");
  const std::regex flag(R"((^|\s|\()(--[a-z][a-z-]*))");
  std::map<std::pair<std::string, std::string>, std::string> out;
  for (const auto& file : files) {
    std::istringstream in(slurp(file));
    std::string line;
    for (int n = 1; std::getline(in, line); ++n)
      for (std::sregex_iterator c(line.begin(), line.end(), command), end; c != end; ++c) {
        const std::string rest = (*c)[2];
        for (std::sregex_iterator f(rest.begin(), rest.end(), flag); f != end; ++f)
          out.emplace(std::pair{(*c)[1].str(), (*f)[2].str()}, file.filename().string() + ":" + std::to_string(n));
      }
  }
  return out;
}

}  // namespace

TEST(Docs, EveryDocumentedFlagExists) {
  auto dir = scratch_dir("docs_flags");
  std::map<std::string, std::string> help;
  const auto flags = documented_flags();
  ASSERT_GT(flags.size(), 10u);  // the docs do show command lines
  for (const auto& [key, where] : flags) {
    const auto& [cmd, name] = key;
#ifndef HJC_WITH_PLOT
    if (cmd == "plot") continue;  // built without PLplot (-DHJC_PLOT=OFF)
#endif
    if (!help.count(cmd)) help[cmd] = run_hjc(cmd + " --help", dir).out;
    EXPECT_NE(help[cmd].find(name), std::string::npos) << where << ": `hjc " << cmd << "` has no " << name;
  }
}
