// The error estimate (`hjc compile --error-estimate`, docs/accuracy.md
// "Error bars") against exact solutions, and where a user reads it: the
// file's error datasets (and none without the flag), the library's
// Solution::error, `eval`'s three verdicts, `certify`'s margin, the compile
// summary, the spec's `error estimate`, and the refusals.
#include "hjc/hjc.hpp"

#include "compiler/estimate/coarse_solve.hpp"
#include "run.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace {

using namespace hjc::test;

constexpr const char* kDisk = R"(system plane {
  state {
    x in [-2, 2] nodes 81
    y in [-2, 2] nodes 81
  }
  control u[2] in ball(0, 1)
  dynamics {
    x' = u[0]
    y' = u[1]
  }
}
pred disk = 0.5 - norm(x, y)
spec reach = F[0,1] disk
)";

constexpr const char* kDoubleIntegrator = R"(system di {
  state {
    x in [-2, 2] nodes 81
    v in [-2, 2] nodes 81
  }
  control u in [-1, 1]
  dynamics {
    x' = v
    v' = u
  }
}
pred inside = 1 - abs(x)
spec stay = G[0,5] inside
)";

hjc::Solution solved(const std::string& text, const std::string& spec, hjc::SolveOptions o = {}) {
  auto model = hjc::build_model(hjc::parse_string(text, spec + ".stl").take());
  auto plan = hjc::plan(model, spec);
  o.threads = 2;
  o.error_estimate = true;
  if (!o.output_every && !o.output_times) o.output_times = std::vector<double>{};
  return hjc::solve(model, plan, o);
}

std::string read_text(const std::string& path) { return slurp(path); }

/// How the estimate of V(., 0) compares with the exact value at the nodes.
struct Calibration {
  double covered = 0;       // share of the nodes where |V - exact| <= e
  double median_ratio = 0;  // of e / |V - exact| where |V - exact| > 1e-3
  std::size_t wrong_sign = 0;  // nodes with |V| > e whose sign is not the exact value's
};

Calibration calibrate(const hjc::Solution& sol, const std::function<double(const std::vector<double>&)>& exact) {
  const auto& axes = sol.axes();
  const auto& V = sol.data().answer.values;
  const auto& E = sol.data().answer.errors;
  EXPECT_EQ(E.size(), V.size());
  Calibration c;
  std::vector<double> ratios;
  std::size_t covered = 0;
  for (std::size_t flat = 0; flat < V.size(); ++flat) {
    std::vector<double> x(axes.size());
    std::size_t rest = flat;
    for (std::size_t k = axes.size(); k-- > 0;) {
      x[k] = axes[k].coord(rest % axes[k].nodes);
      rest /= axes[k].nodes;
    }
    const double want = exact(x), err = std::abs(V[flat] - want);
    covered += err <= E[flat] ? 1 : 0;
    if (err > 1e-3) ratios.push_back(E[flat] / err);
    if (std::abs(V[flat]) > E[flat] && (V[flat] > 0) != (want > 0)) ++c.wrong_sign;
  }
  c.covered = static_cast<double>(covered) / static_cast<double>(V.size());
  std::nth_element(ratios.begin(), ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2), ratios.end());
  c.median_ratio = ratios.empty() ? 0 : ratios[ratios.size() / 2];
  return c;
}

bool has_link(hid_t f, const char* name) { return H5Lexists(f, name, H5P_DEFAULT) > 0; }

}  // namespace

// The disk: V = min(0.5, 1.5 - |x|), a kink on |x| = 1 (docs/accuracy.md,
// section 1). The calibration table's 81 x 81 row: the median was 4.14
// with Richardson at order 1 everywhere, 3.31 with the observed order.
TEST(ErrorEstimate, CoversTheDisksExactError) {
  const auto sol = solved(kDisk, "reach");
  ASSERT_TRUE(sol.has_error_estimate());
  const auto c = calibrate(sol, [](const std::vector<double>& x) { return std::min(0.5, 1.5 - std::hypot(x[0], x[1])); });
  std::printf("disk 81^2: covered %.4f, median e / error %.2f, wrong signs %zu\n", c.covered, c.median_ratio,
              c.wrong_sign);
  EXPECT_GE(c.covered, 0.95);
  EXPECT_LE(c.median_ratio, 4.0);
  EXPECT_GE(c.median_ratio, 1.0);
  EXPECT_EQ(c.wrong_sign, 0u);
}

// Counter-Example 1: V = max(min(1, 1 - x), -3 - x) exactly (a plateau of
// the target's peak carried left, first order in dx).
TEST(ErrorEstimate, CoversCounterExampleOnesPlateau) {
  hjc::SolveOptions o;
  o.axis_nodes = {{"x", 301}};
  const auto sol = solved(read_text(spec_path("line.stl")), "gra", o);
  const auto c = calibrate(sol, [](const std::vector<double>& x) { return std::max(std::min(1.0, 1 - x[0]), -3 - x[0]); });
  std::printf("line 301: covered %.4f, median e / error %.2f\n", c.covered, c.median_ratio);
  EXPECT_GE(c.covered, 0.95);
  EXPECT_LE(c.median_ratio, 5.0);
  EXPECT_EQ(c.wrong_sign, 0u);
  // at x = -2, where the exact value is 1 and the grid's 0.984
  const double v = sol.value({-2.0}), e = sol.error({-2.0});
  EXPECT_LE(std::abs(v - 1.0), e);
  EXPECT_LT(e, 0.05);
  EXPECT_EQ(hjc::verdict(v, e, false), "satisfiable");
}

// The double integrator G[0,5] |x| < 1: V = 1 - max(|x|, |x + v|v|/2|).
// The median was 3.78 with order 1 everywhere, 2.47 with the observed order.
TEST(ErrorEstimate, CoversTheDoubleIntegratorsExactError) {
  const auto sol = solved(kDoubleIntegrator, "stay");
  const auto c = calibrate(sol, [](const std::vector<double>& x) {
    return 1 - std::max(std::abs(x[0]), std::abs(x[0] + x[1] * std::abs(x[1]) / 2));
  });
  std::printf("double integrator 81^2: covered %.4f, median e / error %.2f\n", c.covered, c.median_ratio);
  EXPECT_GE(c.covered, 0.95);
  EXPECT_LE(c.median_ratio, 3.0);
  EXPECT_EQ(c.wrong_sign, 0u);
}

// Between the nodes e is the largest of the cell's corners, and between
// two snapshots the larger of theirs.
TEST(ErrorEstimate, BetweenNodesAndSnapshotsItIsTheLargestAround) {
  hjc::SolveOptions o;
  o.output_every = 0.5;
  const auto sol = solved(kDisk, "reach", o);
  const auto& axes = sol.axes();
  const auto& E = sol.data().answer.errors;
  const double h = axes[0].spacing();
  const std::size_t i = 30, j = 50;  // a cell near the kink circle
  const std::vector<double> x{axes[0].coord(i) + 0.3 * h, axes[1].coord(j) + 0.6 * h};
  const double corners = std::max({E[i * 81 + j], E[(i + 1) * 81 + j], E[i * 81 + j + 1], E[(i + 1) * 81 + j + 1]});
  EXPECT_EQ(sol.error(x), corners);
  EXPECT_EQ(sol.error({axes[0].coord(i), axes[1].coord(j)}), E[i * 81 + j]);
  EXPECT_EQ(sol.error(x, 0.25), std::max(sol.error(x, 0.0), sol.error(x, 0.5)));
  EXPECT_GE(sol.error(x, 0.5), 0.0);
}

// A solve that streams its file stores the same errors as one kept in
// memory and saved; a file without the flag has no error dataset or
// attribute, and the flag changes none of V's arrays.
TEST(ErrorEstimate, TheFileHoldsTheErrorsOnlyWithTheFlag) {
  const auto dir = scratch_dir("error_estimate_file");
  const std::string with = (dir / "with.h5").string(), without = (dir / "without.h5").string();
  ASSERT_EQ(run_hjc("compile " + spec_path("drone.stl") + " -q -o '" + with + "' --error-estimate", dir).rc, 0);
  ASSERT_EQ(run_hjc("compile " + spec_path("drone.stl") + " -q -o '" + without + "'", dir).rc, 0);
  {
    const hid_t f = H5Fopen(without.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_FALSE(has_link(f, "error"));
    EXPECT_FALSE(has_link(f, "stages/0/errors"));
    EXPECT_EQ(H5Aexists(f, "error_estimate"), 0);
    EXPECT_EQ(H5Aexists(f, "error_order"), 0);
    H5Fclose(f);
  }
  {
    const hid_t f = H5Fopen(with.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_TRUE(has_link(f, "error"));
    EXPECT_TRUE(has_link(f, "stages/0/errors"));
    EXPECT_GT(H5Aexists(f, "error_estimate"), 0);
    EXPECT_GT(H5Aexists(f, "error_order"), 0);
    const hid_t ds = H5Dopen2(f, "error", H5P_DEFAULT);
    const hid_t type = H5Dget_type(ds);
    EXPECT_EQ(H5Tget_class(type), H5T_FLOAT);
    EXPECT_EQ(H5Tget_size(type), 4u);  // float32
    H5Tclose(type);
    H5Dclose(ds);
    H5Fclose(f);
  }
  const auto a = hjc::rt::read_value_file(with), b = hjc::rt::read_value_file(without);
  ASSERT_TRUE(a.error.has_value());
  EXPECT_FALSE(b.error.has_value());
  // the drone's 121 x 121 grid is coarsened twice: the order observed per node, from 61 x 61 and 31 x 31
  EXPECT_NE(a.error->method.find("order p observed per node"), std::string::npos) << a.error->method;
  EXPECT_NE(a.error->method.find("61 x 61 and a 31 x 31 grid"), std::string::npos) << a.error->method;
  EXPECT_EQ(a.error->order, 1.0);  // the refinement advice's
  EXPECT_EQ(a.answer.values, b.answer.values);
  ASSERT_EQ(a.stages.size(), b.stages.size());
  for (std::size_t k = 0; k < a.stages.size(); ++k) {
    ASSERT_EQ(a.stages[k].snapshots.size(), b.stages[k].snapshots.size());
    for (std::size_t m = 0; m < a.stages[k].snapshots.size(); ++m) {
      EXPECT_EQ(a.stages[k].snapshots[m].values, b.stages[k].snapshots[m].values);
      EXPECT_EQ(a.stages[k].snapshots[m].errors.size(), a.stages[k].snapshots[m].values.size());
      EXPECT_TRUE(b.stages[k].snapshots[m].errors.empty());
    }
  }
  EXPECT_EQ(nlohmann::json::parse(b.settings_json).count("error_estimate"), 0u);
  EXPECT_TRUE(nlohmann::json::parse(a.settings_json).at("error_estimate").get<bool>());

  // the same errors from a solve kept in memory and saved
  auto model = hjc::build_model(hjc::parse_file(spec_path("drone.stl")).take());
  const auto sol = hjc::solve(model, hjc::plan(model, "comm_or_land"),
                              hjc::SolveOptions{.threads = 1, .error_estimate = true});
  EXPECT_EQ(sol.data().answer.errors, a.answer.errors);
  const std::string saved = (dir / "saved.h5").string();
  sol.save(saved);
  const auto c = hjc::rt::read_value_file(saved);
  for (std::size_t k = 0; k < a.stages.size(); ++k)
    for (std::size_t m = 0; m < a.stages[k].snapshots.size(); ++m)
      EXPECT_EQ(c.stages[k].snapshots[m].errors, a.stages[k].snapshots[m].errors) << k << " " << m;
  EXPECT_THROW((void)hjc::Solution::load(without).error({0.0, 0.0}), std::invalid_argument);
}

// eval: V +- e and three verdicts, in text and JSON, and how much finer a
// grid should settle an uncertain sign. Without the estimate, as before.
TEST(ErrorEstimate, EvalSaysWhereTheSignIsUncertain) {
  const auto dir = scratch_dir("error_estimate_eval");
  const std::string file = (dir / "drone.h5").string();
  ASSERT_EQ(run_hjc("compile " + spec_path("drone.stl") + " -q -o '" + file + "' --error-estimate", dir).rc, 0);
  const auto sol = hjc::Solution::load(file);
  // a node of each kind: V > e, V < -e, |V| <= e (with V != 0)
  const auto& axes = sol.axes();
  const auto& V = sol.data().answer.values;
  const auto& E = sol.data().answer.errors;
  std::string kind_point[3];
  for (std::size_t i = 0; i < V.size(); ++i) {
    const int kind = V[i] > E[i] ? 0 : V[i] < -E[i] ? 1 : 2;
    if (!kind_point[kind].empty() || V[i] == 0) continue;
    kind_point[kind] = fmt::format("px={:.17g},py={:.17g}", axes[0].coord(i / axes[1].nodes),
                                   axes[1].coord(i % axes[1].nodes));
  }
  ASSERT_FALSE(kind_point[2].empty()) << "no node where the sign is uncertain";
  const auto in = eval_json(file, kind_point[0], dir), out = eval_json(file, kind_point[1], dir);
  EXPECT_EQ(in["verdict"], "satisfiable");
  EXPECT_TRUE(in["satisfiable"].get<bool>());
  EXPECT_GT(in["value"].get<double>(), in["error"].get<double>());
  EXPECT_EQ(out["verdict"], "unsatisfiable");
  EXPECT_LT(out["value"].get<double>(), -out["error"].get<double>());
  const auto near = eval_json(file, kind_point[2], dir);
  const double v = near["value"].get<double>(), e = near["error"].get<double>();
  ASSERT_LE(std::abs(v), e) << near.dump();
  EXPECT_EQ(near["verdict"], "uncertain");
  EXPECT_FALSE(near["satisfiable"].get<bool>());
  EXPECT_DOUBLE_EQ(near["refine_per_axis"].get<double>(), std::max(1.0, e / std::abs(v)));  // order 1
  EXPECT_EQ(near["refine_nodes"]["px"].get<int>(),
            static_cast<int>(std::ceil(120 * std::max(1.0, e / std::abs(v)) - 1e-9)) + 1);

  auto r = run_hjc("eval '" + file + "' --at " + kind_point[2], dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find(fmt::format("V = {:.6g} \u00b1 {:.3g}", v, e)), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("uncertain at this resolution: |V| <= e"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("should settle the sign"), std::string::npos) << r.out;
  r = run_hjc("eval '" + file + "' --at " + kind_point[0], dir);
  EXPECT_NE(r.out.find("satisfiable: V > e"), std::string::npos) << r.out;
  r = run_hjc("eval '" + file + "' --at " + kind_point[1], dir);
  EXPECT_NE(r.out.find("not satisfiable: V < -e"), std::string::npos) << r.out;
  r = run_hjc("eval '" + file + "' --at " + kind_point[0] + " --at " + kind_point[2], dir);  // a table: an e column
  EXPECT_NE(r.out.find("  e  "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("uncertain"), std::string::npos) << r.out;

  // a file without the estimate reads as before: no error, a two-way verdict
  const std::string plain = (dir / "plain.h5").string();
  ASSERT_EQ(run_hjc("compile " + spec_path("drone.stl") + " -q -o '" + plain + "'", dir).rc, 0);
  const auto old = eval_json(plain, kind_point[2], dir);
  EXPECT_EQ(old.count("error"), 0u);
  EXPECT_EQ(old["verdict"], v > 0 ? "satisfiable" : "unsatisfiable");
  r = run_hjc("eval '" + plain + "' --at " + kind_point[0], dir);
  EXPECT_EQ(r.out.find("\u00b1"), std::string::npos) << r.out;
}

// certify: without --margin each state's e is its margin, and the states
// with |V| <= e are counted apart; --margin replaces it.
TEST(ErrorEstimate, CertifyTakesTheErrorAsItsMargin) {
  const auto dir = scratch_dir("error_estimate_certify");
  const std::string file = (dir / "drone.h5").string();
  ASSERT_EQ(run_hjc("compile " + spec_path("drone.stl") + " -q -o '" + file + "' --error-estimate", dir).rc, 0);
  auto r = run_hjc("certify '" + file + "' --samples 300 --seed 3 --random 0 --json -q", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["margin"], "error estimate");
  const std::size_t pos = j["positive"]["n"], neg = j["negative"]["n"], unc = j["uncertain"]["n"];
  EXPECT_EQ(pos + neg + unc, 300u);
  EXPECT_GT(unc, 0u);
  EXPECT_EQ(j["positive"]["satisfied"].get<std::size_t>(), pos);
  EXPECT_EQ(j["negative"]["falsified"].get<std::size_t>(), neg);
  // the same states by hand: |V| <= e
  auto sol = hjc::Solution::load(file);
  hjc::PlanController controller(sol);
  hjc::CertifyOptions o;
  o.samples = 300;
  o.seed = 3;
  o.random_disturbances = 0;
  o.error_margin = true;
  const auto c = hjc::certify(controller, [&](const hjc::Trace& tr) { return hjc::robustness(sol.model(), sol.spec_name(), tr); }, o);
  EXPECT_EQ(c.uncertain, unc);
  EXPECT_EQ(c.positive, pos);

  r = run_hjc("certify '" + file + "' --samples 300 --seed 3 --random 0 -q", dir);
  EXPECT_NE(r.out.find("|V| <= e (uncertain at this resolution): " + std::to_string(unc) + " states"), std::string::npos)
      << r.out;
  r = run_hjc("certify '" + file + "' --samples 300 --seed 3 --random 0 --margin 0 --json -q", dir);
  const auto zero = nlohmann::json::parse(r.out);
  EXPECT_EQ(zero["margin"].get<double>(), 0.0);
  EXPECT_EQ(zero["positive"]["n"].get<std::size_t>() + zero["negative"]["n"].get<std::size_t>(), 300u);
}

// The compile summary: the largest and median e of V(., 0) and the share
// of the grid where the sign is uncertain, in text and JSON.
TEST(ErrorEstimate, TheCompileSummaryGivesItsFigures) {
  const auto dir = scratch_dir("error_estimate_summary");
  const std::string file = (dir / "drone.h5").string();
  auto r = run_hjc("compile " + spec_path("drone.stl") + " -o '" + file + "' --error-estimate --json", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("error estimate of V(., 0) (against 61 x 61 and 31 x 31 grids, at the order observed, solved in "),
            std::string::npos)
      << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& e = j["error"];
  const auto sol = hjc::Solution::load(file);
  const auto& E = sol.data().answer.errors;
  const auto& V = sol.data().answer.values;
  EXPECT_EQ(e["max"].get<double>(), *std::max_element(E.begin(), E.end()));
  EXPECT_LE(e["median"].get<double>(), e["max"].get<double>());
  std::size_t uncertain = 0;
  for (std::size_t i = 0; i < V.size(); ++i) uncertain += std::abs(V[i]) <= E[i] ? 1 : 0;
  EXPECT_DOUBLE_EQ(e["uncertain_share"].get<double>(), static_cast<double>(uncertain) / static_cast<double>(V.size()));
  EXPECT_EQ(e["coarse_nodes"], nlohmann::json::array({61, 61}));
  EXPECT_EQ(e["coarser_nodes"], nlohmann::json::array({31, 31}));
  r = run_hjc("compile " + spec_path("drone.stl") + " -o '" + file + "' --json -q", dir);
  EXPECT_EQ(nlohmann::json::parse(r.out).count("error"), 0u);
}

// The spec's solve block turns it on (and `error none` off); too few nodes
// for a coarser grid is a clear error that leaves no file.
TEST(ErrorEstimate, TheSolveBlockAndItsRefusals) {
  const auto dir = scratch_dir("error_estimate_block");
  std::string text = read_text(spec_path("line.stl"));
  const std::string on = text + "solve { error estimate }\n";
  auto model = hjc::build_model(hjc::parse_string(on, "line.stl").take());
  EXPECT_TRUE(hjc::resolve_settings(model, "gra", {}).error_estimate);
  EXPECT_FALSE(hjc::resolve_settings(model, "gra", {.error_estimate = false}).error_estimate);  // the caller wins
  model = hjc::build_model(hjc::parse_string(on + "solve gra { error none }\n", "line.stl").take());
  EXPECT_FALSE(hjc::resolve_settings(model, "gra", {}).error_estimate);

  const auto r = run_hjc("compile " + spec_path("line.stl") + " --spec gra --nodes 4 --error-estimate -o '" +
                             (dir / "x.h5").string() + "'",
                         dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("axis x has 4 nodes: use at least 5"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.h5"));

  // 7 nodes: a coarser grid of 4, but none coarser again: order 1 everywhere, and the file says so
  hjc::SolveOptions o;
  o.axis_nodes = {{"x", 7}};
  const auto sol = solved(text, "gra", o);
  ASSERT_TRUE(sol.has_error_estimate());
  EXPECT_NE(sol.data().error->method.find("too small for a third grid"), std::string::npos) << sol.data().error->method;
}

// An unbounded window converges on the coarser grids to their own precision:
// twice the tolerance per halving of the nodes. Air3D forever converges on
// its grid after 4 s at 0.001, where 26 x 20 x 25 still moves by 0.0014 after
// 60 s (the longest it may take): with the finer grid's tolerance the whole
// compile failed.
TEST(ErrorEstimate, AnUnboundedWindowConvergesOnTheCoarserGridsAtTheirOwnPrecision) {
  hjc::ResolvedSettings s;
  s.axes = {{"x", 0, 1, 41, false}};
  s.converge.tolerance = 1e-3;
  EXPECT_DOUBLE_EQ(hjc::estimate::coarse_settings(s).converge.tolerance, 2e-3);
  ASSERT_TRUE(hjc::estimate::coarser_settings(s));
  EXPECT_DOUBLE_EQ(hjc::estimate::coarser_settings(s)->converge.tolerance, 4e-3);

  const auto dir = scratch_dir("error_estimate_forever");
  const auto r = run_hjc("compile " + spec_path("air3d_forever.stl") + " --error-estimate -o '" +
                             (dir / "f.h5").string() + "'",
                         dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("error estimate of V(., 0) (against 26 x 20 x 25 and 13 x 10 x 13 grids"), std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::exists(dir / "f.h5"));
}

// A failure on the coarser grid alone (here a target that is NaN at a node
// of 20 that none of 40 is, x = 1/19) is said of that grid, with the way
// out; the main grid solves the same spec, and no file is left.
TEST(ErrorEstimate, AFailureOnTheCoarserGridNamesIt) {
  const std::string text =
      "system s {\n  state {\n    x in [0, 1] nodes 40\n  }\n  control u in [-1, 1]\n  dynamics { x' = u }\n}\n"
      "pred p = (0.5 - abs(x - 0.5)) * ((x - 1/19) / (x - 1/19))\nspec a = F[0,1] p\n";
  auto model = hjc::build_model(hjc::parse_string(text, "nan.stl").take());
  const auto plan = hjc::plan(model, "a");
  EXPECT_NO_THROW((void)hjc::solve(model, plan, {.threads = 1}));
  try {
    (void)solved(text, "a");
    FAIL() << "the coarser grid's NaN passed";
  } catch (const hjc::SolveFailure& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("the error estimate's coarser grid (20) failed, before the main grid's solve: ", 0), 0u) << m;
    EXPECT_NE(m.find("target r is -nan at node 1 (x=0.0526316)"), std::string::npos) << m;
    EXPECT_NE(m.find("compile without --error-estimate for V alone"), std::string::npos) << m;
    EXPECT_FALSE(e.interrupted);
  }
  const auto dir = scratch_dir("error_estimate_coarse_nan");
  std::ofstream(dir / "nan.stl") << text;
  const std::string args =
      "compile '" + (dir / "nan.stl").string() + "' --error-estimate -o '" + (dir / "n.h5").string() + "'";
  const auto r = run_hjc(args, dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("the error estimate's coarser grid (20) failed"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "n.h5"));
}

// The warehouse story with B parked (docs/accuracy.md, section 4: exact
// V(x0) = -0.4) at 21 x 11 x 21 x 11 nodes, where the lane beside B is
// narrower than two cells of ay: V(x0) = -0.580, 0.180 below, and the two
// grids (21 and 11 nodes) agree there within 0.06. The closing over 5^d
// nodes takes the difference from where they do not, and covers it (the
// closing over 3^d gave e = 0.119); the verdict stays right.
TEST(ErrorEstimate, CoversTheParkedRobotsLaneOnTheStorysCoarseGrid) {
  const auto dir = scratch_dir("error_estimate_story");
  const auto file = dir / "parked.h5";
  const auto r = run_hjc("compile " + spec_path("warehouse_story_b_frozen.stl") +
                             " --spec either --nodes ax=21,ay=11,bx=21,by=11 --every 60 --error-estimate -q -o '" +
                             file.string() + "'",
                         dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = eval_json(file, "ax=3,ay=2.5,bx=9,by=2.5", dir);
  const double v = j["value"], e = j["error"];
  EXPECT_GT(std::abs(v - -0.4), 0.15) << v;  // the coarse grid's error this test is about
  EXPECT_GE(e, std::abs(v - -0.4)) << "V = " << v << " e = " << e;
  EXPECT_EQ(j["verdict"], "unsatisfiable");
}
