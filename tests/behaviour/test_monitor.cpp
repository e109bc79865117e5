// The robustness monitor against hand-computed values: every operator, nested
// operators, point intervals, window ends between samples, ties, predicates
// of t, a trace that starts after 0 with uneven sampling; and the errors.
// Each case is spec text (a two-state system, preds, `spec s = ...`) parsed
// and built by the real front end, and a trace CSV.
#include "behaviour/monitor.hpp"
#include "behaviour/trace.hpp"
#include "compiler/build/build_model.hpp"
#include "compiler/model/model.hpp"
#include "grammar/parse.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

hjc::Model model_of(const std::string& text) {
  const std::string file =
      "system s {\n"
      "  state { x in [-10, 10] nodes 3; y in [-10, 10] nodes 3 }\n"
      "  dynamics { x' = 0; y' = 0 }\n"
      "}\n" +
      text + "\n";
  return hjc::build_model(hjc::parse_string(file, "case.stl").take());
}

double monitor(const std::string& text, const std::string& csv, double t = 0.0) {
  return hjc::robustness(model_of(text), "s", hjc::parse_trace_csv(csv, "tr.csv"), t);
}

std::string error_of(const std::string& text, const std::string& csv, double t = 0.0) {
  try {
    monitor(text, csv, t);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Trace A: x rises 0 -> 2 on [0,1], falls to -1 at 2 (x = 0 at 5/3), rises to 1 at 3, falls to 0 at 4.
const char* const A = "t,x\n0,0\n1,2\n2,-1\n3,1\n4,0\n";
// Trace B: x = 1 + t on [0,2] then 3 - 2(t-2); y = 3 - 2t on [0,2] then -1 + (t-2).
const char* const B = "t,x,y\n0,1,3\n2,3,-1\n4,-1,1\n";
// Trace C: x = 2 - t; y: -1 -> 0 on [0,1], 0 -> 2 on [1,2], 2 -> 1 on [2,3].
const char* const C = "t,x,y\n0,2,-1\n1,1,0\n2,0,2\n3,-1,1\n";
// Trace E: starts at t = 2, uneven gaps: x 1 (t=2), 3 (2.1), -1 (5), 0 (5.5).
const char* const E = "t,x\n2,1\n2.1,3\n5,-1\n5.5,0\n";
// Trace L: x = -1 until t = 3, then rises to 0.5 at t = 4 (x = 0 at 3 + 2/3): true only at the end.
const char* const L = "t,x\n0,-1\n3,-1\n4,0.5\n";
// Trace R: RTAMT's dense-time test signal a, as x.
const char* const R = "t,x\n0,2.5\n0.7,4\n1.3,-1.2\n2.1,1.7\n";

struct Case {
  const char* name;
  const char* spec;  // preds and `spec s = ...`
  const char* trace;
  double t;
  double expected;
};

// clang-format off
const Case cases[] = {
  // --- predicates and constants
  {"pred_at_sample", "spec s = x", A, 0, 0},                                   // x(0) = 0
  {"pred_at_later_sample", "spec s = x", A, 1, 2},                             // x(1) = 2
  {"pred_between_samples", "spec s = x", A, 0.5, 1},                           // (0 + 2) / 2
  {"named_pred", "pred p = x - 1\nspec s = p", A, 1.5, -0.5},                  // x(1.5) = 0.5, minus 1
  {"greater", "spec s = x > 1", A, 1, 1},                                      // x - 1 = 2 - 1
  {"less", "spec s = x < 1", A, 1, -1},                                        // 1 - x = 1 - 2
  {"true", "spec s = true", A, 0, inf},                                        // true is +inf
  {"false", "spec s = false", A, 0, -inf},                                     // false is -inf
  {"constant_number", "spec s = 3", A, 0, 3},                                  // the expression 3
  {"and_true", "spec s = x & true", A, 1, 2},                                  // min(2, +inf)
  {"or_false", "spec s = x | false", A, 1, 2},                                 // max(2, -inf)
  {"and_false", "spec s = x & false", A, 1, -inf},                             // min(2, -inf)
  // --- negation, implication
  {"not", "spec s = !x", A, 1, -2},                                            // -x(1)
  {"not_comparison", "spec s = !(x > 1)", A, 1, -1},                           // -(2 - 1)
  {"double_not", "spec s = !!x", A, 1, 2},                                     // --x
  {"implies", "spec s = x -> y", B, 1, 1},                                     // max(-x, y) = max(-2, 1)
  {"implies_tie", "spec s = x > 2 -> y > 0", B, 2, -1},                        // max(-(3-2), -1): both -1
  // --- and, or (B)
  {"and_at_0", "spec s = x & y", B, 0, 1},                                     // min(1, 3)
  {"and_between", "spec s = x & y", B, 1, 1},                                  // min(2, 1)
  {"or_between", "spec s = x | y", B, 1, 2},                                   // max(2, 1)
  {"and_at_2", "spec s = x & y", B, 2, -1},                                    // min(3, -1)
  {"or_at_3", "spec s = x | y", B, 3, 1},                                      // max(x(3) = 1, y(3) = 0)
  {"and_tie", "spec s = x & y", B, 2.0 / 3.0, 5.0 / 3.0},                      // x = y = 5/3 at t = 2/3
  {"and_three", "spec s = x & y & (4 - x)", B, 1, 1},                          // min(2, 1, 2)
  // --- eventually (A)
  {"F_whole", "spec s = F[0,4] x", A, 0, 2},                                   // max at the sample t = 1
  {"F_later", "spec s = F[2,4] x", A, 0, 1},                                   // x(2) = -1, x(3) = 1, x(4) = 0
  {"F_ends_between_samples", "spec s = F[1.5,2.5] x", A, 0, 0.5},              // x(1.5) = 0.5 > x(2.5) = 0 > x(2)
  {"F_point", "spec s = F[0.5,0.5] x", A, 0, 1},                               // x(0.5)
  {"F_from_t", "spec s = F[0,1] x", A, 1.5, 0.5},                              // window [1.5, 2.5] again
  {"F_end_max", "spec s = F[2,2.5] x", A, 0, 0},                               // x rises -1 -> 0 on [2, 2.5]
  {"F_comparison", "spec s = F[0,1] x > 1.5", A, 0, 0.5},                      // max x on [0,1] is 2, minus 1.5
  // --- always (A)
  {"G_whole", "spec s = G[0,4] x", A, 0, -1},                                  // min at t = 2
  {"G_first", "spec s = G[0,1] x", A, 0, 0},                                   // min on [0,1]: x(0)
  {"G_ends_between_samples", "spec s = G[0.5,1.5] x", A, 0, 0.5},              // min(x(0.5) = 1, x(1.5) = 0.5)
  {"G_point", "spec s = G[3,3] x", A, 0, 1},                                   // x(3)
  {"G_tail", "spec s = G[2.5,4] (x + 0.5)", A, 0, 0.5},                        // min x on [2.5,4] is 0 (at both ends)
  {"G_comparison", "spec s = G[0,3.5] x > -2", A, 0, 1},                       // min x = -1, plus 2
  {"G_from_t", "spec s = G[0,0.5] x", A, 2.5, 0},                              // [2.5,3]: x rises 0 -> 1
  // --- nested temporal operators (A)
  {"F_G", "spec s = F[0,1] G[0,1] x", A, 0, 0.8},                              // max_tau min(2 tau, 2 - 3 tau): tau = 0.4
  {"G_F", "spec s = G[0,1] F[0,1] x", A, 0, 2},                                // every window [tau, tau+1], tau <= 1, holds t = 1
  {"G_F_later", "spec s = G[0,1] F[0,1] x", A, 1, 0.2},                        // min_tau max(5 - 3 tau, 2 tau - 3): tau = 1.6
  {"F_F", "spec s = F[1,2] F[0,1] x", A, 0, 2},                                // F[1,3] x
  {"G_G", "spec s = G[0,2] G[1,2] x", A, 0, -1},                               // G[1,4] x
  {"F_G_point", "spec s = F[0.5,0.5] G[1,1] x", A, 0, 0.5},                    // x(1.5)
  {"not_F", "spec s = !F[0,4] x", A, 0, -2},                                   // -max
  {"not_G", "spec s = !G[0,4] x", A, 0, 1},                                    // -min
  // --- temporal operators of boolean combinations (B)
  {"F_and", "spec s = F[0,2] (x & y)", B, 0, 5.0 / 3.0},                       // min(x, y) peaks where x = y, t = 2/3
  {"G_or", "spec s = G[0,4] (x | y)", B, 0, 1.0 / 3.0},                        // max(x, y) dips where x = y, t = 10/3
  {"F_and_A", "spec s = F[0,2] (x & (2 - x))", A, 0, 1},                       // min(x, 2 - x) = 1 where x = 1
  {"G_or_A", "spec s = G[0,2] (x | (1 - x))", A, 0, 0.5},                      // max(x, 1 - x) = 0.5 where x = 0.5
  {"or_of_temporal", "spec s = F[0,1] x < 0 | G[0,1] x > -1", A, 0, 1},        // max(-0, 0 + 1)
  // --- until (C): sup_s min(y(s), inf_[0,s] x), x = 2 - t decreasing
  {"U_crossing", "spec s = x U[0,3] y", C, 0, 2.0 / 3.0},                      // y = 2(s-1) meets 2 - s at s = 4/3
  {"U_short", "spec s = x U[0,1] (y + 0.5)", C, 0, 0.5},                       // s = 1: min(0.5, 1)
  {"U_late_window", "spec s = (x + 1) U[2,3] y", C, 0, 1},                     // s = 2: min(y = 2, 3 - 2 = 1)
  {"U_left_dips_before", "spec s = (y + 1.5) U[1,2] x", C, 0, 0.5},            // inf of y + 1.5 on [0,s] is 0.5 (t = 0)
  {"U_point", "spec s = x U[1.5,1.5] y", C, 0, 0.5},                           // min(y(1.5) = 1, x(1.5) = 0.5)
  {"U_zero", "spec s = x U[0,0] y", C, 0, -1},                                 // min(y(0), x(0)) = min(-1, 2)
  {"U_from_t", "spec s = (x + 1) U[0,2] y", C, 1, 4.0 / 3.0},                  // 2(s-1) = 3 - s at s = 5/3
  {"U_left_fails", "spec s = (x - 1.5) U[0,3] y", C, 0, -0.25},                // -1 + s = 0.5 - s at s = 0.75
  {"U_true_left", "spec s = true U[0,2] y", C, 0, 2},                          // F[0,2] y
  {"U_true_right", "spec s = x U[1,2] true", C, 0, 1},                         // G[0,1] x
  {"U_false_left", "spec s = false U[0,2] y", C, 0, -inf},                     // inf over [t, s] of -inf
  {"U_nested_right", "spec s = x U[0,1] F[0,1] y", C, 0, 4.0 / 3.0},           // F[0,1] y (s) = 2s meets 2 - s at s = 2/3
  // --- release (C): inf_s max(psi(s), sup_[0,s] phi)
  {"R_crossing", "spec s = (y - 1) R[0,3] x", C, 0, 1.0 / 3.0},                // 2 - s meets 2s - 3 at s = 5/3
  {"R_short", "spec s = (y - 1) R[0,1] x", C, 0, 1},                           // max(2 - s, s - 2) >= 1, at s = 1
  {"R_false_left", "spec s = false R[0,1] x", C, 0, 1},                        // G[0,1] x = x(1)
  {"R_false_right", "spec s = x R[1,2] false", C, 0, 2},                       // F[0,1] x = x(0)
  {"R_true_left", "spec s = true R[0,1] x", C, 0, inf},                        // !(false U !x)
  {"not_U", "spec s = !(x U[0,3] y)", C, 0, -2.0 / 3.0},                       // -(U_crossing), through R
  // --- predicates of t
  {"t_G", "spec s = G[0,2] (x - t)", A, 0, -3},                                // x(2) - 2
  {"t_F", "spec s = F[0,3] (x - t)", A, 0, 1},                                 // x(1) - 1
  {"t_only", "spec s = F[0,1] (t - 1.5)", A, 0, -0.5},                         // at t = 1
  {"t_from_1", "spec s = F[0,2] (x + t)", A, 1, 4},                            // x(3) + 3
  {"t_nonlinear_point", "spec s = F[2.5,2.5] ((x + 1) * t)", A, 0, 2.5},        // (0 + 1) * 2.5
  // --- nonlinear predicates: exact at window ends, not interpolated across them
  {"square_point", "spec s = F[1.5,1.5] (x * x)", A, 0, 0.25},                 // x(1.5)^2, not (4 + 1) / 2
  {"square_window", "spec s = F[0,2] (x * x)", A, 0, 4},                       // x(1)^2 at a sample
  {"square_nested_point", "spec s = F[0.5,0.5] G[1,1] (x * x)", A, 0, 0.25},   // x(1.5)^2: the end of the inner window
  // --- a trace that starts at t = 2, uneven sampling (E)
  {"late_pred", "spec s = x", E, 2, 1},                                        // x(2)
  {"late_F", "spec s = F[0,1] x", E, 2, 3},                                    // x(2.1)
  {"late_G", "spec s = G[0,3] x", E, 2, -1},                                   // x(5)
  {"late_G_between", "spec s = G[0.1,1.1] x", E, 2, 47.0 / 29.0},              // x(3.1) = 3 - 4 * 1 / 2.9
  {"late_F_less", "spec s = F[0,3.5] x < 0", E, 2, 1},                         // -x(5)
  {"late_U_tie", "spec s = (x + 2) U[1,3] x < 0", E, 2, 1},                    // s = 5: min(-x = 1, inf x + 2 = 1)
  {"late_between_samples", "spec s = G[0,0.5] x", E, 3, 3 - 4 * 1.4 / 2.9},    // x falls on [2.1, 5]: x(3.5)
  // --- unbounded operators: [t + a, inf) cut at the trace's end E, the last sample held past it
  // F, G on A (E = 4)
  {"F_inf_whole", "spec s = F[0,inf) x", A, 0, 2},                             // max on [0,4]: x(1)
  {"F_inf_from_t", "spec s = F[0,inf) x", A, 2.5, 1},                          // max on [2.5,4]: x(3)
  {"F_inf_later", "spec s = F[2,inf] x", A, 0, 1},                             // max on [2,4]; `]` closes it too
  {"F_inf_at_end", "spec s = F[0,inf) x", A, 4, 0},                            // the window is the instant 4
  {"G_inf_dip", "spec s = G[0,inf) x", A, 0, -1},                              // min on [0,4]: x(2)
  {"G_inf_from_t", "spec s = G[0,inf) x", A, 2.5, 0},                          // x(2.5) = 0 = x(4), 1 between
  {"G_inf_later", "spec s = G[3,inf) (x + 0.5)", A, 0, 0.5},                   // min on [3,4]: x(4) = 0
  // F true only late (L: x = -1 until t = 3, then up to 0.5 at 4)
  {"F_inf_late", "spec s = F[0,inf) x > 0", L, 0, 0.5},                        // x(4): the only positive stretch
  {"F_inf_late_from_t", "spec s = F[0,inf) x > 0", L, 3.5, 0.5},               // the same x(4)
  {"G_inf_late", "spec s = G[0,inf) x < 1", L, 0, 0.5},                        // 1 - x(4): the only dip is at the end
  // a dip between samples: max(x, y) on B is least where x = y, at t = 10/3, between the samples 2 and 4
  {"G_inf_dip_between_samples", "spec s = G[0,inf) (x | y)", B, 0, 1.0 / 3.0}, // not 1, the least sample value
  // the trace ends before t + a: the window sees only the last sample, held (E = 4, x(4) = 0.5 in L)
  {"F_inf_after_end", "spec s = F[6,inf) x", L, 0, 0.5},                       // x(4), not -inf
  {"G_inf_after_end", "spec s = G[6,inf) x", L, 0, 0.5},                       // x(4), not +inf
  {"F_inf_after_end_from_t", "spec s = F[1,inf) x", L, 3.5, 0.5},              // 3.5 + 1 > 4
  {"t_held_after_end", "spec s = F[6,inf) (x - t)", A, 0, -4},                 // x(4) - 4: t held at 4 too
  {"t_held_G", "spec s = G[0,inf) (5 - t)", A, 0, 1},                          // 5 - 4 at the end; later t is held
  // nesting: every subformula is constant past E, an unbounded window over it ends at E
  {"G_inf_F_inf", "spec s = G[0,inf) F[0,inf) x", A, 0, 0},                    // F x from tau falls to x(4) at tau = 4
  {"F_inf_G_inf", "spec s = F[0,inf) G[0,inf) x", A, 0, 0},                    // every G window holds x(4) = 0
  {"G_inf_F_inf_late", "spec s = G[0,inf) F[1,inf) x", L, 0, 0.5},             // every F window holds x(4) = 0.5
  {"G_inf_F_bounded", "spec s = G[0,inf) F[0,2] x", A, 0, 0},                  // tau = 4: F's window [4,6] is x(4) held
  {"G_inf_F_bounded_from_t", "spec s = G[0,inf) F[0,0.5] x", A, 0.5, -0.4},    // tau = 1.8: x(1.8) = x(2.3) = -0.4
  {"G_bounded_F_inf", "spec s = G[0,2] F[1,inf) x", A, 0, 1},                  // tau = 2: max on [3,4] = x(3)
  // until on C (E = 3): sup_s min(y(s), inf_[t,s] x), s in [t + a, 3]
  {"U_inf_crossing", "spec s = x U[0,inf) y", C, 0, 2.0 / 3.0},                // y = 2(s-1) meets 2 - s at s = 4/3
  {"U_inf_from_t", "spec s = x U[0,inf) y", C, 1, 2.0 / 3.0},                  // the same s = 4/3
  {"U_inf_late_window", "spec s = (x + 1) U[2,inf) y", C, 0, 1},               // s = 2: min(y = 2, 3 - 2 = 1)
  {"U_inf_after_end", "spec s = (x + 3) U[5,inf) y", C, 0, 1},                 // s past 3: min(y(3) = 1, inf x + 3 = 2)
  {"U_inf_after_end_left", "spec s = x U[5,inf) y", C, 0, -1},                 // min(y(3) = 1, inf on [0,3] of x = -1)
  {"U_inf_true_right", "spec s = x U[1,inf) true", C, 0, 1},                   // G[0,1] x = x(1)
  // release on C: inf_s max(psi(s), sup_[t,s] phi), s in [t + a, 3]
  {"R_inf_crossing", "spec s = (y - 1) R[0,inf) x", C, 0, 1.0 / 3.0},          // 2 - s meets 2s - 3 at s = 5/3
  {"R_inf_after_end", "spec s = (y - 1) R[5,inf) x", C, 0, 1},                 // max(x(3) = -1, sup y - 1 = 1)
  {"R_inf_false_left", "spec s = false R[0,inf) x", C, 0, -1},                 // G[0,inf) x = x(3)
  {"not_U_inf", "spec s = !(x U[0,inf) y)", C, 0, -2.0 / 3.0},                 // -(U_inf_crossing), through R
  // RTAMT's dense-time offline tests (rtamt tests/python/semantics/test_stl_dense_time_offline_evaluation.py,
  // test_always / test_eventually / test_until) for its unbounded `always`, `eventually` and `until` on
  // a = 2.5, 4, -1.2, 1.7 at t = 0, 0.7, 1.3, 2.1 (RTAMT holds samples constant: it agrees with the
  // interpolated trace at these instants, the extremes being at samples):
  //   G(a) = [[0, -1.2], [2.1, 1.7]], F(a) = [[0, 4], [1.3, 1.7], [2.1, 1.7]]; a until b = 2 for a = 2, b = 4.
  {"rtamt_always", "spec s = G[0,inf) x", R, 0, -1.2},
  {"rtamt_always_last", "spec s = G[0,inf) x", R, 2.1, 1.7},
  {"rtamt_eventually", "spec s = F[0,inf) x", R, 0, 4},
  {"rtamt_eventually_later", "spec s = F[0,inf) x", R, 1.3, 1.7},
  {"rtamt_eventually_last", "spec s = F[0,inf) x", R, 2.1, 1.7},
  {"rtamt_until", "spec s = x U[0,inf) y", "t,x,y\n0,2,4\n5,2,4\n", 0, 2},
};
// clang-format on

void PrintTo(const Case& c, std::ostream* os) { *os << c.spec << " at t = " << c.t; }

class MonitorHand : public ::testing::TestWithParam<Case> {};

TEST_P(MonitorHand, Robustness) {
  const Case& c = GetParam();
  const double r = monitor(c.spec, c.trace, c.t);
  if (std::isinf(c.expected))
    EXPECT_EQ(r, c.expected) << c.spec;
  else
    EXPECT_NEAR(r, c.expected, 1e-9) << c.spec;
}

INSTANTIATE_TEST_SUITE_P(monitor, MonitorHand, ::testing::ValuesIn(cases),
                         [](const ::testing::TestParamInfo<Case>& p) { return std::string(p.param.name); });

TEST(monitor_api, TakesAFormulaAndStateNames) {
  auto m = model_of("spec s = F[0,1] y");
  auto tr = hjc::parse_trace_csv("t,y\n0,1\n1,2\n", "tr.csv");
  EXPECT_EQ(hjc::state_names(m.system), (std::vector<std::string>{"x", "y"}));
  // only the states the formula reads need a column (x has none here)
  EXPECT_DOUBLE_EQ(hjc::robustness(m.specs[0].formula, {"x", "y"}, tr), 2.0);
}

TEST(monitor_api, ColumnOrderDoesNotMatter) {
  EXPECT_NEAR(monitor("spec s = x - y", "t,y,x\n0,1,5\n"), 4, 1e-12);  // one sample, horizon 0
}

TEST(monitor_errors, MissingColumnNamesItAndTheColumns) {
  EXPECT_EQ(error_of("spec s = F[0,1] y", "t,x\n0,1\n1,2\n"), "tr.csv: no column 'y' (the columns are t, x)");
}

TEST(monitor_errors, TraceShorterThanTheHorizonNamesBothTimes) {
  EXPECT_EQ(error_of("spec s = F[0,2] G[0,1.5] x", "t,x\n0,1\n3,2\n"),
            "tr.csv: the trace ends at t = 3 but the spec looks at it until t = 3.5 (its horizon 3.5 from t = 0)");
  EXPECT_EQ(error_of("spec s = x U[0,2] x", "t,x\n0,1\n3,2\n", 1.5),
            "tr.csv: the trace ends at t = 3 but the spec looks at it until t = 3.5 (its horizon 2 from t = 1.5)");
  EXPECT_EQ(error_of("spec s = F[0,3] x", "t,x\n0,1\n3,2\n"), "");  // exactly long enough
}

// Unbounded operators read the trace to its end whatever its length; a
// bounded window outside them must still be covered, one below them need not.
TEST(monitor_errors, UnboundedOperatorsNeedNoHorizon) {
  EXPECT_EQ(error_of("spec s = F[0,inf) x", "t,x\n0,1\n"), "");          // one sample: x(0)
  EXPECT_EQ(error_of("spec s = F[0,inf) G[0,5] x", "t,x\n0,1\n3,2\n"), "");  // below: the last sample held
  EXPECT_EQ(error_of("spec s = G[0,5] F[0,inf) x", "t,x\n0,1\n3,2\n"),
            "tr.csv: the trace ends at t = 3 but the spec looks at it until t = 5 (its horizon 5 from t = 0; its "
            "unbounded operators read the trace to its end)");
  EXPECT_EQ(error_of("spec s = F[0,inf) x", "t,x\n0,1\n3,2\n", 4),
            "tr.csv: the trace ends at t = 3 but the spec looks at it until t = 4 (its horizon 0 from t = 4; its "
            "unbounded operators read the trace to its end)");
}

TEST(monitor_api, HasUnbounded) {
  auto m = model_of("spec a = F[0,2] x\nspec b = x & G[0,1] (y U[1,inf) x)\nspec c = x");
  EXPECT_FALSE(hjc::has_unbounded(m.specs[0].formula));
  EXPECT_TRUE(hjc::has_unbounded(m.specs[1].formula));
  EXPECT_FALSE(hjc::has_unbounded(m.specs[2].formula));
}

// A negative control: [a, inf) is not a bounded window ending at the last
// sample. As F[0,4] (the trace's span from 0), G F[0,inf) x from t = 0 would
// ask for the trace until t = 8 and be refused; as "false past the end" the
// inner F[1,inf) would be -inf near the end and so would G of it.
TEST(monitor_api, UnboundedIsNotTheLastSamplesHorizon) {
  const char* const trace = "t,x\n0,-1\n3,-1\n4,0.5\n";
  EXPECT_NE(error_of("spec s = G[0,4] F[0,4] x", trace), "");
  EXPECT_DOUBLE_EQ(monitor("spec s = G[0,inf) F[0,inf) x", trace), 0.5);  // F from tau always sees x(4)
  EXPECT_DOUBLE_EQ(monitor("spec s = G[0,inf) F[1,inf) x", trace), 0.5);  // not -inf
  EXPECT_DOUBLE_EQ(monitor("spec s = F[0,inf) x", trace, 2), 0.5);        // from t = 2: [2, 4], not [2, 6]
}

// Past the end every predicate is held, so an unbounded window over a long
// trace costs no more than the trace (a window per instant would be quadratic).
TEST(monitor_api, UnboundedOnThousandsOfSamples) {
  hjc::Trace tr({"t", "x", "y"});
  for (int i = 0; i <= 20000; ++i) {
    const double t = i * 0.001;
    tr.append({t, std::sin(7 * t), std::cos(3 * t)});
  }
  auto m = model_of("spec s = G[0,inf) (F[0,inf) x > 0.5 & (y > -2 U[1,inf) x < 0)) | F[1,inf) G[0,0.5] y");
  EXPECT_TRUE(std::isfinite(hjc::robustness(m, "s", tr)));
}

TEST(monitor_errors, TraceStartingAfterTheTime) {
  EXPECT_EQ(error_of("spec s = x", E), "tr.csv: the trace starts at t = 2, after t = 0 where the spec is evaluated");
}

TEST(monitor_errors, PredicateThatIsNotANumber) {
  EXPECT_EQ(error_of("pred p = log(x)\nspec s = F[0,1] p", "t,x\n0,1\n1,-1\n"),
            "tr.csv: the predicate `p` is not a number at t = 1");
  EXPECT_EQ(error_of("spec s = G[0,1] x", "t,x\n0,1\n1,inf\n"), "tr.csv: the predicate `x` is +inf at t = 1");
}

TEST(monitor_errors, UnknownSpecListsTheSpecs) {
  auto m = model_of("spec a = x\nspec b = y");
  auto tr = hjc::parse_trace_csv("t,x,y\n0,1,2\n", "tr.csv");
  try {
    hjc::robustness(m, "c", tr);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "no spec named 'c' (the file has: a, b)");
  }
}

TEST(monitor_errors, EmptyTrace) {
  auto m = model_of("spec s = x");
  hjc::Trace tr({"t", "x"});
  EXPECT_THROW(hjc::robustness(m, "s", tr), hjc::TraceError);
}

// A long trace of a nested spec: the monitor stays linear (this takes
// milliseconds; a quadratic kernel would take seconds).
TEST(monitor_api, ThousandsOfSamplesAreFast) {
  hjc::Trace tr({"t", "x", "y"});
  for (int i = 0; i <= 20000; ++i) {
    const double t = i * 0.001;
    tr.append({t, std::sin(7 * t) + 0.3 * std::sin(131 * t), std::cos(3 * t)});
  }
  auto m = model_of("spec s = G[0,5] (F[0,2] x > 0.5 & (y > -2 U[0,3] x < 0)) | F[1,4] G[0,0.5] y");
  const double r = hjc::robustness(m, "s", tr);
  EXPECT_TRUE(std::isfinite(r));
}

}  // namespace
