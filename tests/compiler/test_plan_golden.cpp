// Golden plans: `hjc plan` text and JSON for every spec in specs/ and in
// tests/compiler/specs/ (one spec per rule), compared with
// tests/compiler/golden/<file>.<spec>.{txt,json}. HJC_UPDATE_GOLDEN=1 rewrites
// them. Plus the structure of the paper's examples, checked field by field.
#include "compiler/plan/plan.hpp"
#include "helpers.hpp"

#include <filesystem>

namespace hjc::test {
namespace {

void golden_for_file(const std::string& rel, const PlanOptions& options = {}, const std::string& suffix = "") {
  Model m = model_of_file(source_dir() + "/" + rel);
  const std::string stem = std::filesystem::path(rel).stem().string();
  ASSERT_FALSE(m.specs.empty()) << rel;
  for (auto& s : m.specs) {
    SCOPED_TRACE(rel + ": spec " + s.name);
    Plan p = plan(m, s.name, options);
    auto errors = verify(p);
    EXPECT_TRUE(errors.empty()) << fmt::format("{}", fmt::join(errors, "\n"));
    expect_golden(stem + "." + s.name + suffix + ".txt", to_text(p));
    expect_golden(stem + "." + s.name + suffix + ".json", to_json(p).dump(2) + "\n");
  }
}

TEST(GoldenPlans, ExampleSpecs) {
  for (const char* f : {"specs/line.stl", "specs/drone.stl", "specs/warehouse.stl", "specs/patient.stl",
                        "specs/air3d.stl", "specs/patrol.stl", "specs/warehouse_visit.stl",
                        "specs/air3d_forever.stl"})
    golden_for_file(f);
}

TEST(GoldenPlans, EveryRule) { golden_for_file("tests/compiler/specs/rules.stl"); }
TEST(GoldenPlans, Memory) { golden_for_file("tests/compiler/specs/memory.stl"); }
TEST(GoldenPlans, JumpsInTime) { golden_for_file("tests/compiler/specs/jumps.stl"); }
TEST(GoldenPlans, Unbounded) { golden_for_file("tests/compiler/specs/unbounded.stl"); }
TEST(GoldenPlans, BoundUnder) {
  PlanOptions o;
  o.bound_under = true;
  golden_for_file("tests/compiler/specs/bound.stl", o, ".bound");
}

TEST(GoldenPlans, Dot) {
  Model m = model_of_file(source_dir() + "/tests/compiler/specs/rules.stl");
  expect_golden("rules.raa.dot", to_dot(plan(m, "raa")));
  Model mm = model_of_file(source_dir() + "/tests/compiler/specs/memory.stl");
  expect_golden("memory.until_g.dot", to_dot(plan(mm, "until_g")));
}

// Paper Example 1 (drone): one GRA stage with l = q.
TEST(PaperExamples, Example1OneGraStageWithTerminalQ) {
  Model m = model_of_file(source_dir() + "/specs/drone.stl");
  Plan p = plan(m, "comm_or_land");
  ASSERT_EQ(p.stages.size(), 1u);
  const PlanStage& s = p.stages[0];
  EXPECT_EQ(s.t0, 0);
  EXPECT_EQ(s.t1, 10);
  EXPECT_EQ(to_string(s.target), "pad");
  EXPECT_EQ(to_string(s.constraint), "in_range");
  EXPECT_EQ(to_string(s.terminal), "in_range");
  EXPECT_EQ(p.answer_stage, std::optional<std::size_t>(0));
}

// Paper Example 2 (warehouse): [40, 60] reach-avoid for A, then [0, 40] with
// target max(rA, rB) and terminal V_1(., 40) (Theorem 1).
TEST(PaperExamples, Example2TwoStages) {
  Model m = model_of_file(source_dir() + "/specs/warehouse.stl");
  Plan p = plan(m, "either");
  ASSERT_EQ(p.stages.size(), 2u);
  EXPECT_EQ(p.stages[0].t0, 40);
  EXPECT_EQ(p.stages[0].t1, 60);
  EXPECT_EQ(to_string(p.stages[0].target), "rA");
  EXPECT_EQ(to_string(p.stages[0].constraint), "q");
  EXPECT_TRUE(p.stages[0].terminal.is_constant(-kInfinity));
  EXPECT_EQ(p.stages[1].t0, 0);
  EXPECT_EQ(p.stages[1].t1, 40);
  EXPECT_EQ(to_string(p.stages[1].target), "max(rA, rB)");
  EXPECT_EQ(to_string(p.stages[1].terminal), "V1(x, 40)");
  EXPECT_EQ(p.stages[1].downstream, std::optional<std::size_t>(0));
  EXPECT_EQ(p.stages[1].result, "Theorem 1, downstream = stage 1");
  EXPECT_EQ(p.answer_stage, std::optional<std::size_t>(1));
}

// Paper Example 3 (patient): the until is split at t = 2, 4, 6, 8 (Algorithm 1).
TEST(PaperExamples, Example3SplitAtJumps) {
  Model m = model_of_file(source_dir() + "/specs/patient.stl");
  Plan p = plan(m, "dosing");
  EXPECT_EQ(p.jump_times, (std::vector<double>{2, 4, 6, 8}));
  ASSERT_EQ(p.stages.size(), 5u);
  std::vector<std::pair<double, double>> slices;
  for (auto& s : p.stages) slices.emplace_back(s.t0, s.t1);
  EXPECT_EQ(slices, (std::vector<std::pair<double, double>>{{8, 10}, {6, 8}, {4, 6}, {2, 4}, {0, 2}}));
  for (std::size_t i = 1; i < p.stages.size(); ++i) {
    EXPECT_EQ(p.stages[i].downstream, std::optional<std::size_t>(i - 1));
    EXPECT_NE(p.stages[i].result.find("Corollary 1"), std::string::npos);
  }
}

// Sharing: equal nested formulas are solved once.
TEST(Simplify, SharedNestedFormulaSolvedOnce) {
  Model m = model_of_file(source_dir() + "/tests/compiler/specs/rules.stl");
  Plan p = plan(m, "nested_shared");
  std::size_t once = 0;
  for (auto& s : p.stages) once += s.solve_once ? 1 : 0;
  EXPECT_EQ(once, 1u);
}

TEST(PlanJson, StableTopLevelFields) {
  Model m = model_of_file(source_dir() + "/specs/warehouse.stl");
  auto j = to_json(plan(m, "either"));
  for (const char* k : {"format", "version", "spec", "formula", "bound", "stages", "groups", "answer", "jump_times"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["format"], "hjc-plan");
  EXPECT_EQ(j["stages"][1]["downstream"], 1);
  EXPECT_EQ(j["answer"]["stage"], 2);
}

TEST(PlanCli, TextJsonDotAndBound) {
  const std::string exe = HJC_EXE;
  const std::string spec = source_dir() + "/tests/compiler/specs/bound.stl";
  auto run = run_command;
  auto [rc1, out1] = run(exe + " plan " + spec + " --spec different_constraints");
  EXPECT_EQ(rc1, 1);
  EXPECT_NE(out1.find("bound.stl:13:30: error:"), std::string::npos) << out1;
  auto [rc2, out2] = run(exe + " plan " + spec + " --spec different_constraints --bound under --format json");
  EXPECT_EQ(rc2, 0) << out2;
  EXPECT_NE(out2.find("\"bound\": true"), std::string::npos);
  auto [rc3, out3] = run(exe + " plan " + source_dir() + "/specs/drone.stl --format dot");
  EXPECT_EQ(rc3, 0);
  EXPECT_NE(out3.find("digraph"), std::string::npos);
  auto [rc4, out4] = run(exe + " plan " + spec + " --format yaml");
  EXPECT_EQ(rc4, 2) << out4;
}

}  // namespace
}  // namespace hjc::test
