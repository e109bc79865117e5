// The closed-form Hamiltonian (support functions) and the dissipation bound,
// row kernels and the point-wise API, against brute-force max-min over dense
// samples of U and D: boxes, balls (2-D and 3-D), products, state-dependent
// G and D. Also the optimal control / worst disturbance.

#include "runtime/hamiltonian.hpp"
#include "runtime/input_set.hpp"
#include "runtime/stage_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

using namespace hjc::rt;

namespace {

// Dense samples of one factor: a box's full tensor grid (vertices included);
// a ball's boundary (where linear functions attain their extrema) plus center.
std::vector<std::vector<double>> factor_samples(const SetFactor& f) {
  std::vector<std::vector<double>> out;
  const std::size_t m = f.dim();
  if (f.kind == SetFactor::Kind::box) {
    const int k = m == 1 ? 21 : m == 2 ? 11 : 5;  // vertices included: exact for linear objectives
    std::vector<int> idx(m, 0);
    for (;;) {
      std::vector<double> s(m);
      for (std::size_t i = 0; i < m; ++i) s[i] = f.lo[i] + (f.hi[i] - f.lo[i]) * idx[i] / (k - 1);
      out.push_back(s);
      std::size_t i = 0;
      while (i < m && ++idx[i] == k) idx[i++] = 0;
      if (i == m) break;
    }
    return out;
  }
  out.push_back(f.center);
  if (m == 1) {
    out.push_back({f.center[0] - f.radius});
    out.push_back({f.center[0] + f.radius});
  } else if (m == 2) {
    for (int a = 0; a < 720; ++a) {
      const double th = 2 * std::numbers::pi * a / 720;
      out.push_back({f.center[0] + f.radius * std::cos(th), f.center[1] + f.radius * std::sin(th)});
    }
  } else {
    const int N = 5000;  // Fibonacci sphere
    for (int a = 0; a < N; ++a) {
      const double z = 1 - 2 * (a + 0.5) / N, r = std::sqrt(1 - z * z), ph = a * std::numbers::pi * (3 - std::sqrt(5.0));
      out.push_back({f.center[0] + f.radius * r * std::cos(ph), f.center[1] + f.radius * r * std::sin(ph),
                     f.center[2] + f.radius * z});
    }
  }
  return out;
}

// Samples of a product set: since the objective is separable over factors,
// max-min over the product = sum over factors; but we brute-force the product
// literally for small sets, and per factor otherwise (documented per call).
std::vector<std::vector<double>> product_samples(const InputSet& s) {
  std::vector<std::vector<double>> acc{{}};
  for (const SetFactor& f : s.factors) {
    const auto fs = factor_samples(f);
    std::vector<std::vector<double>> next;
    for (const auto& a : acc)
      for (const auto& b : fs) {
        auto c = a;
        c.insert(c.end(), b.begin(), b.end());
        next.push_back(std::move(c));
      }
    acc = std::move(next);
  }
  return acc;
}

struct SetCase {
  const char* name;
  InputSet U, D;
  double tol;
  bool sparse_constant = false;  // G, D: one constant entry per column (the solver's one-pass path)
};

std::vector<SetCase> setups() {
  std::vector<SetCase> s;
  {
    SetCase a{"box_box", {}, {}, 1e-12};
    a.U.factors = {SetFactor::box(0, {-1.0, 0.5}, {2.0, 1.5})};
    a.D.factors = {SetFactor::box(0, {-0.3}, {0.7})};
    s.push_back(a);
  }
  {
    SetCase a{"ball_ball", {}, {}, 1e-4};
    a.U.factors = {SetFactor::ball(0, {0.2, -0.1}, 1.3)};
    a.D.factors = {SetFactor::ball(0, {0.0, 0.4}, 0.6)};
    s.push_back(a);
  }
  {
    SetCase a{"product", {}, {}, 1e-4};
    a.U.factors = {SetFactor::box(0, {0.0}, {1.0}), SetFactor::ball(1, {0.0, 0.0}, 0.5)};
    a.D.factors = {SetFactor::ball(0, {0.1}, 0.2), SetFactor::box(1, {-1.0}, {-0.5})};
    s.push_back(a);
  }
  {
    SetCase a{"ball_constant_gains", {}, {}, 1e-4, true};
    a.U.factors = {SetFactor::ball(0, {0.3, -0.2}, 0.8)};
    a.D.factors = {SetFactor::ball(0, {0.1}, 0.4), SetFactor::ball(1, {0.0, 0.0}, 0.5)};
    s.push_back(a);
  }
  {
    SetCase a{"ball3", {}, {}, 2e-3};
    a.U.factors = {SetFactor::ball(0, {0.0, 0.0, 0.0}, 1.0)};
    a.D.factors = {SetFactor::box(0, {-1.0, -1.0}, {1.0, 1.0})};
    s.push_back(a);
  }
  return s;
}

class Brute : public ::testing::TestWithParam<int> {};

TEST_P(Brute, ClosedFormMatchesMaxMinOverSamples) {
  SetCase su = setups()[static_cast<std::size_t>(GetParam())];
  const std::size_t n = 3, nu = su.U.dim(), nd = su.D.dim(), N = 16;  // 3 states, a row of 16 nodes
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> Ud(-1.5, 1.5);
  // state-dependent coefficients: each a field over the row (some zero, some constant)
  std::vector<std::vector<double>> f0(n, std::vector<double>(N)), G(n * nu, std::vector<double>(N)),
      D(n * nd, std::vector<double>(N));
  for (auto* M : {&f0, &G, &D})
    for (auto& c : *M)
      for (double& x : c) x = Ud(rng);
  for (double& x : G[1]) x = 0.0;   // a zero coefficient
  for (double& x : D[0]) x = 0.75;  // a constant one
  std::vector<bool> constant_g(n * nu, false), constant_d(n * nd, false);
  if (su.sparse_constant) {
    auto sparsify = [&](std::vector<std::vector<double>>& M, std::size_t m, std::vector<bool>& isc) {
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t c = 0; c < m; ++c) {
          auto& col = M[i * m + c];
          const double v = i == c % n ? (c % 2 ? -1.5 : 2.0) : 0.0;
          for (double& x : col) x = v;
          isc[i * m + c] = v != 0.0;
        }
    };
    sparsify(G, nu, constant_g);
    sparsify(D, nd, constant_d);
  }
  Dynamics dyn = Dynamics::zeros(n, nu, nd);
  dyn.U = su.U;
  dyn.Dset = su.D;

  // the row kernel's view of the same coefficients
  RowHamiltonian h;
  h.dims = static_cast<int>(n);
  for (std::size_t i = 0; i < n; ++i) h.drift.push_back({static_cast<int>(i), CoefView{f0[i].data(), 0.0}});
  auto build = [&](const InputSet& set, std::vector<std::vector<double>>& M, std::size_t m,
                   std::vector<FactorTerms>& out) {
    for (const SetFactor& f : set.factors) {
      FactorTerms ft;
      ft.set = f;
      ft.columns.resize(f.dim());
      for (std::size_t c = 0; c < f.dim(); ++c)
        for (std::size_t i = 0; i < n; ++i) {
          auto& col = M[i * m + f.offset + c];
          if (su.sparse_constant) {
            const auto& isc = &M == &G ? constant_g : constant_d;
            if (isc[i * m + f.offset + c]) ft.columns[c].push_back({static_cast<int>(i), CoefView{nullptr, col[0]}});
            continue;
          }
          if (&col == &G[1]) continue;  // zero: skipped as the solver does
          if (&col == &D[0]) {
            ft.columns[c].push_back({static_cast<int>(i), CoefView{nullptr, 0.75}});
            continue;
          }
          ft.columns[c].push_back({static_cast<int>(i), CoefView{col.data(), 0.0}});
        }
      out.push_back(std::move(ft));
    }
  };
  build(su.U, G, nu, h.control);
  build(su.D, D, nd, h.disturbance);

  std::vector<std::vector<double>> p(n, std::vector<double>(N));
  for (auto& r : p)
    for (double& x : r) x = Ud(rng);
  const double* pp[3] = {p[0].data(), p[1].data(), p[2].data()};
  std::vector<double> H(N), A(N), s1(N), s2(N), s3(N), s4(N), s5(N);
  const HamiltonianScratch sc{s1.data(), s2.data(), s3.data(), s4.data(), s5.data()};
  hamiltonian_row(h, 0, N, pp, H.data(), sc);

  const auto us = product_samples(su.U), ds = product_samples(su.D);
  for (std::size_t j = 0; j < N; ++j) {
    AffineCoefficients c;
    for (std::size_t i = 0; i < n; ++i) c.f0.push_back(f0[i][j]);
    for (auto& col : G) c.G.push_back(col[j]);
    for (auto& col : D) c.D.push_back(col[j]);
    const double pj[3] = {p[0][j], p[1][j], p[2][j]};
    // brute force: max over u of min over d of p . f
    double best = -INFINITY;
    std::vector<double> fmax(n, 0.0);
    for (const auto& u : us) {
      double worst = INFINITY;
      for (const auto& d : ds) {
        double v = 0;
        for (std::size_t i = 0; i < n; ++i) {
          double fi = c.f0[i];
          for (std::size_t a = 0; a < nu; ++a) fi += c.G[i * nu + a] * u[a];
          for (std::size_t b = 0; b < nd; ++b) fi += c.D[i * nd + b] * d[b];
          v += pj[i] * fi;
        }
        worst = std::min(worst, v);
      }
      best = std::max(best, worst);
    }
    EXPECT_NEAR(H[j], best, su.tol * (1 + std::fabs(best))) << su.name << " node " << j;
    EXPECT_NEAR(hamiltonian(dyn, c, pj), H[j], 1e-12 * (1 + std::fabs(best))) << su.name << " point-wise API";

    // alpha_i = |f0_i| + max_u |(G u)_i| + max_d |(D d)_i| by brute force
    for (std::size_t i = 0; i < n; ++i) {
      double gu = 0, dd = 0;
      for (const auto& u : us) {
        double v = 0;
        for (std::size_t a = 0; a < nu; ++a) v += c.G[i * nu + a] * u[a];
        gu = std::max(gu, std::fabs(v));
      }
      for (const auto& d : ds) {
        double v = 0;
        for (std::size_t b = 0; b < nd; ++b) v += c.D[i * nd + b] * d[b];
        dd = std::max(dd, std::fabs(v));
      }
      alpha_row(h, static_cast<int>(i), 0, N, A.data(), sc);
      const double want = std::fabs(c.f0[i]) + gu + dd;
      EXPECT_GE(A[j], want - 1e-12) << su.name << " alpha must bound |f_i|";
      EXPECT_NEAR(A[j], want, su.tol * (1 + want)) << su.name << " alpha dim " << i;
    }

    // optimal control and worst disturbance attain the max-min
    const auto u = optimal_control(dyn, c, pj);
    const auto d = worst_disturbance(dyn, c, pj);
    double v = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double fi = c.f0[i];
      for (std::size_t a = 0; a < nu; ++a) fi += c.G[i * nu + a] * u[a];
      for (std::size_t b = 0; b < nd; ++b) fi += c.D[i * nd + b] * d[b];
      v += pj[i] * fi;
    }
    EXPECT_NEAR(v, H[j], 1e-12 * (1 + std::fabs(v))) << su.name << " p . f(u*, d*) = H";
  }
}

INSTANTIATE_TEST_SUITE_P(Sets, Brute, ::testing::Values(0, 1, 2, 3, 4), [](const ::testing::TestParamInfo<int>& i) {
  return std::string(setups()[static_cast<std::size_t>(i.param)].name);
});

// Balls of 3 and 4 components, each entering one state with a constant gain
// (the warehouse's d[4]), take a one-pass path: it must equal the general
// path (the same set with each gain given as a field, which the kernel sums
// column by column) bit for bit, and the point-wise Hamiltonian (support
// functions) to rounding. Gains are powers of two, so the two paths' scaled
// costates are the same numbers.
TEST(RowHamiltonian, ConstantGainBallsOfThreeAndFourComponentsInOnePass) {
  const std::size_t n = 4, N = 37;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> Ud(-2.0, 2.0);
  std::vector<std::vector<double>> p(n, std::vector<double>(N));
  for (auto& r : p)
    for (double& x : r) x = Ud(rng);
  p[2][5] = 0.0;  // a zero costate component
  for (std::size_t i = 0; i < n; ++i) p[i][7] = 0.0;  // a zero costate
  const double* pp[4] = {p[0].data(), p[1].data(), p[2].data(), p[3].data()};
  const double gu[4] = {2.0, -0.5, 1.0, 4.0}, gd[3] = {-1.0, 0.25, 2.0};
  Dynamics dyn = Dynamics::zeros(n, 4, 4);
  dyn.U.factors = {SetFactor::ball(0, {0.3, -0.2, 0.1, 0.7}, 0.8)};
  dyn.Dset.factors = {SetFactor::ball(0, {0.0, 0.0, 0.0}, 0.4), SetFactor::box(3, {-0.5}, {0.25})};
  AffineCoefficients c;
  c.f0.assign(n, 0.0);
  c.G.assign(n * 4, 0.0);
  c.D.assign(n * 4, 0.0);
  for (std::size_t a = 0; a < 4; ++a) c.G[a * 4 + a] = gu[a];          // u_a enters state a
  for (std::size_t b = 0; b < 3; ++b) c.D[((b + 1) % n) * 4 + b] = gd[b];  // d_b enters state b + 1
  c.D[0 * 4 + 3] = 1.0;                                                 // the box enters state 0
  std::vector<std::vector<double>> fields;  // the gains as fields, for the general path
  fields.reserve(16);
  auto build = [&](bool as_fields) {
    RowHamiltonian h;
    h.dims = static_cast<int>(n);
    auto factors = [&](const InputSet& set, const std::vector<double>& M, std::vector<FactorTerms>& out) {
      for (const SetFactor& f : set.factors) {
        FactorTerms ft;
        ft.set = f;
        ft.columns.resize(f.dim());
        for (std::size_t col = 0; col < f.dim(); ++col)
          for (std::size_t i = 0; i < n; ++i) {
            const double g = M[i * 4 + f.offset + col];
            if (g == 0.0) continue;
            if (as_fields && f.kind == SetFactor::Kind::ball) {
              fields.emplace_back(N, g);
              ft.columns[col].push_back({static_cast<int>(i), CoefView{fields.back().data(), 0.0}});
            } else {
              ft.columns[col].push_back({static_cast<int>(i), CoefView{nullptr, g}});
            }
          }
        out.push_back(std::move(ft));
      }
    };
    factors(dyn.U, c.G, h.control);
    factors(dyn.Dset, c.D, h.disturbance);
    return h;
  };
  std::vector<double> s1(N), s2(N), s3(N), s4(N), s5(N);
  const HamiltonianScratch sc{s1.data(), s2.data(), s3.data(), s4.data(), s5.data()};
  std::vector<double> fast(N), general(N);
  hamiltonian_row(build(false), 0, N, pp, fast.data(), sc);
  hamiltonian_row(build(true), 0, N, pp, general.data(), sc);
  for (std::size_t j = 0; j < N; ++j) {
    EXPECT_EQ(fast[j], general[j]) << "node " << j;
    const double pj[4] = {p[0][j], p[1][j], p[2][j], p[3][j]};
    const double want = hamiltonian(dyn, c, pj);
    EXPECT_NEAR(fast[j], want, 1e-12 * (1 + std::fabs(want))) << "node " << j;
  }
}

// Sums of terms c * p_dim with fields first and then constants (Air3D's
// drift and its control column) take a one-pass path: it must do the
// operations of the term-by-term passes in their order, bit for bit: the
// first product rounded on its own (or a sum from zero for the drift), each
// later term a multiply-add onto the running sum where the hardware fuses
// them. The literal twin below spells those operations out.
TEST(RowHamiltonian, FieldThenConstantSumsInOnePassDoTheTermByTermOperations) {
  auto madd = [](double a, double b, double c) { return kRowKernelsFuseMultiplyAdd ? std::fma(a, b, c) : a * b + c; };
  const std::size_t n = 41;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  std::vector<std::vector<double>> p(3, std::vector<double>(n)), f(4, std::vector<double>(n));
  for (auto* M : {&p, &f})
    for (auto& r : *M)
      for (double& x : r) x = U(rng);
  RowHamiltonian h;
  h.dims = 3;
  h.drift = {{0, CoefView{f[0].data(), 0.0}}, {1, CoefView{f[1].data(), 0.0}}, {2, CoefView{nullptr, -0.7}}};
  FactorTerms w;  // control w in [-1, 0.5]: column (field, field, constant), as Air3D's turn rate
  w.set = SetFactor::box(0, {-1.0}, {0.5});
  w.columns = {{{0, CoefView{f[2].data(), 0.0}}, {1, CoefView{f[3].data(), 0.0}}, {2, CoefView{nullptr, -1.0}}}};
  FactorTerms v;  // disturbance v in [-0.3, 1]: column (constant, constant)
  v.set = SetFactor::box(0, {-0.3}, {1.0});
  v.columns = {{{1, CoefView{nullptr, 0.6}}, {2, CoefView{nullptr, 1.3}}}};
  h.control = {w};
  h.disturbance = {v};
  std::vector<double> s1(n), s2(n), s3(n), s4(n), s5(n), H(n);
  const HamiltonianScratch sc{s1.data(), s2.data(), s3.data(), s4.data(), s5.data()};
  const double* pp[3] = {p[0].data(), p[1].data(), p[2].data()};
  hamiltonian_row(h, 0, n, pp, H.data(), sc);
  for (std::size_t j = 0; j < n; ++j) {
    double want = madd(-0.7, p[2][j], madd(f[1][j], p[1][j], madd(f[0][j], p[0][j], 0.0)));
    const double sw = madd(-1.0, p[2][j], madd(f[3][j], p[1][j], f[2][j] * p[0][j]));
    want += std::max(sw * -1.0, sw * 0.5);
    const double sv = madd(1.3, p[2][j], 0.6 * p[1][j]);
    want += std::min(sv * -0.3, sv * 1.0);
    EXPECT_EQ(H[j], want) << "node " << j;
  }
}

TEST(InputSet, Validate) {
  InputSet s;
  s.factors = {SetFactor::box(0, {0.0}, {1.0}), SetFactor::ball(2, {0.0}, 1.0)};
  EXPECT_NE(s.validate(), "");
  s.factors = {SetFactor::box(0, {1.0}, {0.0})};
  EXPECT_NE(s.validate(), "");
  s.factors = {SetFactor::ball(0, {0.0, 0.0}, -1.0)};
  EXPECT_NE(s.validate(), "");
  s.factors = {SetFactor::box(0, {0.0}, {1.0}), SetFactor::ball(1, {0.0, 0.0}, 1.0)};
  EXPECT_EQ(s.validate(), "");
  EXPECT_EQ(s.dim(), 3u);
}

TEST(InputSet, SupportAndArgmax) {
  InputSet s;
  s.factors = {SetFactor::box(0, {-1.0, 2.0}, {3.0, 4.0}), SetFactor::ball(2, {1.0, 1.0}, 2.0)};
  const double c[4] = {1.0, -2.0, 3.0, 4.0};
  EXPECT_DOUBLE_EQ(support(s, c), 3.0 - 4.0 + (3.0 + 4.0) + 2.0 * 5.0);
  const auto u = argmax(s, c);
  EXPECT_DOUBLE_EQ(u[0], 3.0);
  EXPECT_DOUBLE_EQ(u[1], 2.0);
  EXPECT_DOUBLE_EQ(u[2], 1.0 + 2.0 * 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(u[3], 1.0 + 2.0 * 4.0 / 5.0);
  const auto d = argmin(s, c);
  EXPECT_DOUBLE_EQ(d[0], -1.0);
  EXPECT_DOUBLE_EQ(d[1], 4.0);
  EXPECT_DOUBLE_EQ(max_abs_dot(s, c), std::max(support(s, c), -(-3.0 + -8.0 + 7.0 - 10.0)));
}

}  // namespace

// Off-grid: fields interpolated multilinearly (exact for affine fields), and
// the control that maximizes p . G(x) u.
TEST(OptimalControl, AtAPointBetweenNodes) {
  const Grid g({Axis{"x", -1, 1, 11, false}, Axis{"y", -1, 1, 11, false}});
  Dynamics dyn = Dynamics::zeros(2, 1, 1);
  std::vector<double> gy(g.size());
  std::vector<double> x(2);
  for (std::size_t i = 0; i < g.size(); ++i) {
    g.point(i, x);
    gy[i] = 2.0 * x[0] - x[1];
  }
  dyn.g(1, 0) = Source::field(gy);  // y' = (2x - y) u
  dyn.dcoef(0, 0) = Source::constant(1.0);
  dyn.U.factors = {SetFactor::box(0, {-1.0}, {0.5})};
  dyn.Dset.factors = {SetFactor::ball(0, {0.0}, 0.3)};
  const double pt[2] = {0.33, -0.71}, grad[2] = {0.4, 1.0};
  const auto c = coefficients_at_point(dyn, g, pt, 0.0);
  EXPECT_NEAR(c.G[1], 2 * 0.33 + 0.71, 1e-12);
  const auto u = optimal_control(dyn, g, grad, pt, 0.0);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_EQ(u[0], 0.5);  // p . G = 1.0 * 1.37 > 0: the upper bound
  const auto d = worst_disturbance(dyn, g, grad, pt, 0.0);
  EXPECT_DOUBLE_EQ(d[0], -0.3);  // p_x > 0: the disturbance pushes x down
}
