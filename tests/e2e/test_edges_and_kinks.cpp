// Accuracy where a truncated grid and the GRA projection make it hard: the
// grid's edges (boundary.hpp's ghost rule) and the kinks of
// min(q, max(r, v)) (the step bounds and the local bounds of
// stage_solver.cpp). Each test names
// its reference: an exact value on the unbounded domain, the discrete
// maximum principle (first-order upwind satisfies it; so must WENO5 and
// ENO3), or the same problem on a larger domain with the same spacing.
#include "hjc/hjc.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

namespace {

hjc::Solution compile(const std::string& text, const std::string& spec, hjc::SolveOptions opts = {}) {
  auto model = hjc::build_model(hjc::parse_string(text, "edges.stl").take());
  auto plan = hjc::plan(model, spec);
  opts.threads = 2;
  return hjc::solve(model, plan, opts);
}

double max_value(const hjc::Solution& s) {
  const auto& v = s.data().answer.values;
  return *std::max_element(v.begin(), v.end());
}

hjc::SolveOptions with(hjc::rt::Scheme scheme, int rk, double cfl) {
  hjc::SolveOptions o;
  o.scheme = scheme;
  o.rk_order = rk;
  o.cfl = cfl;
  return o;
}

// 1-D outflow: the disturbance pushes right at 0.5 and the control does too,
// so V(x, 0) = max_t x(t) = x + 1 on the unbounded line: information comes
// from beyond the right edge, where V keeps rising as its target does.
constexpr const char* kOutflow = R"(
system line {
  state { x in [-2, 2] nodes 81 }
  control u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = u + d }
}
pred p = x
spec s = F[0,2] p
)";

}  // namespace

TEST(GridEdges, OutflowKeepsTheUnboundedValue) {
  const auto sol = compile(kOutflow, "s");
  for (double x : {1.0, 1.5, 1.9, -1.0, -1.9}) {
    const double v = sol.value({x});
    std::printf("outflow: V(%.1f) = %.4f, exact %.4f\n", x, v, x + 1);
    EXPECT_NEAR(v, x + 1, x == 1.0 ? 0.03 : 0.1) << "x = " << x;
  }
}

// The same with a time-dependent drift (a wind of 1 from t = 1 on): the
// planner splits the task at t = 1 into two chained stages, the later
// stage's V(., 1) being the earlier one's terminal function. Exact on the
// unbounded line: x + 0.5 * 2 + 1 * 1 = x + 2.
TEST(GridEdges, OutflowWithATimeDependentDriftAcrossChainedStages) {
  std::string text = kOutflow;
  text.replace(text.find("system line {"), 13, "system line {\n  param w(t) = piecewise { 0 on [0, 1); 1 on [1, 2] }");
  text.replace(text.find("x' = u + d"), 10, "x' = u + d + w(t)");
  const auto sol = compile(text, "s");
  for (double x : {1.0, 1.5, 1.9, -1.0}) {
    const double v = sol.value({x});
    std::printf("time-dependent outflow: V(%.1f) = %.4f, exact %.4f\n", x, v, x + 2);
    EXPECT_NEAR(v, x + 2, x == 1.0 ? 0.03 : 0.1) << "x = " << x;
  }
}

// Outflow along x with a periodic heading th' = 1 beside it:
// V = max_t (x + t/2 + 0.1 sin(th + t)) = x + 1 + 0.1 sin(th + 2), the
// maximum being at t = 2 (the time derivative is at least 0.4).
TEST(GridEdges, OutflowBesideAPeriodicAxis) {
  constexpr const char* kText = R"(
system turn {
  state {
    x  in [-2, 2] nodes 81
    th in [0, 2*pi] nodes 48 periodic
  }
  control u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics {
    x'  = u + d
    th' = 1
  }
}
pred p = x + 0.1 * sin(th)
spec s = F[0,2] p
)";
  const auto sol = compile(kText, "s");
  for (double x : {1.0, 1.5, 1.9})
    for (double th : {0.0, 1.3, 3.0, 5.5}) {
      const double exact = x + 1 + 0.1 * std::sin(th + 2);
      const double v = sol.value({x, th});
      EXPECT_NEAR(v, exact, x == 1.0 ? 0.03 : 0.1) << "x = " << x << ", th = " << th;
    }
}

// Where V peaks next to an edge, linear ghosts used to feed a growth of V by
// itself (max V 5.57 with upwind1, where the target's maximum is 1, its
// largest nodal value 0.5). The discrete maximum principle bounds V by the
// largest nodal value of r; WENO5 by the target's supremum at least.
constexpr const char* kPeakAtEdge = R"(
system room {
  state {
    ax in [0, 30] nodes 21
    ay in [0, 5] nodes 11
  }
  control u[2] in ball(0, 1)
  disturbance d[2] in ball(0, 0.2)
  dynamics {
    ax' = u[0] + d[0]
    ay' = u[1] + d[1]
  }
}
pred r = 1 - norm(ax - 29, ay - 2.5)
spec s = F[0,60] r
)";

TEST(GridEdges, NoGrowthWhereVPeaksNextToAnEdge) {
  using hjc::rt::Scheme;
  const double weno = max_value(compile(kPeakAtEdge, "s", with(Scheme::weno5, 3, 0.75)));
  const double upwind = max_value(compile(kPeakAtEdge, "s", with(Scheme::upwind1, 1, 0.5)));
  std::printf("peak at edge: max V = %.6f (WENO5), %.9f (upwind1)\n", weno, upwind);
  EXPECT_LE(weno, 1.0);
  EXPECT_LE(upwind, 0.5 + 1e-9);
}

// The projection's kinks: r = 1 - |ax - 23| (largest nodal value 1 - 0.5 dx
// = 0.9167 at 145 nodes), q = |ax - bx| - 2.8 couples the two robots. The
// exact value never exceeds sup r = 1; WENO5 and ENO3 overshot it (1.028,
// 1.022) before the step bounds.
TEST(ProjectionKinks, HighOrderSchemesKeepTheMaximumPrinciple) {
  constexpr const char* kText = R"(
system pair {
  state {
    ax in [0, 30] nodes 145
    bx in [0, 30] nodes 145
  }
  control uA in [-1, 1]
  control uB in [-0.5, 0.5]
  disturbance d[2] in ball(0, 0.2)
  dynamics {
    ax' = uA + d[0]
    bx' = uB + d[1]
  }
}
pred r = 1 - abs(ax - 23)
pred q = abs(ax - bx) - 2.8
spec s = q U[0,40] r
)";
  using hjc::rt::Scheme;
  for (Scheme sc : {Scheme::weno5, Scheme::eno3, Scheme::upwind1}) {
    const double m = max_value(compile(kText, "s", with(sc, 3, 0.75)));
    std::printf("kinks: max V = %.6f (scheme %d)\n", m, static_cast<int>(sc));
    EXPECT_LE(m, 1.001) << "scheme " << static_cast<int>(sc);
    EXPECT_GE(m, 0.9) << "the plateau where A reaches the shelf must stay";
  }
}

// A lane narrower than a stencil (the warehouse story's robot A going around
// a parked robot, in two dimensions): walls at ay = 0.5 and 4.5 and a disk
// of radius 1.6 at (9, 2.5) leave two lanes of width 0.4, so every path to
// the shelf keeps a margin of at most 0.2: exact V(3, 2.5) = 0.2. WENO5
// created new local maxima at the lane's kinks and moved away from 0.2
// under refinement (0.44, 0.48, 0.56 on 61x31 .. 241x121) before the local
// bounds, which bring it to 0.161, 0.167, 0.190, from below. The error must
// stay within half a cell of ay (a kink costs about one) and shrink.
TEST(ProjectionKinks, TheLaneAroundAParkedRobotConverges) {
  constexpr const char* kLane = R"(
system lane {
  state {
    ax in [0, 30] nodes 61
    ay in [0, 5]  nodes 31
  }
  control u[2] in ball(0, 1.0)
  dynamics {
    ax' = u[0]
    ay' = u[1]
  }
}
pred rA = 1.0 - norm(ax - 29, ay - 2.5)
pred q  = min(ay - 0.5, 4.5 - ay, norm(ax - 9, ay - 2.5) - 1.6)
spec pass = q U[0,60] rA
)";
  double previous = 1.0;
  for (std::size_t nx : {61, 121}) {
    hjc::SolveOptions o;
    o.axis_nodes = {{"ax", nx}, {"ay", (nx + 1) / 2}};
    const double dy = 5.0 / static_cast<double>((nx + 1) / 2 - 1);
    const double v = compile(kLane, "pass", o).value({3.0, 2.5});
    std::printf("lane %zu nodes: V(3, 2.5) = %.6f (exact 0.2, dy %.4f)\n", nx, v, dy);
    EXPECT_NEAR(v, 0.2, dy / 2) << nx << " nodes";
    EXPECT_LT(std::fabs(v - 0.2), previous) << "the error must shrink under refinement";
    previous = std::fabs(v - 0.2);
  }
}

namespace {

// Air3D (specs/air3d.stl) at x, y nodes (nx, ny) on its own domain and on
// one that is 2.5-3x larger with the same spacing, far enough out for its
// edges not to matter on the standard box; the larger solution interpolated
// to the standard nodes is the reference.
struct DomainComparison {
  double mean_abs = 0, share_over_half = 0, sign_agreement = 0;
};

/// specs/air3d.stl, and the same on [-26, 40] x [-30, 30].
std::pair<std::string, std::string> air3d_texts() {
  std::ifstream in(std::string(HJC_SOURCE_DIR) + "/specs/air3d.stl");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto big = text;
  big.replace(big.find("x   in [-6, 20]"), 15, "x   in [-26, 40]");
  big.replace(big.find("y   in [-10, 10]"), 16, "y   in [-30, 30]");
  return {std::move(text), std::move(big)};
}

DomainComparison air3d_against_larger_domain(int nx, int ny, int npsi, int big_nx, int big_ny) {
  const auto [text, big] = air3d_texts();
  hjc::SolveOptions small_opts, big_opts;
  small_opts.axis_nodes = {{"x", nx}, {"y", ny}, {"psi", npsi}};
  big_opts.axis_nodes = {{"x", big_nx}, {"y", big_ny}, {"psi", npsi}};
  const auto a = compile(text, "avoid", small_opts);
  const auto b = compile(big, "avoid", big_opts);
  const auto& ax = a.axes();
  DomainComparison c;
  std::size_t n = 0, over = 0, agree = 0;
  double sum = 0;
  const auto& va = a.data().answer.values;
  std::size_t flat = 0;
  auto coord = [](const hjc::rt::Axis& x, std::size_t m) { return x.lo + x.spacing() * static_cast<double>(m); };
  for (std::size_t i = 0; i < ax[0].nodes; ++i)
    for (std::size_t j = 0; j < ax[1].nodes; ++j)
      for (std::size_t k = 0; k < ax[2].nodes; ++k, ++flat) {
        const double ref = b.value({coord(ax[0], i), coord(ax[1], j), coord(ax[2], k)});
        const double d = std::fabs(va[flat] - ref);
        sum += d;
        over += d > 0.5 ? 1 : 0;
        agree += (va[flat] > 0) == (ref > 0) ? 1 : 0;
        ++n;
      }
  c.mean_abs = sum / static_cast<double>(n);
  c.share_over_half = static_cast<double>(over) / static_cast<double>(n);
  c.sign_agreement = static_cast<double>(agree) / static_cast<double>(n);
  std::printf("air3d %dx%dx%d vs %dx%dx%d: mean |dV| %.4f, |dV| > 0.5 on %.2f%%, sign agrees on %.3f%%\n", nx, ny,
              npsi, big_nx, big_ny, npsi, c.mean_abs, 100 * c.share_over_half, 100 * c.sign_agreement);
  return c;
}

}  // namespace

// A coarser pair with the same spacing ratio as the acceptance pair below
// (spacing 1 in x and y, 25 headings: the standard box has 27 x 21 nodes,
// the larger one 67 x 61).
TEST(GridEdges, Air3DMatchesALargerDomainCoarse) {
  const auto c = air3d_against_larger_domain(27, 21, 25, 67, 61);
  EXPECT_LE(c.mean_abs, 0.10);
  EXPECT_LE(c.share_over_half, 0.05);
  EXPECT_GE(c.sign_agreement, 0.9995);
}

#ifdef HJC_EDGES_SLOW
// The acceptance pair: 51 x 40 x 50 on [-6, 20] x [-10, 10], against
// 128 x 118 x 50 on [-26, 40] x [-30, 30] (the same spacing, to 0.1%).
TEST(GridEdges, Air3DMatchesALargerDomain) {
  const auto c = air3d_against_larger_domain(51, 40, 50, 128, 118);
  EXPECT_LE(c.mean_abs, 0.10);
  EXPECT_LE(c.share_over_half, 0.05);
  EXPECT_GE(c.sign_agreement, 0.9995);
}

// The error estimate's calibration on Air3D's own grid (docs/accuracy.md,
// section 7): against the larger domain with half the spacing, the true
// error is at most e at 95% of the nodes or more, the median of e / true
// error where that is above 1e-3 is at most 5, and no node with |V| > e
// has the wrong sign. Both bars bind: 0.8 e covers less than 95%, and 1.1 e
// has a median above 5.
TEST(GridEdges, Air3DErrorBarsAgainstALargerDomain) {
  const auto [text, big] = air3d_texts();
  hjc::SolveOptions small_opts, big_opts;
  small_opts.error_estimate = true;
  small_opts.output_times = std::vector<double>{};
  big_opts.axis_nodes = {{"x", 255}, {"y", 235}, {"psi", 100}};
  big_opts.output_times = std::vector<double>{};
  const auto a = compile(text, "avoid", small_opts);
  const auto b = compile(big, "avoid", big_opts);
  ASSERT_TRUE(a.has_error_estimate());
  const auto& ax = a.axes();
  const auto& v = a.data().answer.values;
  const auto& e = a.data().answer.errors;
  ASSERT_EQ(e.size(), v.size());
  auto coord = [](const hjc::rt::Axis& x, std::size_t m) { return x.lo + x.spacing() * static_cast<double>(m); };
  std::vector<double> error(v.size());
  std::size_t flat = 0;
  for (std::size_t i = 0; i < ax[0].nodes; ++i)
    for (std::size_t j = 0; j < ax[1].nodes; ++j)
      for (std::size_t k = 0; k < ax[2].nodes; ++k, ++flat)
        error[flat] = v[flat] - b.value({coord(ax[0], i), coord(ax[1], j), coord(ax[2], k)});
  auto coverage = [&](double scale) {
    std::size_t in = 0;
    for (std::size_t n = 0; n < v.size(); ++n) in += std::fabs(error[n]) <= scale * e[n] ? 1 : 0;
    return static_cast<double>(in) / static_cast<double>(v.size());
  };
  auto median = [&](double scale) {
    std::vector<double> ratio;
    for (std::size_t n = 0; n < v.size(); ++n)
      if (std::fabs(error[n]) > 1e-3) ratio.push_back(scale * e[n] / std::fabs(error[n]));
    std::nth_element(ratio.begin(), ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2), ratio.end());
    return ratio[ratio.size() / 2];
  };
  std::size_t wrong = 0;
  for (std::size_t n = 0; n < v.size(); ++n)
    if (std::fabs(v[n]) > e[n] && (v[n] > 0) != (v[n] - error[n] > 0)) ++wrong;
  std::printf("air3d 51x40x50 error bars: covered %.4f, median e / error %.3f, wrong signs %zu\n", coverage(1.0),
              median(1.0), wrong);
  EXPECT_GE(coverage(1.0), 0.95);
  EXPECT_LE(median(1.0), 5.0);
  EXPECT_EQ(wrong, 0u);
  EXPECT_LT(coverage(0.8), 0.95);  // the negative controls: each bar binds
  EXPECT_GT(median(1.1), 5.0);
}
#endif
