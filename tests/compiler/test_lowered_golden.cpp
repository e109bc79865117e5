// Golden lowered plans: `hjc plan --emit lowered` for one spec per planner
// rule (tests/compiler/specs/rules.stl), the jumps in time (dynamics
// restricted per slice) and the drone (output times from its solve block),
// compared with tests/compiler/golden/lowered/<file>.<spec>.txt
// (HJC_UPDATE_GOLDEN=1 rewrites them). Plus the invariants of lower.hpp,
// checked on every stage of those plans.
#include "compiler/solve.hpp"
#include "compiler/lower/lower.hpp"
#include "helpers.hpp"

#include <filesystem>

namespace hjc::test {
namespace {

LoweredPlan lowered(const Model& m, const Plan& p) {
  const ResolvedSettings s = resolve_settings(m, p.spec, SolveOptions{});
  return lower(m, p, {s.axes, s.output_times, s.output_every});
}

void golden_for_file(const std::string& rel) {
  Model m = model_of_file(source_dir() + "/" + rel);
  const std::string stem = std::filesystem::path(rel).stem().string();
  ASSERT_FALSE(m.specs.empty()) << rel;
  for (auto& s : m.specs) {
    SCOPED_TRACE(rel + ": spec " + s.name);
    expect_golden("lowered/" + stem + "." + s.name + ".txt", to_text(lowered(m, plan(m, s.name))));
  }
}

TEST(GoldenLowered, EveryRule) { golden_for_file("tests/compiler/specs/rules.stl"); }
TEST(GoldenLowered, JumpsInTime) { golden_for_file("tests/compiler/specs/jumps.stl"); }
TEST(GoldenLowered, OutputTimesOfTheSolveBlock) { golden_for_file("specs/drone.stl"); }

// Every stage in exactly one unit, in plan order; a terminal that is a bare
// V_k(x, t1) carries stage k's edge ghosts and step bounds; lockstep tubes
// only inside their group.
TEST(Lowered, InvariantsOnEveryRule) {
  Model m = model_of_file(source_dir() + "/tests/compiler/specs/rules.stl");
  for (auto& spec : m.specs) {
    SCOPED_TRACE(spec.name);
    Plan p = plan(m, spec.name);
    LoweredPlan lp = lower(m, p);
    std::size_t next = 0;
    for (const auto& u : lp.units) {
      for (const auto& s : u.stages) {
        EXPECT_EQ(s.id, next++);
        const Expr& l = p.stages[s.id].terminal;
        const bool bare = l->op == Op::stage_value && l->at.has_value();
        EXPECT_EQ(s.terminal_from.has_value(), bare);
        if (bare) {
          EXPECT_EQ(*s.terminal_from, l->index);
        }
        EXPECT_NE(s.terminal.kind, LoweredSource::Kind::time_field);  // evaluated once, at t1
        for (const auto* t : {&s.target, &s.constraint})
          if (t->kind == LoweredSource::Kind::stage_value) {
            EXPECT_LT(t->slot, u.stages.size());
          }
        EXPECT_LT(s.dynamics, u.dynamics.size());
      }
    }
    EXPECT_EQ(next, p.stages.size());
  }
}

TEST(LoweredCli, EmitLowered) {
  const std::string exe = HJC_EXE;
  const std::string spec = source_dir() + "/tests/compiler/specs/rules.stl";
  auto run = run_command;
  auto [rc1, out1] = run(exe + " plan " + spec + " --spec raa --emit lowered");
  EXPECT_EQ(rc1, 0) << out1;
  EXPECT_EQ(out1, read_text(source_dir() + "/tests/compiler/golden/lowered/rules.raa.txt"));
  auto [rc2, out2] = run(exe + " plan " + spec + " --spec raa --emit lowered --format json");
  EXPECT_EQ(rc2, 2) << out2;
  EXPECT_NE(out2.find("--emit lowered has a text form only"), std::string::npos) << out2;
  auto [rc3, out3] = run(exe + " plan " + spec + " --spec raa --emit model");
  EXPECT_EQ(rc3, 2) << out3;
}

}  // namespace
}  // namespace hjc::test
