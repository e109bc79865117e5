// hjc::plot::make_figure on value functions solved in-process: what a
// picture will show (the slice, the predicates and their names, the zero
// crossings, traces, the title) and the checks, without PLplot.
#include "plot/plot.hpp"
#include "plot/legend_layout.hpp"

#include "hjc/hjc.hpp"

#include "boat.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using hjc::plot::Figure;
using hjc::plot::Options;
using hjc::plot::PlotError;

using hjc::test::kBoat;  // tests/plot/boat.hpp

hjc::Solution solved(const std::string& spec) {
  hjc::Model model = hjc::build_model(hjc::parse_string(kBoat, "boat.stl").take());
  return hjc::solve(model, hjc::plan(model, spec), hjc::SolveOptions{.threads = 1});
}

const hjc::Solution& dock() {
  static const hjc::Solution s = solved("dock");
  return s;
}

std::vector<std::string> labels(const std::vector<hjc::plot::Layer>& layers) {
  std::vector<std::string> out;
  for (const auto& l : layers) out.push_back(l.label);
  return out;
}

/// The message of the PlotError `f` throws (and whether it is a usage error).
template <class F>
std::pair<std::string, bool> error_of(F f) {
  try {
    f();
  } catch (const PlotError& e) {
    return {e.what(), e.usage()};
  }
  return {"(no error)", false};
}

TEST(Figure, TwoDHasTheNodesTheHeatMapAndThePredicatesByName) {
  const Figure f = hjc::plot::make_figure(dock(), "boat.h5", Options{});
  EXPECT_EQ(f.dims, 2);
  EXPECT_EQ(f.title, "dock: V at t = 0");
  EXPECT_EQ(f.xlabel, "x");
  EXPECT_EQ(f.ylabel, "y");
  EXPECT_EQ(f.value.xs.size(), 41u);
  EXPECT_EQ(f.value.ys.size(), 41u);
  EXPECT_EQ(f.image.xs.size(), 160u);  // a coarse grid is resampled for the heat map
  EXPECT_LT(f.vmin, 0.0);
  EXPECT_NEAR(f.vmax, 0.5, 0.02);
  EXPECT_EQ(labels(f.preds), (std::vector<std::string>{"arena", "goal"}));
  for (const auto& p : f.preds) EXPECT_TRUE(p.crosses_zero) << p.label;
  // the goal's field is its expression: 0.5 at (1, 0)
  const auto& goal = f.preds[1].field;
  const auto i = static_cast<std::size_t>(std::lround((1.0 - goal.xs.front()) / (goal.xs[1] - goal.xs[0])));
  const auto j = static_cast<std::size_t>(std::lround((0.0 - goal.ys.front()) / (goal.ys[1] - goal.ys[0])));
  EXPECT_NEAR(goal.at(i, j), 0.5, 1e-12);
  // V's sign changes where 1.5 = |(x, 0) - (1, 0)| on the row y = 0 (node 20)
  std::vector<double> zeros;
  for (std::size_t a = 0; a + 1 < 41; ++a) {
    const double v0 = f.value.at(a, 20), v1 = f.value.at(a + 1, 20);
    if (v0 * v1 < 0) zeros.push_back(f.value.xs[a] + (f.value.xs[a + 1] - f.value.xs[a]) * v0 / (v0 - v1));
  }
  ASSERT_EQ(zeros.size(), 2u);
  EXPECT_NEAR(zeros[0], -0.5, 0.03);
  EXPECT_NEAR(zeros[1], 2.5, 0.03);
}

TEST(Figure, NegatedAndInlinePredicatesAreDrawnOnceEach) {
  const Figure f = hjc::plot::make_figure(solved("shy"), "shy.h5", Options{});
  ASSERT_EQ(f.preds.size(), 2u) << testing::PrintToString(labels(f.preds));
  EXPECT_EQ(f.preds[0].label, "goal");  // !goal: the zero set of goal
  EXPECT_NE(f.preds[1].label.find('x'), std::string::npos) << f.preds[1].label;  // x > -3 by its text
}

TEST(Figure, OneFreeAxisIsALineInterpolatedAtTheSlice) {
  Options o;
  o.slice = {{"y", 0.3}};
  const Figure f = hjc::plot::make_figure(dock(), "boat.h5", o);
  EXPECT_EQ(f.dims, 1);
  EXPECT_EQ(f.title, "dock: V at t = 0, y = 0.3");
  EXPECT_EQ(f.xlabel, "x");
  ASSERT_EQ(f.zeros.size(), 2u);
  const double half = std::sqrt(2.25 - 0.09);
  EXPECT_NEAR(f.zeros[0], 1 - half, 0.03);
  EXPECT_NEAR(f.zeros[1], 1 + half, 0.03);
  // V on the line is the multilinear interpolation between the rows y = 0.2 and y = 0.4
  for (std::size_t i = 0; i < f.x.size(); i += 7)
    EXPECT_NEAR(f.v[i], dock().value({f.x[i], 0.3}), 1e-12);
  EXPECT_LE(f.ylo, std::min(f.vmin, 0.0));
  EXPECT_GE(f.yhi, std::max(f.vmax, 0.0));
}

TEST(Figure, TracesAreTheirStateColumns) {
  const fs::path csv = fs::temp_directory_path() / ("hjc_figure_trace_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(csv) << "t,y,x,V\n0,1,-3,0\n1,2,-2,0\n";
  Options o;
  o.traces = {csv.string()};
  const Figure f = hjc::plot::make_figure(dock(), "boat.h5", o);
  ASSERT_EQ(f.traces.size(), 1u);
  EXPECT_EQ(f.traces[0].x, (std::vector<double>{-3, -2}));
  EXPECT_EQ(f.traces[0].y, (std::vector<double>{1, 2}));
  EXPECT_EQ(f.traces[0].label, csv.filename().string());
  fs::remove(csv);
}

TEST(Figure, ASpecTextThatDoesNotBuildLeavesThePredicatesOutWithANote) {
  hjc::Solution s(dock().data());  // as loaded from a file: the model comes from the spec text
  s.data().spec_text = "system {";
  const Figure f = hjc::plot::make_figure(s, "boat.h5", Options{});
  EXPECT_TRUE(f.preds.empty());
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_EQ(f.notes[0].rfind("predicates not drawn: the spec text in boat.h5 does not build: ", 0), 0u) << f.notes[0];
}

TEST(Figure, BadRequestsSayWhatIsWrong) {
  auto figure = [](Options o) { return [o] { hjc::plot::make_figure(dock(), "boat.h5", o); }; };
  Options o;
  o.time = 1.0;  // between snapshots: V(., 1) blended in t, no error
  EXPECT_EQ(error_of(figure(o)).first, "(no error)");
  o.time = 9.0;  // beyond the horizon: nothing covers it
  const auto [message, usage] = error_of(figure(o));
  EXPECT_EQ(message.rfind("--time 9: boat.h5 stores no value at t = 9; the stored times are 0, ", 0), 0u) << message;
  EXPECT_FALSE(usage);
  o = {};
  o.slice = {{"x", -4.5}};
  EXPECT_EQ(error_of(figure(o)).first, "--slice x=-4.5: outside the axis x in [-4, 4]");
  o.slice = {{"x", -4.0}};  // the end of the axis is in it
  EXPECT_EQ(error_of(figure(o)).first, "(no error)");

  EXPECT_EQ(hjc::plot::parse_size("1024x768"), std::pair(1024, 768));
  EXPECT_TRUE(error_of([] { hjc::plot::parse_size("99x100"); }).second);
  EXPECT_TRUE(error_of([] { hjc::plot::parse_size("800x"); }).second);
  EXPECT_EQ(hjc::plot::format_from_path("a/b.SVG"), hjc::plot::Format::svg);
  EXPECT_EQ(hjc::plot::format_from_path("a/b.pdf"), hjc::plot::Format::pdf);
  EXPECT_EQ(hjc::plot::format_from_path("a/.png"), std::nullopt);
  EXPECT_EQ(hjc::plot::format_from_path("a/b.jpeg"), std::nullopt);
}

}  // namespace

// A file with an error estimate: the band |V| <= e over the value's
// lattice (|V| - e, e the largest of the cell), and V +- e on a 1-D plot.
TEST(Figure, AnErrorEstimateGivesTheUncertainBand) {
  hjc::Model model = hjc::build_model(hjc::parse_string(kBoat, "boat.stl").take());
  const auto sol = hjc::solve(model, hjc::plan(model, "dock"), hjc::SolveOptions{.threads = 1, .error_estimate = true});
  const Figure f = hjc::plot::make_figure(sol, "boat.h5", Options{});
  ASSERT_TRUE(f.band.has_value());
  ASSERT_EQ(f.band->xs, f.value.xs);
  ASSERT_EQ(f.band->ys, f.value.ys);
  bool uncertain = false;
  for (std::size_t i = 0; i < f.value.xs.size(); ++i)
    for (std::size_t j = 0; j < f.value.ys.size(); ++j) {
      const std::vector<double> x{f.value.xs[i], f.value.ys[j]};
      EXPECT_DOUBLE_EQ(f.band->at(i, j), std::abs(sol.value(x)) - sol.error(x));  // (f.value is clamped to the bar)
      uncertain = uncertain || f.band->at(i, j) <= 0;
    }
  EXPECT_TRUE(uncertain);  // V = 0 crosses the grid: some node there has |V| <= e
  EXPECT_FALSE(hjc::plot::make_figure(dock(), "boat.h5", Options{}).band.has_value());

  Options line;
  line.slice = {{"y", 0.0}};
  const Figure g = hjc::plot::make_figure(sol, "boat.h5", line);
  ASSERT_EQ(g.e.size(), g.x.size());
  for (std::size_t i = 0; i < g.x.size(); ++i) EXPECT_DOUBLE_EQ(g.e[i], sol.error({g.x[i], 0.0}));
  EXPECT_TRUE(hjc::plot::make_figure(dock(), "boat.h5", line).e.empty());
}

TEST(Figure, MemoryDrawsTheValueOfThatMemoryState) {
  // two reach tasks, a memory of 4 value functions: --memory goal draws V_{goal}
  const std::string text = std::string(kBoat) + "pred other = 0.5 - norm(x + 1, y)\nspec both = F[0,2] goal & F[0,2] other\n";
  hjc::Model model = hjc::build_model(hjc::parse_string(text, "boat.stl").take());
  const hjc::Solution sol = hjc::solve(model, hjc::plan(model, "both"), hjc::SolveOptions{.threads = 1});
  Options o;
  o.memory = std::vector<std::string>{"goal"};
  const Figure f = hjc::plot::make_figure(sol, "boat.h5", o);
  EXPECT_NE(f.title.find("with {goal} achieved (memory state)"), std::string::npos) << f.title;
  const auto k = sol.memory_stage_at(sol.memory_label({"goal"}), 0.0);
  ASSERT_TRUE(k.has_value());
  const Figure none = hjc::plot::make_figure(sol, "boat.h5", Options{});
  std::size_t differ = 0;
  for (std::size_t i = 0; i < f.value.xs.size(); ++i)
    for (std::size_t j = 0; j < f.value.ys.size(); ++j) {
      const double want = sol.stage_value(*k, {f.value.xs[i], f.value.ys[j]}, 0.0);
      // (the heat map clamps to the colour range)
      if (std::isfinite(want)) {
        EXPECT_DOUBLE_EQ(f.value.at(i, j), std::clamp(want, f.vmin, f.vmax)) << i << " " << j;
      }
      differ += f.value.at(i, j) != none.value.at(i, j) ? 1 : 0;
    }
  EXPECT_GT(differ, 0u);  // V_{goal} is not the spec's V_{}
  Options bad;
  bad.memory = std::vector<std::string>{"nowhere"};
  const auto [msg, usage] = error_of([&] { hjc::plot::make_figure(sol, "boat.h5", bad); });
  EXPECT_NE(msg.find("'nowhere' is not a task of the memory; its tasks are goal, other"), std::string::npos) << msg;
  EXPECT_TRUE(usage);
  Options not_memory;
  not_memory.memory = std::vector<std::string>{"goal"};
  const auto [msg2, usage2] = error_of([&] { hjc::plot::make_figure(dock(), "boat.h5", not_memory); });
  EXPECT_NE(msg2.find("no memory of achieved tasks"), std::string::npos) << msg2;
}

TEST(LegendLayout, AsManyColumnsAsFitAndLongLabelsCut) {
  using hjc::plot::legend_layout;
  using hjc::plot::legend_width;
  // short labels: 3 columns, none empty
  auto l = legend_layout(5, 12, 800);
  EXPECT_EQ(l.columns, 3u);
  EXPECT_EQ(l.rows, 2u);
  EXPECT_EQ(legend_layout(4, 12, 800).columns, 2u);  // 2 rows of 2, not 3 + 1
  // the label of a 63-character file name, as the cut-off legend had: fewer columns, within the page
  for (int width : {400, 800, 1600}) {
    for (std::size_t longest : {10u, 30u, 63u, 200u}) {
      l = legend_layout(6, longest, width);
      EXPECT_LE(legend_width(l.columns, std::min(longest, l.max_chars), width), 0.94 * width + 1e-9)
          << longest << " chars at " << width << " px";
      EXPECT_GE(l.columns, 1u);
      EXPECT_EQ(l.rows, (6 + l.columns - 1) / l.columns);
    }
  }
  EXPECT_EQ(legend_layout(6, 63, 800).columns, 1u);
  EXPECT_EQ(legend_layout(6, 63, 1600).columns, 2u);
  // a label longer than the page: cut with an ellipsis to max_chars characters (UTF-8 counted as characters)
  l = legend_layout(1, 200, 800);
  const std::string cut = hjc::plot::fit_label(std::string(200, 'a'), l.max_chars);
  EXPECT_EQ(hjc::plot::label_chars(cut), l.max_chars);
  EXPECT_EQ(cut.substr(cut.size() - 3), "...");
  EXPECT_EQ(hjc::plot::fit_label("V \u00b1 e", 5), "V \u00b1 e");  // 5 characters, 6 bytes
  EXPECT_EQ(hjc::plot::label_chars("\u00b1\u00b1"), 2u);
}

TEST(Figure, ATraceOffTheSliceIsFadedThereAndSaysSo) {
  // the boat with a third state z (cells of 1): a slice at z = 0
  const char* spec = R"(system boat3 {
  state {
    x in [-4, 4] nodes 17
    y in [-4, 4] nodes 17
    z in [-4, 4] nodes 9
  }
  control     u in [-1, 1]
  dynamics {
    x' = u
    y' = 0
    z' = 0
  }
}
pred goal = 0.5 - abs(x - 1)
spec reach = F[0,1] goal
)";
  hjc::Model model = hjc::build_model(hjc::parse_string(spec, "boat3.stl").take());
  const hjc::Solution sol = hjc::solve(model, hjc::plan(model, "reach"), hjc::SolveOptions{.threads = 1});
  const fs::path csv = fs::temp_directory_path() / ("hjc_figure_fade_" + std::to_string(::getpid()) + ".csv");
  // z: 0, 0.5 (within a cell), 1.5 and 2 (off), 0.9 (back within a cell)
  std::ofstream(csv) << "t,x,y,z\n0,-3,0,0\n1,-2,0,0.5\n2,-1,0,1.5\n3,0,0,2\n4,1,0,0.9\n";
  Options o;
  o.slice = {{"z", 0.0}};
  o.traces = {csv.string()};
  const Figure f = hjc::plot::make_figure(sol, "boat3.h5", o);
  ASSERT_EQ(f.traces.size(), 1u);
  const auto& t = f.traces[0];
  EXPECT_EQ(t.label, csv.filename().string() + " (faded: off the slice)");
  auto finite = [](const std::vector<double>& v) {
    std::vector<bool> out;
    for (double a : v) out.push_back(std::isfinite(a));
    return out;
  };
  EXPECT_EQ(finite(t.x), (std::vector<bool>{true, true, false, false, true}));
  // the off samples, and their neighbours on the slice so that the lines join
  EXPECT_EQ(finite(t.faded_x), (std::vector<bool>{false, true, true, true, true}));
  EXPECT_EQ(t.faded_x[2], -1.0);
  // on the slice all along: nothing faded
  std::ofstream(csv) << "t,x,y,z\n0,-3,0,0\n1,-2,0,-0.9\n";
  const Figure g = hjc::plot::make_figure(sol, "boat3.h5", o);
  EXPECT_TRUE(g.traces[0].faded_x.empty());
  EXPECT_EQ(g.traces[0].label, csv.filename().string());
  fs::remove(csv);
}
