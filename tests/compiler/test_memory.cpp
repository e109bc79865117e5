// The memory construction (docs/memory.md) on problems with a known answer:
// conjunctions of reach tasks as 2^k value functions in one lockstep group,
// and what the plan, the memory estimate and the refusals say about them.
#include "compiler/solve.hpp"
#include "compiler/lower/lower.hpp"
#include "compiler/lower/memory_budget.hpp"
#include "compiler/lower/solve_plan.hpp"
#include "helpers.hpp"

#include <cmath>
#include <cstring>

namespace hjc::test {
namespace {

// x' = u + d, u in [-1, 1], d in [-0.2, 0.2]: the worst-case speed is 0.8.
// From x = 0 visiting a (at 2) and b (at -2) robustly by e means turning at
// 2 - 0.3 + e and reaching -2 + 0.3 - e: 3 (1.7 + e) <= 0.8 * 7 = 5.6, so
// V(0) = 1/6; from x = 1, 0.7 + e + 2 (1.7 + e) <= 5.6 holds for every
// e <= 0.3 (a's height): V(1) = 0.3. min(V_a, V_b) is 0.3 at x = 0.
const char* kLine = R"(
system line {
  state { x in [-4, 4] nodes 161 }
  control     u in [-1, 1]
  disturbance d in [-0.2, 0.2]
  dynamics { x' = u + d }
}
pred a = 0.3 - abs(x - 2)
pred b = 0.3 - abs(x + 2)
spec both = F[0,7] a & F[0,7] b
spec va = F[0,7] a
spec vb = F[0,7] b
spec three = F[0,7] a & F[0,7] b & F[0,7] (0.3 - abs(x))
)";

double at(const PlanSolution& s, double x) { return s.answer[static_cast<std::size_t>(std::lround((x + 4) / 0.05))]; }

TEST(Memory, VisitBothKnownAnswer) {
  Model m = model_of(kLine);
  Plan pl = plan(m, "both");
  ASSERT_TRUE(verify(pl).empty());
  ASSERT_EQ(pl.memories.size(), 1u);
  ASSERT_EQ(pl.stages.size(), 3u) << to_text(pl);  // V_{}, V_{a}, V_{b}; V_{a, b} = +inf
  ASSERT_EQ(pl.groups.size(), 1u);
  EXPECT_EQ(pl.groups[0].stages.size(), 3u);
  const PlanSolution s = solve_plan(m, pl);
  const PlanSolution sa = solve_plan(m, plan(m, "va")), sb = solve_plan(m, plan(m, "vb"));
  fmt::print("  V(0) = {:.4f} (exact 1/6), V(1) = {:.4f} (exact 0.3), min(V_a, V_b)(0) = {:.4f}\n", at(s, 0), at(s, 1),
             std::min(at(sa, 0), at(sb, 0)));
  EXPECT_NEAR(at(s, 0), 1.0 / 6, 0.03);
  EXPECT_NEAR(at(s, 1), 0.3, 0.03);
  EXPECT_NEAR(at(s, -1), 0.3, 0.03);  // the mirror image
  // a planner that ignores the memory is caught here
  EXPECT_NEAR(std::min(at(sa, 0), at(sb, 0)), 0.3, 0.03);
  EXPECT_GT(std::min(at(sa, 0), at(sb, 0)) - at(s, 0), 0.1);
}

TEST(Memory, StagesNameTheirMemoryState) {
  Model m = model_of(kLine);
  Plan pl = plan(m, "both");
  const MemoryInfo& mi = pl.memories[0];
  EXPECT_EQ(mi.tasks, (std::vector<std::string>{"a", "b"}));
  ASSERT_TRUE(pl.answer_stage);
  EXPECT_EQ(memory_label(mi, pl.stages[*pl.answer_stage].memory), "{}");
  std::vector<std::string> labels;
  for (auto& s : pl.stages) labels.push_back(memory_label(mi, s.memory));
  EXPECT_EQ(labels, (std::vector<std::string>{"{a}", "{b}", "{}"}));
  // V_{} hands over to V_{a} and V_{b}: the stages whose values its target reads
  EXPECT_EQ(pl.stages[2].handover, (std::vector<std::size_t>{0, 1}));
  const std::string text = to_text(pl);
  EXPECT_NE(text.find("memory  m = {a} achieved"), std::string::npos) << text;
  EXPECT_NE(text.find("memory of 2 reach tasks"), std::string::npos) << text;
  const auto j = to_json(pl);
  EXPECT_EQ(j["memories"][0]["states"], 4);
  EXPECT_EQ(j["stages"][0]["memory"]["achieved"], nlohmann::json::array({"a"}));
}

// The estimate counts every memory state of the group: 2^k - 1 stages (the
// finished one is +inf), each with its value, Runge-Kutta buffers and tubes.
TEST(Memory, EstimateCountsEveryMemoryState) {
  Model m = model_of(kLine);
  for (auto [spec, k] : {std::pair{"both", 2}, std::pair{"three", 3}}) {
    Plan pl = plan(m, spec);
    ResolvedSettings rs = resolve_settings(m, spec, SolveOptions{.threads = 1});
    rs.output_times.clear();
    rs.output_every.reset();
    const std::size_t states = (1u << k) - 1;
    ASSERT_EQ(pl.groups.size(), 1u);
    ASSERT_EQ(pl.groups[0].stages.size(), states);
    // kept: V(., 0) and each stage's V(., t0); working: per stage v, the RK buffers, two tubes
    const double expect = 161.0 * 8 * ((1 + states) + states * (2 + rs.solver.rk_order + 2));
    EXPECT_EQ(estimate_solve_bytes(pl, rs), static_cast<std::uint64_t>(expect)) << spec;
    // single precision: v and the RK buffers at 4 bytes a node, the tubes and the kept arrays at 8
    ResolvedSettings single = rs;
    single.solver.precision = rt::Precision::float32;
    const double expect_single = 161.0 * 8 * ((1 + states) + states * ((2 + rs.solver.rk_order) / 2.0 + 2));
    EXPECT_EQ(estimate_solve_bytes(pl, single), static_cast<std::uint64_t>(expect_single)) << spec;
    rs.solver.max_memory_bytes = 1024;
    auto why = memory_shortfall(pl, rs);
    ASSERT_TRUE(why);
    EXPECT_NE(why->find(fmt::format("a memory of {} tasks: 2^{} = {} value functions, up to {} of them in one lockstep group",
                                    k, k, 1u << k, states)),
              std::string::npos)
        << *why;
    EXPECT_THROW(solve(m, pl, rs, SolveOptions{}), SolveFailure);
  }
}

// With the model, the estimate also counts the dynamics' coefficient
// fields (a coefficient that depends on the state is a grid array; a float
// solver keeps a float copy of each), and a streamed solve keeps no snapshot.
TEST(Memory, EstimateCountsCoefficientFieldsAndStreamedSnapshots) {
  Model m = model_of(R"(
system s {
  state { x in [-2, 2] nodes 101 }
  control u in [-1, 1]
  dynamics { x' = cos(x) * u + 0.5 * sin(x) }
}
pred p = 1 - abs(x)
spec a = F[0,1] p
)");
  Plan pl = plan(m, "a");
  ResolvedSettings rs = resolve_settings(m, "a", SolveOptions{.threads = 1});
  const std::uint64_t arr = 101 * 8;
  const std::uint64_t plain = estimate_solve_bytes(pl, rs);
  // with the model: G = cos(x) and f0 = 0.5 sin(x) are two arrays more, and
  // the constraint, the constant +inf, one less than the 2 tubes per stage
  // the plan alone counts
  EXPECT_EQ(estimate_solve_bytes(pl, rs, 0, false, &m), plain + 2 * arr - arr);
  ResolvedSettings single = rs;
  single.solver.precision = rt::Precision::float32;
  EXPECT_EQ(estimate_solve_bytes(pl, single, 0, false, &m), estimate_solve_bytes(pl, single) + 3 * arr - arr);
  // streamed: of the 41 default snapshots only V(., t0) is kept, besides V(., 0)
  ASSERT_EQ(snapshot_times(0, 1, false, {}, rs.output_every).size(), 41u);
  EXPECT_EQ(estimate_solve_bytes(pl, rs, 0, true), plain - 40 * arr);
}

}  // namespace
}  // namespace hjc::test

namespace hjc::test {
namespace {

// The double integrator on 41 x 31 nodes: the system of the two tests below.
const std::string kDoubleIntegrator = R"(
system di {
  state { x in [-2, 2] nodes 41
          v in [-2, 2] nodes 31 }
  control u in [-1, 1]
  dynamics { x' = v
             v' = u }
}
)";

DriverOptions two_snapshots() {
  DriverOptions o;
  o.solver.threads = 2;
  o.output_times = {0.5, 1.0};
  return o;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// V(., 0) and every snapshot of the first stage, bit for bit.
void expect_same_solution(const PlanSolution& a, const PlanSolution& f) {
  EXPECT_TRUE(same_bits(a.answer, f.answer));
  ASSERT_EQ(a.stages[0].outputs.size(), f.stages[0].outputs.size());
  for (std::size_t k = 0; k < a.stages[0].outputs.size(); ++k)
    EXPECT_TRUE(same_bits(a.stages[0].outputs[k].values, f.stages[0].outputs[k].values)) << k;
}

// A target or constraint that reads fewer than all the axes is solved as
// its values on those axes (rt::Source::sub_field): V is bitwise that of the
// same tube read as a grid array (here made to read v too, by v - v, which
// is 0 exactly), and the estimate counts its values instead of an array.
TEST(Memory, ATubeOfFewerAxesIsItsValuesOnThemAndSolvesAlike) {
  const std::string system = kDoubleIntegrator + "pred pad = 0.5 - abs(x) - abs(v)\n";
  Model few = model_of(system + "pred walls = 1.5 - abs(x)\nspec s = walls U[0,1.5] pad\n");
  Model all = model_of(system + "pred walls = 1.5 - abs(x) + (v - v)\nspec s = walls U[0,1.5] pad\n");
  const Plan pf = plan(few, "s"), pa = plan(all, "s");
  ResolvedSettings rs = resolve_settings(few, "s", SolveOptions{.threads = 2});
  const LoweredPlan lf = lower(few, pf, {rs.axes, {}, {}}), la = lower(all, pa, {rs.axes, {}, {}});
  ASSERT_EQ(lf.units.size(), 1u);
  const LoweredStage &sf = lf.units[0].stages[0], &sa = la.units[0].stages[0];
  EXPECT_EQ(tube_axes(sf.constraint, 2), std::vector<std::size_t>{0});
  EXPECT_FALSE(tube_axes(sa.constraint, 2));  // reads v too
  EXPECT_FALSE(tube_axes(sf.target, 2));      // reads both axes: a grid array
  // the estimate: the walls are 41 values instead of an array of 41 x 31
  const long double arr = 41.0L * 31 * 8;
  EXPECT_EQ(estimate_solve_bytes(pa, rs, 0, false, &all) - estimate_solve_bytes(pf, rs, 0, false, &few),
            static_cast<std::uint64_t>(arr - 41.0L * 8));
  const DriverOptions o = two_snapshots();
  const PlanSolution a = solve_plan(all, pa, o), f = solve_plan(few, pf, o);
  expect_same_solution(a, f);
  // negative control: a wall 1e-9 further in changes V
  Model moved = model_of(system + "pred walls = 1.5 - 1e-9 - abs(x)\nspec s = walls U[0,1.5] pad\n");
  EXPECT_FALSE(same_bits(solve_plan(moved, plan(moved, "s"), o).answer, f.answer));
}

// A target that reads every axis as the max of operands that each read
// fewer (rt::Source::max_of of sub fields, kept as its parts): V is bitwise
// that of the same max read as a grid array (an operand made to read v too),
// and the estimate counts the operands' values instead of an array.
TEST(Memory, AMaxOfTubesOfFewerAxesIsItsOperandsValuesAndSolvesAlike) {
  const std::string system = kDoubleIntegrator + "pred pb = 0.3 - abs(v + 1)\npred walls = 1.5 - abs(x)\n";
  const std::string spec = "spec s = walls U[0,1.5] (pa | pb)\n";
  Model few = model_of(system + "pred pa = 0.3 - abs(x - 1)\n" + spec);
  Model all = model_of(system + "pred pa = 0.3 - abs(x - 1) + (v - v)\n" + spec);
  const Plan pf = plan(few, "s"), pa = plan(all, "s");
  ResolvedSettings rs = resolve_settings(few, "s", SolveOptions{.threads = 2});
  const LoweredPlan lf = lower(few, pf, {rs.axes, {}, {}}), la = lower(all, pa, {rs.axes, {}, {}});
  ASSERT_EQ(lf.units.size(), 1u);
  const LoweredStage &sf = lf.units[0].stages[0], &sa = la.units[0].stages[0];
  EXPECT_FALSE(tube_axes(sf.target, 2));
  const auto fold = tube_fold(sf.target, 2);
  ASSERT_TRUE(fold);
  EXPECT_FALSE(fold->is_min);
  EXPECT_EQ(fold->axes, (std::vector<std::vector<std::size_t>>{{0}, {1}}));
  EXPECT_FALSE(tube_fold(sa.target, 2));  // an operand reads both axes: a grid array
  EXPECT_FALSE(tube_fold(sf.constraint, 2));  // reads x alone: a sub field (tube_axes), not a fold
  // the estimate: 41 + 31 values instead of an array of 41 x 31
  const long double arr = 41.0L * 31 * 8;
  EXPECT_EQ(estimate_solve_bytes(pa, rs, 0, false, &all) - estimate_solve_bytes(pf, rs, 0, false, &few),
            static_cast<std::uint64_t>(arr - (41.0L + 31.0L) * 8));
  const DriverOptions o = two_snapshots();
  const PlanSolution a = solve_plan(all, pa, o), f = solve_plan(few, pf, o);
  expect_same_solution(a, f);
  // negative control: the second operand 1e-9 higher changes V
  Model moved = model_of(system + "pred pa = 0.3 - abs(x - 1)\n" +
                         "pred pb2 = 0.3 + 1e-9 - abs(v + 1)\nspec s = walls U[0,1.5] (pa | pb2)\n");
  EXPECT_FALSE(same_bits(solve_plan(moved, plan(moved, "s"), o).answer, f.answer));
}

}  // namespace
}  // namespace hjc::test
