// The solver in single precision (SolverSettings::precision = float32)
// against the same solve in double: the error bound max |dV| <= 1e-3 max |V|
// on Counter-Example 1, a 2-D problem with field and time-dependent
// coefficients and tubes, and Air3D; +-inf tubes, NaN detection, the memory
// estimate and limit, bitwise equality across thread counts; and the float
// derivative kernels against the double ones.

#include "bench/problems.hpp"

#include "runtime/derivatives/eno2.hpp"
#include "runtime/derivatives/eno3.hpp"
#include "runtime/derivatives/upwind1.hpp"
#include "runtime/derivatives/weno5.hpp"
#include "runtime/memory.hpp"
#include "runtime/solve_error.hpp"
#include "runtime/stage_solver.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

using namespace hjc::bench;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

SolverSettings single(SolverSettings s = {}) {
  s.precision = Precision::float32;
  return s;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

// Solves in double and in single; checks that single is within 1e-3 max |V|
// of double and differs from it at all (it really ran in float). Returns
// the relative error.
double single_error(const Grid& g, const Stage& st, SolverSettings s = {}) {
  const auto d = solve_stage(g, st, s).stages[0].value_t0;
  const auto f = solve_stage(g, st, single(s)).stages[0].value_t0;
  EXPECT_EQ(d.size(), f.size());
  const double err = max_abs_diff(d, f), scale = max_abs(d);
  EXPECT_LE(err, 1e-3 * scale) << st.name;
  EXPECT_GT(err, 0.0) << st.name << ": single precision gave the double values bit for bit";
  for (double x : f) EXPECT_EQ(static_cast<double>(static_cast<float>(x)), x) << "not a float value";
  std::printf("[ single ] %s: max |dV| = %.3g, max |V| = %.3g, relative %.3g\n", st.name.c_str(), err, scale,
              err / scale);
  return err / scale;
}

// Counter-Example 1: x' = u + d, u in [0,1], d in [-1,1], T = 4; V(-2, 0) = 1.
TEST(SinglePrecision, CounterExample1WithinTheBound) {
  const Grid g({Axis{"x", -6, 6, 1201, false}});
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(1, 1, 1));
  dyn->g(0, 0) = Source::constant(1.0);
  dyn->dcoef(0, 0) = Source::constant(1.0);
  dyn->U.factors = {SetFactor::box(0, {0.0}, {1.0})};
  dyn->Dset.factors = {SetFactor::box(0, {-1.0}, {1.0})};
  Stage st{"counter-example 1", 0, 4, dyn, Source::field(sample(g, [](auto x) { return 1 - std::fabs(x[0]); })),
           Source::constant(kInf), Source::field(sample(g, [](auto x) { return 1 - x[0]; })), {}};
  single_error(g, st);
  const auto f = solve_stage(g, st, single()).stages[0].value_t0;
  EXPECT_NEAR(f[400], 1.0, 0.02);  // x = -2
}

// A 2-D problem that exercises every float path: rotating drift and a
// state-dependent gain (coefficient fields), a time-dependent drift (its
// float copy refreshed), a ball control, a box disturbance, a target disk,
// a moving constraint (a time field) and a terminal field.
Stage rich_2d(const Grid& g) {
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(2, 2, 2));
  dyn->f0[0] = Source::field(sample(g, [](auto x) { return -0.5 * x[1]; }));
  dyn->f0[1] = Source::time_field([&g](double t, std::span<double> out) {
    std::vector<double> x(2);
    for (std::size_t i = 0; i < out.size(); ++i) {
      g.point(i, x);
      out[i] = 0.5 * x[0] + 0.2 * std::sin(t);
    }
  });
  dyn->g(0, 0) = Source::field(sample(g, [](auto x) { return 1.0 + 0.2 * x[1] * x[1]; }));
  dyn->g(1, 1) = Source::constant(1.0);
  dyn->dcoef(0, 0) = dyn->dcoef(1, 1) = Source::constant(1.0);
  dyn->U.factors = {SetFactor::ball(0, {0.0, 0.0}, 1.0)};
  dyn->Dset.factors = {SetFactor::box(0, {-0.3, -0.3}, {0.3, 0.3})};
  Stage st;
  st.name = "2-D rich";
  st.t0 = 0;
  st.t1 = 1.5;
  st.dynamics = dyn;
  st.target = Source::field(sample(g, [](auto x) { return 0.3 - std::hypot(x[0] - 0.4, x[1]); }));
  st.constraint = Source::time_field([&g](double t, std::span<double> out) {
    std::vector<double> x(2);
    for (std::size_t i = 0; i < out.size(); ++i) {
      g.point(i, x);
      out[i] = std::hypot(x[0] + 0.2 - 0.3 * std::cos(t), x[1] - 0.3 * std::sin(t)) - 0.25;
    }
  });
  st.terminal = Source::field(sample(g, [](auto x) { return 0.5 - std::hypot(x[0] + 0.5, x[1] + 0.3); }));
  return st;
}

TEST(SinglePrecision, TwoDimensionalWithinTheBoundForEveryScheme) {
  const Grid g = square_grid(81, 1.2);
  const Stage st = rich_2d(g);
  for (Scheme sch : {Scheme::weno5, Scheme::eno3, Scheme::upwind1})
    for (Dissipation dis : {Dissipation::global_lf, Dissipation::local_lf}) {
      SolverSettings s;
      s.scheme = sch;
      s.dissipation = dis;
      SCOPED_TRACE(std::string(to_string(sch)) + (dis == Dissipation::local_lf ? " local" : " global"));
      single_error(g, st, s);
    }
}

TEST(SinglePrecision, Air3DWithinTheBound) {
  const Grid g = air3d_grid(41, 32, 24);
  single_error(g, air3d_stage(g, 1.5));
}

// Tubes holding +-inf at some nodes: no NaN in float either, the same as a
// huge finite stand-in, and within the bound of double.
TEST(SinglePrecision, InfiniteTubesStayClean) {
  const Grid g = square_grid(41, 2.0);
  auto r_with = [&](double outside) {
    return Source::field(sample(g, [outside](auto x) {
      const double d = 0.5 - std::hypot(x[0], x[1]);
      return d > -0.5 ? d : outside;
    }));
  };
  Stage st;
  st.name = "infinite tubes";
  st.t0 = 0;
  st.t1 = 0.5;
  st.dynamics = single_integrator(2, 1.0, 0.2);
  st.terminal = Source::field(sample(g, [](auto x) { return -1.0 - 0.1 * x[0]; }));
  st.target = r_with(-kInf);
  st.constraint = Source::field(sample(g, [](auto x) { return x[1] > 1.5 ? kInf : 3.0 - x[1]; }));
  const auto a = solve_stage(g, st, single()).stages[0].value_t0;
  for (double v : a) ASSERT_TRUE(std::isfinite(v));
  single_error(g, st);
  st.target = r_with(-1e30);  // still a float
  const auto b = solve_stage(g, st, single()).stages[0].value_t0;
  EXPECT_EQ(a, b);
}

TEST(SinglePrecision, BlowUpIsStillANaNError) {
  SolverSettings set = single();
  const BenchProblem p = blow_up(set);
  EXPECT_THAT([&] { solve_stage(p.grid, p.stage, set); }, ThrowsMessage<SolveError>(HasSubstr("NaN")));
}

TEST(SinglePrecision, ATerminalValueBeyondFloatRangeIsRefused) {
  const Grid g = square_grid(11, 1.0);
  Stage st;
  st.t0 = 0;
  st.t1 = 0.1;
  st.dynamics = single_integrator(2, 1.0, 0.0);
  st.terminal = Source::constant(1e39);
  EXPECT_NO_THROW(solve_stage(g, st));
  try {
    solve_stage(g, st, single());
    FAIL() << "expected a SolveError";
  } catch (const SolveError& e) {
    EXPECT_NE(std::string(e.what()).find("beyond single precision's range"), std::string::npos) << e.what();
  }
}

// Half the bytes per node for V and the Runge-Kutta buffers: a limit
// between the two estimates refuses double and admits single.
TEST(SinglePrecision, MemoryEstimateAndLimit) {
  const Grid g = square_grid(301, 1.0);
  Stage st;
  st.t0 = 0;
  st.t1 = 0.01;
  st.dynamics = single_integrator(2, 1.0, 0.0);
  st.terminal = Source::constant(0.0);  // no fields, no snapshots: the arrays and the scratch
  SolverSettings d;
  const std::uint64_t need_d = estimate_memory_bytes(g, std::span<const Stage>(&st, 1), d);
  const std::uint64_t need_s = estimate_memory_bytes(g, std::span<const Stage>(&st, 1), single());
  const std::uint64_t arrays = 3 * g.size() * sizeof(double);
  EXPECT_LE(need_d - need_s, need_d / 2);
  EXPECT_GE(need_d - need_s, arrays / 2);  // V and two RK buffers at 4 bytes instead of 8
  SolverSettings limited = d;
  limited.max_memory_bytes = (need_d + need_s) / 2;
  EXPECT_THROW(solve_stage(g, st, limited), SolveError);
  EXPECT_NO_THROW(solve_stage(g, st, single(limited)));
}

TEST(SinglePrecision, OneTwoAndThreeThreadsAreBitwiseEqual) {
  const Grid g = air3d_grid(21, 16, 12);
  const Stage st = air3d_stage(g, 0.5);
  for (Dissipation dis : {Dissipation::global_lf, Dissipation::local_lf}) {
    SolverSettings s1 = single(), s2 = single(), s3 = single();
    s1.dissipation = s2.dissipation = s3.dissipation = dis;
    s2.threads = 2;
    s3.threads = 3;
    const auto a = solve_stage(g, st, s1).stages[0].value_t0;
    const auto b = solve_stage(g, st, s2).stages[0].value_t0;
    const auto c = solve_stage(g, st, s3).stages[0].value_t0;
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(a.data(), c.data(), a.size() * sizeof(double)));
  }
}

// The float kernels against the double ones on a smooth line: the same
// derivatives to float rounding; and WENO5's float floor on a flat line and
// on differences far below float resolution (no 0/0, no overflow).
TEST(SinglePrecision, FloatKernelsMatchDoubleOnes) {
  const std::size_t n = 200;
  std::vector<double> ld(n + 6);
  for (std::size_t i = 0; i < ld.size(); ++i) ld[i] = std::sin(0.07 * static_cast<double>(i)) + 0.3;
  std::vector<float> lf(ld.begin(), ld.end());
  StencilRowsT<double> rd{};
  StencilRowsT<float> rf{};
  for (int r = 0; r < 7; ++r) {
    rd.row[r] = ld.data() + r;
    rf.row[r] = lf.data() + r;
  }
  const double inv_dx = 1.0 / 0.07;
  struct K {
    const char* name;
    DerivativeRowKernelT<double> d;
    DerivativeRowKernelT<float> f;
  };
  for (const K& k : {K{"upwind1", &upwind1_row<double>, &upwind1_row<float>},
                     K{"eno2", &eno2_row<double>, &eno2_row<float>}, K{"eno3", &eno3_row<double>, &eno3_row<float>},
                     K{"weno5", &weno5_row<double>, &weno5_row<float>}}) {
    std::vector<double> Ld(n), Rd(n);
    std::vector<float> Lf(n), Rf(n);
    k.d(rd, n, inv_dx, Ld.data(), Rd.data());
    k.f(rf, n, static_cast<float>(inv_dx), Lf.data(), Rf.data());
    for (std::size_t j = 0; j < n; ++j) {
      // differences of values rounded to float: |error| ~ 1e-7 / dx
      EXPECT_NEAR(Lf[j], Ld[j], 2e-5) << k.name << " at " << j;
      EXPECT_NEAR(Rf[j], Rd[j], 2e-5) << k.name << " at " << j;
    }
  }
  for (float amplitude : {0.0f, 1e-12f, 1e-30f}) {
    std::vector<float> line(n + 6);
    for (std::size_t i = 0; i < line.size(); ++i) line[i] = amplitude * static_cast<float>(i % 3);
    for (int r = 0; r < 7; ++r) rf.row[r] = line.data() + r;
    std::vector<float> L(n), R(n);
    weno5_row(rf, n, 100.0f, L.data(), R.data());
    for (std::size_t j = 0; j < n; ++j) {
      ASSERT_TRUE(std::isfinite(L[j]) && std::isfinite(R[j])) << amplitude << " at " << j;
      EXPECT_LE(std::fabs(L[j]), 1e-3f);
    }
  }
}

}  // namespace
