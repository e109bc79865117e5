// check(): the model of a spec file: affine split by differentiation, jump
// times, negation normal form, shapes, inlining.
#include "compiler/build/build_model.hpp"
#include "compiler/lower/field.hpp"
#include "compiler/plan/simplify.hpp"
#include "helpers.hpp"

#include <cmath>

namespace hjc::test {
namespace {

TEST(Check, PatientAffineSplitAndJumps) {
  Model m = model_of_file(source_dir() + "/specs/patient.stl");
  const System& s = m.system;
  ASSERT_EQ(s.dims(), 4u);
  EXPECT_EQ(s.nu, 2u);
  EXPECT_EQ(s.nd, 2u);
  EXPECT_EQ(s.jump_times, (std::vector<double>{2, 4, 6, 8}));
  EXPECT_TRUE(s.time_varying);
  // D1' = omega(t) * u[0] - a1 * (1 + d[0]) * D1
  EXPECT_TRUE(deps(s.g(0, 0)).time);
  EXPECT_TRUE(s.g(0, 1).is_constant(0));
  EXPECT_FALSE(s.dcoef(0, 0).is_constant(0));
  EXPECT_TRUE(s.dcoef(0, 1).is_constant(0));
  // the split is exact: f0 + G u + D d == rhs at random points
  for (int k = 0; k < 20; ++k) {
    std::vector<double> x{0.1 * k, 0.2, 0.05 * k, 1.0}, u{0.3, 0.7}, d{-0.05, 0.08};
    double t = 0.45 * k;
    for (std::size_t i = 0; i < 4; ++i) {
      double lhs = evaluate(s.rhs[i], x, t, u, d);
      double rhs = evaluate(s.f0[i], x, t);
      for (std::size_t j = 0; j < 2; ++j) rhs += evaluate(s.g(i, j), x, t) * u[j] + evaluate(s.dcoef(i, j), x, t) * d[j];
      EXPECT_NEAR(lhs, rhs, 1e-12) << "equation " << i << " at t = " << t;
    }
  }
}

TEST(Check, AConstantParamMayNameALetDefinedBeforeIt) {
  // `let c = 2` above the system, `param k = c + 1` in it: the params are
  // built before the lets, and this once met an internal error
  Model m = model_of(
      "let c = 2\n"
      "let half = c / 4\n"
      "system s {\n"
      "  param k = c + 1, j = k * half\n"
      "  state { x in [-1, 1] nodes 21 }\n"
      "  control u in [-1, 1]\n"
      "  dynamics { x' = j * u }\n"
      "}\n"
      "pred p = 0.5 - abs(x)\n"
      "spec a = F[0,1] p\n");
  // x' = (c + 1) (c / 4) u = 1.5 u
  EXPECT_NEAR(evaluate(m.system.g(0, 0), {0.3}, 0.0), 1.5, 1e-15);
  EXPECT_TRUE(m.system.f0[0].is_constant(0));
}

TEST(Check, PiecewiseCoefficientsAreConstantOnEachSlice) {
  // omega(t) = 1 on [0,2), 0 on [2,4), ...: on each slice between jump times
  // G[D1][u0] = omega(t) is a constant (0 coefficients are skipped by the
  // runtime); on a slice across a jump it stays a function of t.
  Model m = model_of_file(source_dir() + "/specs/patient.stl");
  const Expr& g = m.system.g(0, 0);
  ASSERT_TRUE(deps(g).time);
  EXPECT_TRUE(restrict_to_slice(g, 0, 2).is_constant(1));
  EXPECT_TRUE(restrict_to_slice(g, 2, 4).is_constant(0));
  EXPECT_TRUE(restrict_to_slice(g, 8, 10).is_constant(1));
  EXPECT_TRUE(restrict_to_slice(g, 2.5, 3).is_constant(0));
  EXPECT_TRUE(deps(restrict_to_slice(g, 1, 3)).time);
  // the piece's value at a slice end is that piece's, not the neighbour's
  // (plain evaluation at t = 4 reads the next piece)
  EXPECT_EQ(evaluate(g, {0, 0, 0, 0}, 4.0), 1.0);
  EXPECT_EQ(evaluate(restrict_to_slice(g, 2, 4), {0, 0, 0, 0}, 4.0), 0.0);
}

// Outside every piece a piecewise function is its nearest piece, in the
// point evaluator and in lowering's grid evaluator alike (docs/language.md).
TEST(Check, PiecewiseOutsideItsPiecesIsTheNearestPieceInBothEvaluators) {
  Model m = model_of("system s {\n  param w(t) = piecewise { 1 on [0,1); 2 on [1,2] }\n"
                     "  state { x in [-1, 1] nodes 5 }\n  control u in [-1, 1]\n  dynamics { x' = w(t) * u }\n}\n"
                     "pred p = 1 - abs(x)\nspec s = F[0,2] p\n");
  const Expr& w = m.system.g(0, 0);
  const rt::Grid grid(grid_axes(m.system));
  for (auto [t, expected] : {std::pair{-0.5, 1.0}, {0.5, 1.0}, {1.5, 2.0}, {3.0, 2.0}}) {
    EXPECT_EQ(evaluate(w, {0.0}, t), expected) << "t = " << t;
    std::vector<double> field(grid.size());
    evaluate_field(w, grid, t, StageValues{}, field);
    for (double v : field) EXPECT_EQ(v, expected) << "t = " << t;
  }
  // a piecewise function of a state (varying over the grid) follows the same rule
  const Expr over_x = Expr::piecewise(Expr::state(0, "x"), {{0, 0.5, true, false, Expr::number(7)}});
  std::vector<double> field(grid.size());
  evaluate_field(over_x, grid, 0, StageValues{}, field);
  EXPECT_EQ(field, std::vector<double>(grid.size(), 7.0));
  EXPECT_EQ(evaluate(over_x, {-1.0}, 0), 7.0);
}

// evaluate_field works through the grid in passes of a few thousand nodes:
// on a grid of several passes and a remainder, every node gets what the
// point evaluator gives at its coordinates (a pass at the wrong offset
// would read another node's coordinates or stage values).
TEST(Check, FieldsOverManyPassesMatchThePointEvaluatorAtEveryNode) {
  Model m = model_of("system s {\n  state { x in [-1, 1] nodes 23; y in [0, 2] nodes 31; z in [-3, 1] nodes 17 }\n"
                     "  control u in [-1, 1]\n  dynamics { x' = u; y' = u; z' = u }\n}\n"
                     "pred p = 1 - abs(x)\nspec s = F[0,2] p\n");
  const rt::Grid grid(grid_axes(m.system));
  ASSERT_EQ(grid.size(), 23u * 31u * 17u);  // 12,121 nodes: passes of 4,096 and a remainder
  const Expr x = Expr::state(0, "x"), y = Expr::state(1, "y"), z = Expr::state(2, "z");
  const Expr hill = Expr::binary(Op::div, Expr::binary(Op::mul, y, y),
                                 Expr::binary(Op::add, Expr::number(1.5), Expr::binary(Op::mul, y, y)));
  const Expr e = Expr::nary(
      Op::max, {Expr::binary(Op::sub, Expr::nary(Op::norm, {x, y, z}), Expr::unary(Op::cos, Expr::time())),
                Expr::binary(Op::mul, hill, Expr::binary(Op::atan2, z, Expr::binary(Op::add, x, Expr::number(2)))),
                Expr::piecewise(z, {{-3, -1, true, false, Expr::number(-5)}, {-1, 1, true, true, x}})});
  std::vector<double> field(grid.size());
  evaluate_field(e, grid, 0.7, StageValues{}, field);
  std::vector<double> values(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const rt::MultiIndex mi = grid.multi(i);
    const std::vector<double> at{grid.axis(0).coord(mi[0]), grid.axis(1).coord(mi[1]), grid.axis(2).coord(mi[2])};
    ASSERT_DOUBLE_EQ(field[i], evaluate(e, at, 0.7)) << "node " << i;
    values[i] = static_cast<double>(i) * 0.25 - at[1];
  }
  // a solved stage's values, read node by node in every pass
  StageValues solved;
  solved.results.resize(1);
  solved.results[0].value_t0 = values;
  const Expr reads = Expr::binary(Op::add, Expr::stage_value(0, 0.0), y);
  evaluate_field(reads, grid, 0.0, solved, field);
  for (std::size_t i = 0; i < grid.size(); ++i) ASSERT_EQ(field[i], static_cast<double>(i) * 0.25) << "node " << i;
  // a stage whose values do not fit the grid is an error, not a read past its end
  solved.results[0].value_t0.resize(grid.size() - 1);
  EXPECT_THROW(evaluate_field(reads, grid, 0.0, solved, field), std::logic_error);
}

TEST(Check, Air3dIsTimeInvariantWithPeriodicAxis) {
  Model m = model_of_file(source_dir() + "/specs/air3d.stl");
  EXPECT_FALSE(m.system.time_varying);
  EXPECT_TRUE(m.system.jump_times.empty());
  EXPECT_TRUE(m.system.states[2].periodic);
  // x' = -ve + vp cos(psi) + w y: G[x][w] = y
  EXPECT_EQ(to_string(m.system.g(0, 0)), "y");
  EXPECT_EQ(to_string(m.system.f0[0]), "-5 + 5 * cos(psi)");
}

TEST(Check, WarehouseProductOfBalls) {
  Model m = model_of_file(source_dir() + "/specs/warehouse.stl");
  ASSERT_EQ(m.system.controls.size(), 2u);
  EXPECT_EQ(m.system.controls[1].offset, 2u);
  EXPECT_EQ(m.system.nu, 4u);
  EXPECT_EQ(m.system.nd, 4u);
}

TEST(Check, DroneShapeSignedDistance) {
  Model m = model_of_file(source_dir() + "/specs/drone.stl");
  const Expr* pad = nullptr;
  for (auto& p : m.preds)
    if (p.name == "pad") pad = &p.body;
  ASSERT_NE(pad, nullptr);
  // the L: box([-1,5],[6,6]) union box([5,-1],[6,6]); positive inside
  EXPECT_NEAR(evaluate(*pad, {2, 5.5}, 0), 0.5, 1e-12);
  EXPECT_NEAR(evaluate(*pad, {5.5, 0}, 0), 0.5, 1e-12);
  EXPECT_NEAR(evaluate(*pad, {0, 0}, 0), -5, 1e-12);  // 5 below box 1, 5 left of box 2
  EXPECT_NEAR(evaluate(*pad, {8, 8}, 0), -std::sqrt(8.0), 1e-12);  // outside the corner (6, 6)
}

TEST(Check, NegationNormalForm) {
  const std::string sys = "system s { state { x in [-1, 1] nodes 11 } control u in [-1, 1] dynamics { x' = u } }\n"
                          "pred a = x\npred b = 1 - x\n";
  Model m = model_of(sys + "spec s1 = !(a U[0,1] b)\nspec s2 = !F[0,2] a\nspec s3 = !(a & G[0,1] b)\n"
                           "spec s4 = a -> F[0,1] b\nspec s5 = !(a -> b)\nspec s6 = !!a | x > 0.5\n");
  auto f = [&](const char* n) { return to_string(m.find_spec(n)->formula); };
  EXPECT_EQ(f("s1"), "!a R[0,1] !b");
  EXPECT_EQ(f("s2"), "G[0,2] !a");
  EXPECT_EQ(f("s3"), "!a | F[0,1] !b");
  EXPECT_EQ(f("s4"), "!a | F[0,1] b");
  EXPECT_EQ(f("s5"), "a & !b");
  EXPECT_EQ(f("s6"), "a | (x - 0.5 > 0)");
}

TEST(Check, SimplifyMergesAndFolds) {
  const std::string sys = "system s { state { x in [-1, 1] nodes 11 } control u in [-1, 1] dynamics { x' = u } }\n"
                          "pred a = x\npred b = 1 - x\n";
  Model m = model_of(sys + "spec s1 = G[0,1] a & G[0,1] b & true\nspec s2 = F[0,1] a | F[0,1] b | false\n"
                           "spec s3 = (a U[0,2] b) | (a U[0,2] b)\nspec s4 = F[0,3] true & a\n"
                           "spec s5 = G[0,2] G[1,2] a\nspec s6 = !(F[0.5,2] F[0.25,2] b)\n"
                           "spec s7 = G[1,1] G[0,2] F[0,1] a\nspec s8 = G[0,1] G[0,0] a\n");
  auto f = [&](const char* n) { return to_string(simplify(m.find_spec(n)->formula)); };
  EXPECT_EQ(f("s1"), "G[0,1] (a & b)");
  EXPECT_EQ(f("s2"), "F[0,1] (a | b)");
  EXPECT_EQ(f("s3"), "a U[0,2] b");
  EXPECT_EQ(f("s4"), "a");
  EXPECT_EQ(f("s5"), "G[1,4] a");           // G of G: the sum of the windows
  EXPECT_EQ(f("s6"), "G[0.75,4] !b");       // the negation of F of F
  EXPECT_EQ(f("s7"), "G[1,3] F[0,1] a");    // any body, not only a state formula
  EXPECT_EQ(f("s8"), "G[0,1] a");
}

TEST(Check, ModelPrinter) {
  Model m = model_of_file(source_dir() + "/specs/line.stl");
  std::string s = to_string(m);
  EXPECT_NE(s.find("x' = u + d"), std::string::npos) << s;
  EXPECT_NE(s.find("spec gra = F[0,4] target | F[4,4] terminal"), std::string::npos) << s;
}

}  // namespace
}  // namespace hjc::test
