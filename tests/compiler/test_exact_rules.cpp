// Exactness of the decomposition rules against the definition of the value.
//
// For each rule, a 1-D problem x' = w(t) u + d (u in [-1, 1] maximizes,
// d in [-0.5, 0.5] minimizes) is solved twice:
//  - by the planner's chain of GRA stages on the grid runtime (WENO5, RK3);
//  - by a discrete-time max-min dynamic program on the state augmented with
//    the robustness bookkeeping of the formula (running min of constraints,
//    running max of reached targets), which is the definition of
//    V = inf_delta sup_u rho(x(.)) and uses no decomposition result.
// The DP lives on the same x nodes; the time step h = 2 dx makes every move
// (speeds in multiples of 0.5) land on a node, so only the two bookkeeping
// coordinates are interpolated. The values agree within the discretization
// error, and the signs wherever |V| > 0.05.
#include "compiler/lower.hpp"
#include "helpers.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

namespace hjc::test {
namespace {

constexpr double kXlo = -2.5, kXhi = 2.5;
constexpr int kNx = 201;  // dx = 0.025
constexpr double kDx = (kXhi - kXlo) / (kNx - 1);
constexpr double kH = 2 * kDx;  // DP time step
constexpr double kYlo = -2, kYhi = 2;
constexpr int kNy = 41;
constexpr double kLow = -1e9;  // "-inf" of a running max (clamped to kYlo on the aux grid)

using Y = std::array<double, 2>;

struct Bookkeeping {
  std::function<Y(double x)> init;                      // at t = 0
  std::function<Y(const Y& y, double x, double t)> step;  // after arriving at x at time t
  std::function<double(const Y& y, double x)> payoff;   // at T
  std::function<double(double t)> w = [](double) { return 1.0; };  // x' = w(t) u + d
  double T = 1;
};

double xs(int i) { return kXlo + i * kDx; }
double ys(int j) { return kYlo + j * (kYhi - kYlo) / (kNy - 1); }

/// V(x_i, 0) of the augmented discrete-time game, for every node i.
std::vector<double> augmented_dp(const Bookkeeping& b) {
  const int steps = static_cast<int>(std::lround(b.T / kH));
  EXPECT_NEAR(steps * kH, b.T, 1e-9);
  const std::size_t plane = kNy * kNy;
  std::vector<double> W(kNx * plane), Wn(kNx * plane);
  auto at = [&](std::vector<double>& A, int i, int j1, int j2) -> double& {
    return A[static_cast<std::size_t>(i) * plane + static_cast<std::size_t>(j1) * kNy + static_cast<std::size_t>(j2)];
  };
  auto interp = [&](std::vector<double>& A, int i, const Y& y) {
    double f[2];
    int j[2];
    for (int k = 0; k < 2; ++k) {
      double s = (std::clamp(y[k], kYlo, kYhi) - kYlo) / (kYhi - kYlo) * (kNy - 1);
      j[k] = std::min(static_cast<int>(s), kNy - 2);
      f[k] = s - j[k];
    }
    return (1 - f[0]) * (1 - f[1]) * at(A, i, j[0], j[1]) + f[0] * (1 - f[1]) * at(A, i, j[0] + 1, j[1]) +
           (1 - f[0]) * f[1] * at(A, i, j[0], j[1] + 1) + f[0] * f[1] * at(A, i, j[0] + 1, j[1] + 1);
  };
  for (int i = 0; i < kNx; ++i)
    for (int j1 = 0; j1 < kNy; ++j1)
      for (int j2 = 0; j2 < kNy; ++j2) at(W, i, j1, j2) = b.payoff({ys(j1), ys(j2)}, xs(i));
  const double us[] = {-1, 0, 1}, ds[] = {-0.5, 0, 0.5};
  for (int k = steps - 1; k >= 0; --k) {
    const double t = k * kH, t1 = (k + 1) * kH;
    const double w = b.w(t);
    for (int i = 0; i < kNx; ++i)
      for (int j1 = 0; j1 < kNy; ++j1)
        for (int j2 = 0; j2 < kNy; ++j2) {
          const Y y{ys(j1), ys(j2)};
          double best = -1e300;
          for (double u : us) {
            double worst = 1e300;
            for (double d : ds) {
              int disp = static_cast<int>(std::lround((w * u + d) * kH / kDx));
              int i1 = std::clamp(i + disp, 0, kNx - 1);
              worst = std::min(worst, interp(W, i1, b.step(y, xs(i1), t1)));
            }
            best = std::max(best, worst);
          }
          at(Wn, i, j1, j2) = best;
        }
    std::swap(W, Wn);
  }
  std::vector<double> v(kNx);
  for (int i = 0; i < kNx; ++i) v[i] = interp(W, i, b.init(xs(i)));
  return v;
}

const char* kSystem = R"(
system line {
  state { x in [-2.5, 2.5] nodes 201 }
  control     u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = u + d }
}
pred p = 0.5 - abs(x - 1)
pred c = 1.5 - abs(x)
pred r = 0.5 - abs(x + 1)
pred g = 0.3 - abs(x)
)";

double P(double x) { return 0.5 - std::fabs(x - 1); }
double C(double x) { return 1.5 - std::fabs(x); }
double R(double x) { return 0.5 - std::fabs(x + 1); }
double Gs(double x) { return 0.3 - std::fabs(x); }

struct Result {
  double max_err = 0;
  int sign_mismatch = 0;
  std::string report;
};

Result compare(const std::string& system, const std::string& spec, const Bookkeeping& b,
               std::size_t expect_stages) {
  Model m = model_of(system + "spec s = " + spec + "\n");
  Plan pl = plan(m, "s");
  EXPECT_TRUE(verify(pl).empty());
  EXPECT_EQ(pl.stages.size(), expect_stages) << to_text(pl);
  PlanSolution sol = solve_plan(m, pl);
  std::vector<double> dp = augmented_dp(b);
  Result res;
  for (int i = 20; i <= kNx - 21; i += 4) {  // |x| <= 2
    double a = sol.answer[static_cast<std::size_t>(i)], e = dp[static_cast<std::size_t>(i)];
    double err = std::fabs(a - e);
    res.max_err = std::max(res.max_err, err);
    bool mismatch = std::fabs(e) > 0.05 && (a > 0) != (e > 0);
    if (mismatch) ++res.sign_mismatch;
    if (err > 0.05 || mismatch)
      res.report += fmt::format("  x = {:6.3f}: plan {:8.4f}  dp {:8.4f}{}\n", xs(i), a, e, mismatch ? "  SIGN" : "");
  }
  return res;
}

// The DP is a discrete-time game (the controller moves first, then the
// disturbance, every h = 0.05): it differs from the continuous value by O(h),
// most at kinks (about 2 h max|f| = 0.15 at worst; 0.1 observed).
void expect_exact(const Result& r, double tol = 0.1) {
  EXPECT_LE(r.max_err, tol) << r.report;
  EXPECT_EQ(r.sign_mismatch, 0) << r.report;
}

// Until with a > 0:  c U[1,2.5] p.  y = (running min c, running max over s >= 1 of min(p, m)).
TEST(ExactRules, UntilWithDelayedWindow) {
  Bookkeeping b;
  b.T = 2.5;
  b.init = [](double x) { return Y{C(x), kLow}; };
  b.step = [](const Y& y, double x, double t) {
    double m = std::min(y[0], C(x));
    double z = t >= 1 - 1e-9 ? std::max(y[1], std::min(P(x), m)) : y[1];
    return Y{m, z};
  };
  b.payoff = [](const Y& y, double) { return y[1]; };
  expect_exact(compare(kSystem, "c U[1,2.5] p", b, 2));
}

// Release:  p R[0,2] g = min_s max(g(s), max_{[0,s]} p).  y = (running max p, running min of max(g, M)).
TEST(ExactRules, Release) {
  Bookkeeping b;
  b.T = 2;
  b.init = [](double x) { return Y{P(x), std::max(Gs(x), P(x))}; };
  b.step = [](const Y& y, double x, double) {
    double M = std::max(y[0], P(x));
    return Y{M, std::min(y[1], std::max(Gs(x), M))};
  };
  b.payoff = [](const Y& y, double) { return y[1]; };
  expect_exact(compare(kSystem, "p R[0,2] g", b, 1));
}

// The GRA form:  (c U[0,2] p) | G[0,2] c.  y = (running min c, running max min(p, m)); payoff max(z, m).
TEST(ExactRules, GraForm) {
  Bookkeeping b;
  b.T = 2;
  b.init = [](double x) { return Y{C(x), std::min(P(x), C(x))}; };
  b.step = [](const Y& y, double x, double) {
    double m = std::min(y[0], C(x));
    return Y{m, std::max(y[1], std::min(P(x), m))};
  };
  b.payoff = [](const Y& y, double) { return std::max(y[1], y[0]); };
  expect_exact(compare(kSystem, "(c U[0,2] p) | G[0,2] c", b, 1));
}

// Disjunction of untils sharing c with different horizons: (c U[0,2.5] p) | (c U[0,1] r).
TEST(ExactRules, DisjunctionDifferentHorizons) {
  Bookkeeping b;
  b.T = 2.5;
  b.init = [](double x) { return Y{C(x), std::max(std::min(P(x), C(x)), std::min(R(x), C(x)))}; };
  b.step = [](const Y& y, double x, double t) {
    double m = std::min(y[0], C(x));
    double z = std::max(y[1], std::min(P(x), m));
    if (t <= 1 + 1e-9) z = std::max(z, std::min(R(x), m));
    return Y{m, z};
  };
  b.payoff = [](const Y& y, double) { return y[1]; };
  expect_exact(compare(kSystem, "(c U[0,2.5] p) | (c U[0,1] r)", b, 2));
}

// Nested target:  F[0,1] (c U[0,1.5] p) = max_tau min(p(tau), min_{[min(1,tau), tau]} c).
// y = (running min of c since t = 1 (reset before), running max of the candidates).
TEST(ExactRules, NestedTarget) {
  Bookkeeping b;
  b.T = 2.5;
  b.init = [](double x) { return Y{C(x), std::min(P(x), C(x))}; };
  b.step = [](const Y& y, double x, double t) {
    double mb = t <= 1 + 1e-9 ? C(x) : std::min(y[0], C(x));
    return Y{mb, std::max(y[1], std::min(P(x), mb))};
  };
  b.payoff = [](const Y& y, double) { return y[1]; };
  expect_exact(compare(kSystem, "F[0,1] (c U[0,1.5] p)", b, 2));
}

// Reach-always-avoid:  G[0,2.5] c & F[0,2] p.  y = (running min c, running max p over [0, 2]).
TEST(ExactRules, ReachAlwaysAvoid) {
  Bookkeeping b;
  b.T = 2.5;
  b.init = [](double x) { return Y{C(x), P(x)}; };
  b.step = [](const Y& y, double x, double t) {
    return Y{std::min(y[0], C(x)), t <= 2 + 1e-9 ? std::max(y[1], P(x)) : y[1]};
  };
  b.payoff = [](const Y& y, double) { return std::min(y[0], y[1]); };
  expect_exact(compare(kSystem, "G[0,2.5] c & F[0,2] p", b, 3));
}

// Piecewise-constant dynamics: x' = w(t) u + d, w = 1, 0.5, 1 on [0,1), [1,2), [2,3]: c U[0,3] p
// (Algorithm 1: the stage is split at t = 1 and t = 2).
TEST(ExactRules, PiecewiseConstantDynamics) {
  const std::string sys = R"(
system line {
  param w(t) = piecewise { 1 on [0,1); 0.5 on [1,2); 1 on [2,3] }
  state { x in [-2.5, 2.5] nodes 201 }
  control     u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = w(t) * u + d }
}
pred p = 0.5 - abs(x - 1)
pred c = 1.5 - abs(x)
)";
  Bookkeeping b;
  b.T = 3;
  b.w = [](double t) { return t < 1 - 1e-9 ? 1.0 : t < 2 - 1e-9 ? 0.5 : 1.0; };
  b.init = [](double x) { return Y{C(x), std::min(P(x), C(x))}; };
  b.step = [](const Y& y, double x, double) {
    double m = std::min(y[0], C(x));
    return Y{m, std::max(y[1], std::min(P(x), m))};
  };
  b.payoff = [](const Y& y, double) { return y[1]; };
  expect_exact(compare(sys, "c U[0,3] p", b, 3));
}

// Counter-Example 1 of the paper: V_GRA(-2, 0) = 1 while the reach and the
// terminal values there are -1.
TEST(ExactRules, CounterExample1) {
  Model m = model_of_file(source_dir() + "/specs/line.stl");
  std::vector<rt::Axis> axes{{"x", -6, 6, 241, false}};
  auto value_at = [&](const std::string& spec, double x) {
    Plan pl = plan(m, spec);
    PlanSolution sol = solve_plan(m, pl, {}, axes);
    auto i = static_cast<std::size_t>(std::lround((x + 6) / 12 * 240));
    return sol.answer[i];
  };
  EXPECT_NEAR(value_at("gra", -2), 1, 0.05);
  EXPECT_NEAR(value_at("reach", -2), -1, 0.05);
  EXPECT_NEAR(value_at("terminal_only", -2), -1, 0.05);
}

}  // namespace
}  // namespace hjc::test
