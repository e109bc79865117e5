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
#include "compiler/lower/solve_plan.hpp"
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

template <std::size_t K>
struct BookkeepingK {
  using Y = std::array<double, K>;
  std::function<Y(double x)> init;                        // at t = 0
  std::function<Y(const Y& y, double x, double t)> step;  // after arriving at x at time t
  std::function<double(const Y& y, double x)> payoff;     // at T
  std::function<double(double t)> w = [](double) { return 1.0; };  // x' = w(t) u + d
  double T = 1;
  int ny = kNy;  // nodes per bookkeeping axis on [kYlo, kYhi]
  // the DP's control and disturbance samples (speeds w u + d in multiples of 0.5)
  std::vector<double> us{-1, 0, 1}, ds{-0.5, 0, 0.5};
};
using Bookkeeping = BookkeepingK<2>;
using Y = Bookkeeping::Y;

double xs(int i) { return kXlo + i * kDx; }

/// V(x_i, 0) of the augmented discrete-time game, for every node i; K
/// bookkeeping coordinates, each on ny nodes over [kYlo, kYhi] (multilinear
/// interpolation).
template <std::size_t K>
std::vector<double> augmented_dp(const BookkeepingK<K>& b) {
  using YK = typename BookkeepingK<K>::Y;
  const int ny = b.ny;
  auto ys = [&](int j) { return kYlo + j * (kYhi - kYlo) / (ny - 1); };
  const int steps = static_cast<int>(std::lround(b.T / kH));
  EXPECT_NEAR(steps * kH, b.T, 1e-9);
  std::size_t plane = 1;
  for (std::size_t k = 0; k < K; ++k) plane *= static_cast<std::size_t>(ny);
  std::vector<double> W(kNx * plane), Wn(kNx * plane);
  auto interp = [&](const std::vector<double>& A, int i, const YK& y) {
    std::array<int, K> j{};
    std::array<double, K> f{};
    for (std::size_t k = 0; k < K; ++k) {
      double s = (std::clamp(y[k], kYlo, kYhi) - kYlo) / (kYhi - kYlo) * (ny - 1);
      j[k] = std::min(static_cast<int>(s), ny - 2);
      f[k] = s - j[k];
    }
    double v = 0;
    for (unsigned corner = 0; corner < (1u << K); ++corner) {
      double wgt = 1;
      std::size_t idx = 0;
      for (std::size_t k = 0; k < K; ++k) {
        bool up = (corner >> k) & 1u;
        wgt *= up ? f[k] : 1 - f[k];
        idx = idx * static_cast<std::size_t>(ny) + static_cast<std::size_t>(j[k] + (up ? 1 : 0));
      }
      if (wgt != 0) v += wgt * A[static_cast<std::size_t>(i) * plane + idx];
    }
    return v;
  };
  auto aux_of = [&](std::size_t idx) {
    YK y{};
    for (std::size_t k = K; k-- > 0;) {
      y[k] = ys(static_cast<int>(idx % static_cast<std::size_t>(ny)));
      idx /= static_cast<std::size_t>(ny);
    }
    return y;
  };
  for (int i = 0; i < kNx; ++i)
    for (std::size_t a = 0; a < plane; ++a) W[static_cast<std::size_t>(i) * plane + a] = b.payoff(aux_of(a), xs(i));
  const auto& us = b.us;
  const auto& ds = b.ds;
  for (int k = steps - 1; k >= 0; --k) {
    const double t = k * kH, t1 = (k + 1) * kH;
    const double w = b.w(t);
    for (int i = 0; i < kNx; ++i)
      for (std::size_t a = 0; a < plane; ++a) {
        const YK y = aux_of(a);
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
        Wn[static_cast<std::size_t>(i) * plane + a] = best;
      }
    std::swap(W, Wn);
  }
  std::vector<double> v(kNx);
  for (int i = 0; i < kNx; ++i) v[static_cast<std::size_t>(i)] = interp(W, i, b.init(xs(i)));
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

[[maybe_unused]] double P(double x) { return 0.5 - std::fabs(x - 1); }
[[maybe_unused]] double C(double x) { return 1.5 - std::fabs(x); }
[[maybe_unused]] double R(double x) { return 0.5 - std::fabs(x + 1); }
[[maybe_unused]] double Gs(double x) { return 0.3 - std::fabs(x); }

struct Result {
  double max_err = 0;
  int sign_mismatch = 0;
  std::string report;
};

template <std::size_t K>
Result compare(const std::string& system, const std::string& spec, const BookkeepingK<K>& b,
               std::size_t expect_stages, double xmax = 2) {
  Model m = model_of(system + "spec s = " + spec + "\n");
  Plan pl = plan(m, "s");
  EXPECT_TRUE(verify(pl).empty());
  EXPECT_EQ(pl.stages.size(), expect_stages) << to_text(pl);
  PlanSolution sol = solve_plan(m, pl);
  std::vector<double> dp = augmented_dp(b);
  Result res;
  int points = 0;
  for (int i = 20; i <= kNx - 21; i += 4) {  // |x| <= 2
    if (std::fabs(xs(i)) > xmax + 1e-9) continue;
    ++points;
    double a = sol.answer[static_cast<std::size_t>(i)], e = dp[static_cast<std::size_t>(i)];
    double err = std::fabs(a - e);
    res.max_err = std::max(res.max_err, err);
    bool mismatch = std::fabs(e) > 0.05 && (a > 0) != (e > 0);
    if (mismatch) ++res.sign_mismatch;
    if (err > 0.05 || mismatch)
      res.report += fmt::format("  x = {:6.3f}: plan {:8.4f}  dp {:8.4f}{}\n", xs(i), a, e, mismatch ? "  SIGN" : "");
  }
  fmt::print("  {}: max |V_plan - V_dp| = {:.4f} over {} points\n", spec, res.max_err, points);
  return res;
}

// The DP is a discrete-time game (the controller moves first, then the
// disturbance, every h = 0.05): it differs from the continuous value by O(h),
// most at kinks (about 2 h max|f| = 0.15 at worst; 0.1 observed).
void expect_exact(const Result& r, double tol = 0.1) {
  EXPECT_LE(r.max_err, tol) << r.report;
  EXPECT_EQ(r.sign_mismatch, 0) << r.report;
}

#ifndef HJC_EXACT_SLOW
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

// The check has teeth: in a Counter-Example-1 geometry (the disturbance
// overpowers the control), the DP's value of F[0,2] r | F[2,2] l at x = -1 is
// clearly positive and the planned GRA agrees with it, while the naive
// max(V_reach, V_terminal) is clearly negative there.
TEST(ExactRules, NaiveMaxOfValuesIsNotTheGraValue) {
  const std::string sys = R"(
system line {
  state { x in [-2.5, 2.5] nodes 201 }
  control     u in [0, 1]
  disturbance d in [-1, 1]
  dynamics { x' = u + d }
}
pred r = 0.5 - abs(x)
pred l = 0.5 - x
spec gra = F[0,2] r | F[2,2] l
spec reach = F[0,2] r
spec terminal = F[2,2] l
)";
  auto r = [](double x) { return 0.5 - std::fabs(x); };
  BookkeepingK<1> b;
  b.T = 2;
  b.ny = 81;
  b.us = {0, 0.5, 1};
  b.ds = {-1, -0.5, 0, 0.5, 1};
  b.init = [&](double x) { return BookkeepingK<1>::Y{r(x)}; };
  b.step = [&](const BookkeepingK<1>::Y& y, double x, double) { return BookkeepingK<1>::Y{std::max(y[0], r(x))}; };
  b.payoff = [](const BookkeepingK<1>::Y& y, double x) { return std::max(y[0], 0.5 - x); };
  auto dp = augmented_dp(b);
  Model m = model_of(sys);
  auto solve = [&](const char* n) { return solve_plan(m, plan(m, n)).answer; };
  auto gra = solve("gra"), reach = solve("reach"), terminal = solve("terminal");
  const std::size_t i0 = 60;  // x = -1
  ASSERT_NEAR(xs(static_cast<int>(i0)), -1, 1e-12);
  fmt::print("  x = -1: DP {:.4f}, planned GRA {:.4f}, max(V_reach, V_terminal) = max({:.4f}, {:.4f})\n", dp[i0],
             gra[i0], reach[i0], terminal[i0]);
  EXPECT_GT(dp[i0], 0.3);
  EXPECT_NEAR(gra[i0], dp[i0], 0.1);
  EXPECT_LT(std::max(reach[i0], terminal[i0]), -0.3);
  for (std::size_t i = 0; i < gra.size(); ++i)
    EXPECT_GE(gra[i], std::max(reach[i], terminal[i]) - 1e-3) << "minimax inequality at node " << i;
}

// --bound under: G[0,2] c | F[0,2] p is not exactly decomposable (the
// disjuncts' constraints differ); max(V1, V2) must stay below the value.
TEST(ExactRules, BoundUnderIsSound) {
  Model m = model_of(std::string(kSystem) + "spec s = G[0,2] c | F[0,2] p\n");
  PlanOptions o;
  o.bound_under = true;
  Plan pl = plan(m, "s", o);
  ASSERT_TRUE(pl.bound);
  auto bound = solve_plan(m, pl).answer;
  Bookkeeping b;
  b.T = 2;
  b.init = [](double x) { return Y{C(x), P(x)}; };
  b.step = [](const Y& y, double x, double) { return Y{std::min(y[0], C(x)), std::max(y[1], P(x))}; };
  b.payoff = [](const Y& y, double) { return std::max(y[0], y[1]); };
  auto dp = augmented_dp(b);
  double worst = -1e9;
  for (int i = 20; i <= kNx - 21; ++i) worst = std::max(worst, bound[static_cast<std::size_t>(i)] - dp[static_cast<std::size_t>(i)]);
  fmt::print("  max(V1, V2) - V_dp <= {:.4f}\n", worst);
  EXPECT_LE(worst, 0.1);  // below the value, up to the DP's discretization error
}

// Negation through Lemma 2: !((c U[0,2] p) | G[0,2] c) is, in NNF, a
// conjunction of a release and an eventually; it is planned as the Lemma-2
// negation of the GRA chain. The DP: the GRA's bookkeeping, payoff negated.
TEST(ExactRules, NegatedGraThroughLemma2) {
  Bookkeeping b;
  b.T = 2;
  b.init = [](double x) { return Y{C(x), std::min(P(x), C(x))}; };
  b.step = [](const Y& y, double x, double) {
    double m = std::min(y[0], C(x));
    return Y{m, std::max(y[1], std::min(P(x), m))};
  };
  b.payoff = [](const Y& y, double) { return -std::max(y[1], y[0]); };
  // the negated task rewards leaving the grid to the left, where the DP
  // (clamped) and the PDE (extrapolated) differ: compare away from it
  expect_exact(compare(kSystem, "!((c U[0,2] p) | G[0,2] c)", b, 1, 1.2));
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

// ---- the memory construction (docs/memory.md): conjunctions of reach tasks.
// The bookkeeping is one running max per task (and a running min per until
// or G part); the payoff their min. p is at x = 1, r at x = -1; the worst
// speed is 0.5, so from x = 0 visiting both robustly by rho takes 3 + 6 rho:
// with T = 4, V(0) = 1/6, while min(V_p, V_r) = 0.5 there.
bool in_window(double t, double a, double b) { return t >= a - 1e-9 && t <= b + 1e-9; }

// Overlapping windows of different ends: p in [0, 3], r in [1, 4].
TEST(ExactRules, MemoryTwoTasksOverlappingWindows) {
  Bookkeeping b;
  b.T = 4;
  b.init = [](double x) { return Y{P(x), kLow}; };
  b.step = [](const Y& y, double x, double t) {
    return Y{in_window(t, 0, 3) ? std::max(y[0], P(x)) : y[0], in_window(t, 1, 4) ? std::max(y[1], R(x)) : y[1]};
  };
  b.payoff = [](const Y& y, double) { return std::min(y[0], y[1]); };
  expect_exact(compare(kSystem, "F[0,3] p & F[1,4] r", b, 6));
}

// The same window, and the check has teeth: the same DP against min(V_p,
// V_r), the value a planner without memory would give, differs by far more
// than the tolerance, while the memory construction agrees with it.
TEST(ExactRules, MemoryNegativeControlMinOfValues) {
  Bookkeeping b;
  b.T = 4;
  b.init = [](double x) { return Y{P(x), R(x)}; };
  b.step = [](const Y& y, double x, double) { return Y{std::max(y[0], P(x)), std::max(y[1], R(x))}; };
  b.payoff = [](const Y& y, double) { return std::min(y[0], y[1]); };
  const auto dp = augmented_dp(b);
  Model m = model_of(std::string(kSystem) + "spec vp = F[0,4] p\nspec vr = F[0,4] r\nspec both = F[0,4] p & F[0,4] r\n");
  const auto vp = solve_plan(m, plan(m, "vp")).answer, vr = solve_plan(m, plan(m, "vr")).answer;
  const auto both = solve_plan(m, plan(m, "both")).answer;
  double naive = 0, memory = 0;
  int mismatch = 0;
  for (int i = 20; i <= kNx - 21; i += 4) {
    const auto u = static_cast<std::size_t>(i);
    naive = std::max(naive, std::fabs(std::min(vp[u], vr[u]) - dp[u]));
    memory = std::max(memory, std::fabs(both[u] - dp[u]));
    if (std::fabs(dp[u]) > 0.05 && (dp[u] > 0) != (both[u] > 0)) ++mismatch;
  }
  const std::size_t i0 = 100;  // x = 0
  fmt::print("  x = 0: DP {:.4f}, memory {:.4f}, min(V_p, V_r) {:.4f}; max differences: memory {:.4f}, naive {:.4f}\n",
             dp[i0], both[i0], std::min(vp[i0], vr[i0]), memory, naive);
  EXPECT_NEAR(dp[i0], 1.0 / 6, 0.1);
  EXPECT_GT(naive, 0.25);
  EXPECT_LE(memory, 0.1);
  EXPECT_EQ(mismatch, 0);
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

#else
// Reach-always-avoid in the table's form, with an until constraint:
// G[0,2.5] c & (g2 U[0,2] p), g2 = 1.2 - |x - 0.5|: three bookkeeping
// coordinates (running min c, running min g2, running max of min(p, m_g2)).
TEST(ExactRulesSlow, ReachAlwaysAvoidWithUntilConstraint) {
  const std::string sys = std::string(kSystem) + "pred g2 = 1.2 - abs(x - 0.5)\n";
  auto G2 = [](double x) { return 1.2 - std::fabs(x - 0.5); };
  BookkeepingK<3> b;
  b.T = 2.5;
  b.ny = 21;
  b.init = [&](double x) { return BookkeepingK<3>::Y{C(x), G2(x), std::min(P(x), G2(x))}; };
  b.step = [&](const BookkeepingK<3>::Y& y, double x, double t) {
    double mc = std::min(y[0], C(x)), mg = std::min(y[1], G2(x));
    double z = t <= 2 + 1e-9 ? std::max(y[2], std::min(P(x), mg)) : y[2];
    return BookkeepingK<3>::Y{mc, mg, z};
  };
  b.payoff = [](const BookkeepingK<3>::Y& y, double) { return std::min(y[0], y[2]); };
  // coarser bookkeeping axes (21 nodes): interpolation error up to ~0.05 more
  expect_exact(compare(sys, "G[0,2.5] c & (g2 U[0,2] p)", b, 3), 0.15);
}


// ---- the memory construction with three bookkeeping coordinates
bool in_window(double t, double a, double b) { return t >= a - 1e-9 && t <= b + 1e-9; }
using Y3 = BookkeepingK<3>::Y;

// The same window (also in the default suite, through the negative control).
TEST(ExactRulesSlow, MemoryTwoTasksSameWindow) {
  BookkeepingK<2> b;
  b.T = 4;
  b.init = [](double x) { return BookkeepingK<2>::Y{P(x), R(x)}; };
  b.step = [](const BookkeepingK<2>::Y& y, double x, double) { return BookkeepingK<2>::Y{std::max(y[0], P(x)), std::max(y[1], R(x))}; };
  b.payoff = [](const BookkeepingK<2>::Y& y, double) { return std::min(y[0], y[1]); };
  expect_exact(compare(kSystem, "F[0,4] p & F[0,4] r", b, 3));
}

// Windows that differ and do not overlap: r in [0, 1.5], then p in [2, 4].
TEST(ExactRulesSlow, MemoryTwoTasksDifferentWindows) {
  BookkeepingK<2> b;
  b.T = 4;
  b.init = [](double x) { return BookkeepingK<2>::Y{kLow, R(x)}; };
  b.step = [](const BookkeepingK<2>::Y& y, double x, double t) {
    return BookkeepingK<2>::Y{in_window(t, 2, 4) ? std::max(y[0], P(x)) : y[0], in_window(t, 0, 1.5) ? std::max(y[1], R(x)) : y[1]};
  };
  b.payoff = [](const BookkeepingK<2>::Y& y, double) { return std::min(y[0], y[1]); };
  expect_exact(compare(kSystem, "F[2,4] p & F[0,1.5] r", b, 4));
}


// A point window: p exactly at t = 2, r in [0, 3] (claimed at 2 by the terminal port).
TEST(ExactRulesSlow, MemoryPointWindow) {
  BookkeepingK<2> b;
  b.T = 3;
  b.init = [](double x) { return BookkeepingK<2>::Y{kLow, R(x)}; };
  b.step = [](const BookkeepingK<2>::Y& y, double x, double t) {
    return BookkeepingK<2>::Y{std::fabs(t - 2) < 1e-9 ? std::max(y[0], P(x)) : y[0], std::max(y[1], R(x))};
  };
  b.payoff = [](const BookkeepingK<2>::Y& y, double) { return std::min(y[0], y[1]); };
  Model m = model_of(std::string(kSystem) + "spec s = F[2,2] p & F[0,3] r\n");
  expect_exact(compare(kSystem, "F[2,2] p & F[0,3] r", b, plan(m, "s").stages.size()));
}

// k = 3: p at 1, r at -1, g at 0 (radius 0.3), all in [0, 4].
TEST(ExactRulesSlow, MemoryThreeTasks) {
  BookkeepingK<3> b;
  b.T = 4;
  b.ny = 21;
  b.init = [](double x) { return Y3{P(x), R(x), Gs(x)}; };
  b.step = [](const Y3& y, double x, double) {
    return Y3{std::max(y[0], P(x)), std::max(y[1], R(x)), std::max(y[2], Gs(x))};
  };
  b.payoff = [](const Y3& y, double) { return std::min({y[0], y[1], y[2]}); };
  expect_exact(compare(kSystem, "F[0,4] p & F[0,4] r & F[0,4] g", b, 7), 0.15);
}

// k = 3 with different windows: g early, r in the middle, p late.
TEST(ExactRulesSlow, MemoryThreeTasksDifferentWindows) {
  BookkeepingK<3> b;
  b.T = 4;
  b.ny = 21;
  b.init = [](double x) { return Y3{kLow, kLow, Gs(x)}; };
  b.step = [](const Y3& y, double x, double t) {
    return Y3{in_window(t, 2, 4) ? std::max(y[0], P(x)) : y[0], in_window(t, 0.5, 3) ? std::max(y[1], R(x)) : y[1],
              in_window(t, 0, 2) ? std::max(y[2], Gs(x)) : y[2]};
  };
  b.payoff = [](const Y3& y, double) { return std::min({y[0], y[1], y[2]}); };
  Model m = model_of(std::string(kSystem) + "spec s = F[2,4] p & F[0.5,3] r & F[0,2] g\n");
  expect_exact(compare(kSystem, "F[2,4] p & F[0.5,3] r & F[0,2] g", b, plan(m, "s").stages.size()), 0.15);
}

// An until: (c U[0,4] p) & F[0,4] r, c = 1.5 - |x| until p is reached (only).
TEST(ExactRulesSlow, MemoryWithUntil) {
  BookkeepingK<3> b;
  b.T = 4;
  b.ny = 21;
  b.init = [](double x) { return Y3{C(x), std::min(P(x), C(x)), R(x)}; };
  b.step = [](const Y3& y, double x, double) {
    const double mc = std::min(y[0], C(x));
    return Y3{mc, std::max(y[1], std::min(P(x), mc)), std::max(y[2], R(x))};
  };
  b.payoff = [](const Y3& y, double) { return std::min(y[1], y[2]); };
  expect_exact(compare(kSystem, "(c U[0,4] p) & F[0,4] r", b, 3), 0.15);
}

// A G part: G[0,4] c & F[0,4] p & F[0,3] r (W = V of the finished memory, in lockstep).
TEST(ExactRulesSlow, MemoryWithAlways) {
  BookkeepingK<3> b;
  b.T = 4;
  b.ny = 21;
  b.init = [](double x) { return Y3{C(x), P(x), R(x)}; };
  b.step = [](const Y3& y, double x, double t) {
    return Y3{std::min(y[0], C(x)), std::max(y[1], P(x)), in_window(t, 0, 3) ? std::max(y[2], R(x)) : y[2]};
  };
  b.payoff = [](const Y3& y, double) { return std::min({y[0], y[1], y[2]}); };
  Model m = model_of(std::string(kSystem) + "spec s = G[0,4] c & F[0,4] p & F[0,3] r\n");
  expect_exact(compare(kSystem, "G[0,4] c & F[0,4] p & F[0,3] r", b, plan(m, "s").stages.size()), 0.15);
}

// A disjunction of conjunctions: (F[0,4] p & F[0,3] r) | (F[0,2] g & F[0,4] p), one memory of three tasks.
TEST(ExactRulesSlow, MemoryDisjunctionOfConjunctions) {
  BookkeepingK<3> b;
  b.T = 4;
  b.ny = 21;
  b.init = [](double x) { return Y3{P(x), R(x), Gs(x)}; };
  b.step = [](const Y3& y, double x, double t) {
    return Y3{std::max(y[0], P(x)), in_window(t, 0, 3) ? std::max(y[1], R(x)) : y[1],
              in_window(t, 0, 2) ? std::max(y[2], Gs(x)) : y[2]};
  };
  b.payoff = [](const Y3& y, double) { return std::max(std::min(y[0], y[1]), std::min(y[2], y[0])); };
  const std::string spec = "(F[0,4] p & F[0,3] r) | (F[0,2] g & F[0,4] p)";
  Model m = model_of(std::string(kSystem) + "spec s = " + spec + "\n");
  Plan pl = plan(m, "s");
  ASSERT_EQ(pl.memories.size(), 1u);
  EXPECT_EQ(pl.memories[0].tasks.size(), 3u);
  expect_exact(compare(kSystem, spec, b, pl.stages.size()), 0.15);
}

// 2-D: x' = u1 + d1, y' = u2 + d2 (u in [-1, 1]^2, d in [-0.5, 0.5]^2), two
// discs to visit, F[0,2.5] a & F[0,2.5] b, against a 2-D DP with two
// running maxima (h = 2 dx, moves on nodes; the bookkeeping on 21 nodes).
TEST(ExactRulesSlow, MemoryTwoTasks2D) {
  const std::string sys = R"(
system plane {
  state { x in [-1.5, 1.5] nodes 61; y in [-1.5, 1.5] nodes 61 }
  control     u[2] in box(-1, 1)
  disturbance d[2] in box(-0.5, 0.5)
  dynamics { x' = u[0] + d[0]; y' = u[1] + d[1] }
}
pred a = 0.4 - norm(x - 0.6, y - 0.6)
pred b = 0.4 - norm(x + 0.6, y)
spec both = F[0,2.5] a & F[0,2.5] b
spec va = F[0,2.5] a
spec vb = F[0,2.5] b
)";
  auto A = [](double x, double y) { return 0.4 - std::hypot(x - 0.6, y - 0.6); };
  auto Bf = [](double x, double y) { return 0.4 - std::hypot(x + 0.6, y); };
  constexpr int n = 61, ny = 21;
  constexpr double lo = -1.5, dx = 3.0 / (n - 1), h = 2 * dx, ylo = -1.5, yhi = 0.5;
  const int steps = static_cast<int>(std::lround(2.5 / h));
  auto X = [&](int i) { return lo + i * dx; };
  auto Yv = [&](int j) { return ylo + j * (yhi - ylo) / (ny - 1); };
  const std::size_t plane = ny * ny, N = static_cast<std::size_t>(n) * n * plane;
  std::vector<double> W(N), Wn(N);
  auto at = [&](int i, int j, int a, int c) { return ((static_cast<std::size_t>(i) * n + j) * ny + a) * ny + c; };
  auto interp = [&](const std::vector<double>& V, int i, int j, double y0, double y1) {
    auto cell = [&](double y, int& k, double& f) {
      double s = (std::clamp(y, ylo, yhi) - ylo) / (yhi - ylo) * (ny - 1);
      k = std::min(static_cast<int>(s), ny - 2);
      f = s - k;
    };
    int k0, k1;
    double f0, f1;
    cell(y0, k0, f0);
    cell(y1, k1, f1);
    return (1 - f0) * (1 - f1) * V[at(i, j, k0, k1)] + f0 * (1 - f1) * V[at(i, j, k0 + 1, k1)] +
           (1 - f0) * f1 * V[at(i, j, k0, k1 + 1)] + f0 * f1 * V[at(i, j, k0 + 1, k1 + 1)];
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int a = 0; a < ny; ++a)
        for (int c = 0; c < ny; ++c) W[at(i, j, a, c)] = std::min(Yv(a), Yv(c));
  const double us[] = {-1, 0, 1}, ds[] = {-0.5, 0, 0.5};
  for (int k = steps - 1; k >= 0; --k) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int a = 0; a < ny; ++a)
          for (int c = 0; c < ny; ++c) {
            double best = -1e300;
            for (double u0 : us)
              for (double u1 : us) {
                double worst = 1e300;
                for (double d0 : ds)
                  for (double d1 : ds) {
                    const int i1 = std::clamp(i + static_cast<int>(std::lround((u0 + d0) * h / dx)), 0, n - 1);
                    const int j1 = std::clamp(j + static_cast<int>(std::lround((u1 + d1) * h / dx)), 0, n - 1);
                    worst = std::min(worst, interp(W, i1, j1, std::max(Yv(a), A(X(i1), X(j1))),
                                                   std::max(Yv(c), Bf(X(i1), X(j1)))));
                  }
                best = std::max(best, worst);
              }
            Wn[at(i, j, a, c)] = best;
          }
    std::swap(W, Wn);
  }
  Model m = model_of(sys);
  Plan pl = plan(m, "both");
  EXPECT_EQ(pl.stages.size(), 3u) << to_text(pl);
  const auto v = solve_plan(m, pl).answer;
  const auto va = solve_plan(m, plan(m, "va")).answer, vb = solve_plan(m, plan(m, "vb")).answer;
  double err = 0, naive = 0;
  int mismatch = 0;
  for (int i = 10; i <= n - 11; i += 2)
    for (int j = 10; j <= n - 11; j += 2) {
      const double dp = interp(W, i, j, A(X(i), X(j)), Bf(X(i), X(j)));
      const std::size_t g = static_cast<std::size_t>(i) * n + static_cast<std::size_t>(j);
      err = std::max(err, std::fabs(v[g] - dp));
      naive = std::max(naive, std::fabs(std::min(va[g], vb[g]) - dp));
      if (std::fabs(dp) > 0.05 && (dp > 0) != (v[g] > 0)) ++mismatch;
    }
  fmt::print("  2-D F[0,2.5] a & F[0,2.5] b: max |V_plan - V_dp| = {:.4f}, max |min(V_a, V_b) - V_dp| = {:.4f}\n", err,
             naive);
  EXPECT_LE(err, 0.15);
  EXPECT_EQ(mismatch, 0);
  EXPECT_GT(naive, 0.2);
}

#endif

}  // namespace
}  // namespace hjc::test
