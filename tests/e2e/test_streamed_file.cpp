// A solve that writes its value file as it goes (SolveOptions::output_file,
// what `hjc compile` does): the file holds the same datasets, bit for bit,
// as one saved after an in-memory solve, in both precisions; the solver
// keeps no snapshot (its memory estimate counts none, the Solution holds
// V(., 0) and says where the rest is); a stopped or failed solve leaves no
// file and an older one intact.
#pragma GCC diagnostic ignored "-Wrestrict"  // GCC PR 105651, as in test_snapshots.cpp

#include "run.hpp"

#include "hjc/hjc.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

using namespace hjc::test;
namespace fs = std::filesystem;

namespace {

/// Two stages solved one after the other (the second's terminal is the
/// first's value), snapshots every 0.25.
const char* const kSpec = R"(
system plane {
  state { x in [-2, 2] nodes 41
          y in [-2, 2] nodes 31 }
  control u in [-1, 1]
  disturbance d in [-0.2, 0.2]
  dynamics { x' = u + d
             y' = 0.5 * u - 0.3 * y }
}
pred goal  = 0.4 - norm(x - 1, y)
pred goal2 = 0.3 - norm(x + 1, y - 0.5)
pred safe  = 1.8 - abs(y)
spec s = (safe U[0,2] goal) | (safe U[0,1] goal2)
)";

hjc::Model model_of(const std::string& text) { return hjc::build_model(hjc::parse_string(text).take()); }

hjc::SolveOptions options(bool single) {
  hjc::SolveOptions o;
  o.threads = 2;
  o.output_every = 0.25;
  if (single) {
    o.precision = hjc::rt::Precision::float32;
    o.single_precision = true;
  }
  return o;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_same_files(const std::string& a_path, const std::string& b_path) {
  const auto a = hjc::rt::read_value_file(a_path), b = hjc::rt::read_value_file(b_path);
  EXPECT_TRUE(same_bits(a.answer.values, b.answer.values));
  ASSERT_EQ(a.stages.size(), b.stages.size());
  for (std::size_t i = 0; i < a.stages.size(); ++i) {
    ASSERT_EQ(a.stages[i].snapshots.size(), b.stages[i].snapshots.size()) << "stage " << i;
    for (std::size_t j = 0; j < a.stages[i].snapshots.size(); ++j) {
      EXPECT_EQ(a.stages[i].snapshots[j].time, b.stages[i].snapshots[j].time);
      EXPECT_TRUE(same_bits(a.stages[i].snapshots[j].values, b.stages[i].snapshots[j].values))
          << "stage " << i << " at t = " << a.stages[i].snapshots[j].time;
    }
  }
  EXPECT_EQ(a.times(), b.times());
  EXPECT_EQ(a.plan_json, b.plan_json);
  EXPECT_EQ(a.settings_json, b.settings_json);
}

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(StreamedFile, HoldsTheSameDatasetsAsAFileSavedAfterTheSolve) {
  const auto dir = scratch_dir("streamed_same");
  const auto model = model_of(kSpec);
  const auto plan = hjc::plan(model, "s");
  ASSERT_EQ(plan.stages.size(), 2u);
  for (bool single : {false, true}) {
    SCOPED_TRACE(single ? "single" : "double");
    const std::string saved = (dir / "saved.h5").string(), streamed = (dir / "streamed.h5").string();
    const auto kept = hjc::solve(model, plan, options(single));
    kept.save(saved);
    auto o = options(single);
    o.output_file = streamed;
    const auto sol = hjc::solve(model, plan, o);
    expect_same_files(saved, streamed);
    // the solver kept the snapshots in memory only without a file
    EXPECT_GT(kept.stats.memory.snapshots, 0u);
    EXPECT_EQ(sol.stats.memory.snapshots, single ? sol.stats.memory_nodes * sizeof(double) : 0u);
    EXPECT_LT(sol.stats.peak_memory_bytes, kept.stats.peak_memory_bytes);
  }
}

TEST(StreamedFile, TheSolutionHoldsTheAnswerAndNamesTheFileForTheRest) {
  const auto dir = scratch_dir("streamed_solution");
  const auto model = model_of(kSpec);
  const auto plan = hjc::plan(model, "s");
  const std::string path = (dir / "s.h5").string();
  auto o = options(false);
  o.output_file = path;
  const auto sol = hjc::solve(model, plan, o);
  EXPECT_EQ(sol.streamed_to(), path);
  const auto loaded = hjc::Solution::load(path);
  EXPECT_TRUE(same_bits(sol.data().answer.values, loaded.data().answer.values));
  EXPECT_EQ(sol.value({0.9, 0.1}), loaded.value({0.9, 0.1}));
  EXPECT_EQ(sol.times(), loaded.times());
  for (const auto& st : sol.data().stages)
    for (const auto& sn : st.snapshots) EXPECT_TRUE(sn.values.empty()) << st.name << " at t = " << sn.time;
  try {
    (void)sol.value({0.9, 0.1}, 0.5);
    FAIL() << "a snapshot that is only in the file was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("were written to " + path), std::string::npos) << e.what();
  }
  EXPECT_EQ(sol.value({0.9, 0.1}, 0.0), loaded.value({0.9, 0.1}, 0.0));
  // save() elsewhere copies the file; to itself it is already there
  const std::string copy = (dir / "copy.h5").string();
  sol.save(copy);
  expect_same_files(path, copy);
  sol.save(path);
  expect_same_files(path, copy);
}

TEST(StreamedFile, AStoppedSolveLeavesNoFileAndTheOlderOneIntact) {
  const auto dir = scratch_dir("streamed_stopped");
  const auto model = model_of(kSpec);
  const auto plan = hjc::plan(model, "s");
  const fs::path path = dir / "s.h5";
  { std::ofstream(path) << "an older file"; }
  auto o = options(false);
  o.output_file = path.string();
  int steps = 0;
  o.stop_requested = [&] { return ++steps > 40; };  // in the first stage, after some snapshots
  try {
    (void)hjc::solve(model, plan, o);
    FAIL() << "the solve was not stopped";
  } catch (const hjc::SolveFailure& e) {
    EXPECT_TRUE(e.interrupted) << e.what();
  }
  EXPECT_EQ(files_in(dir), std::vector<std::string>{"s.h5"});
  std::ifstream in(path);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "an older file");
}

TEST(StreamedFile, AnUnwritableFolderIsRefusedBeforeTheSolve) {
  const auto model = model_of(kSpec);
  const auto plan = hjc::plan(model, "s");
  auto o = options(false);
  o.output_file = (scratch_dir("streamed_unwritable") / "no_such_folder" / "s.h5").string();
  bool solved = false;
  o.progress = [&](const hjc::SolveProgress&) { solved = true; };
  EXPECT_THROW((void)hjc::solve(model, plan, o), hjc::rt::ValueFileError);
  EXPECT_FALSE(solved);
}
