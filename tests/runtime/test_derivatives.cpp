// Derivative kernels: each against its literal twin (literal.hpp), on lines
// and along an outer axis, with both boundary kinds; and the observed order
// of accuracy on a smooth periodic function. Also the form the block loop
// reads them in (costate and jump) and the Lax-Friedrichs terms of it.

#include "literal.hpp"
#include "runtime/boundary.hpp"
#include "runtime/derivatives/eno2.hpp"
#include "runtime/derivatives/eno3.hpp"
#include "runtime/derivatives/upwind1.hpp"
#include "runtime/derivatives/weno5.hpp"
#include "runtime/lax_friedrichs.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

using namespace hjc::rt;
using hjc::test::derivative_literal;
using hjc::test::ghost_literal;
using hjc::test::rise_literal;
using hjc::test::Line;

namespace {

constexpr const char* kNames[] = {"upwind1", "eno2", "eno3", "weno5"};
constexpr DerivativeRowKernel kKernels[] = {&upwind1_row, &eno2_row, &eno3_row, &weno5_row};

constexpr double kInf = std::numeric_limits<double>::infinity();

// A ceiling for one end (boundary.hpp): the claimable values c_k, k = 1..3
// cells out, and c_0 at the edge node.
struct Ceil {
  double c[3] = {kInf, kInf, kInf};
  double c0 = kInf;
};

// Extension of a line of n nodes by the boundary rule of boundary.hpp.
Line extend(const std::vector<double>& v, AxisBoundary b, Ceil lo = {}, Ceil hi = {}) {
  return [&v, b, lo, hi](long k) {
    const long n = static_cast<long>(v.size());
    if (k >= 0 && k < n) return v[static_cast<std::size_t>(k)];
    if (b == AxisBoundary::periodic) return v[static_cast<std::size_t>(((k % n) + n) % n)];
    if (k < 0) return ghost_literal(v[0], v[1], lo.c[-k - 1], rise_literal(lo.c[-k - 1], lo.c0), -k);
    const auto e = static_cast<std::size_t>(n - 1);
    return ghost_literal(v[e], v[e - 1], hi.c[k - n], rise_literal(hi.c[k - n], hi.c0), k - n + 1);
  };
}

// Ceilings that cap some ghosts and leave others linear: for a column j,
// the claimable values sit a little below or above the edge value, rising
// or falling, straight or bent.
Ceil ceiling_for(double edge, std::size_t j) {
  const double du[] = {-0.4, 0.0, 0.3, kInf};
  const double ds[] = {0.2, -0.15, 0.0, 0.05};
  Ceil c;
  if (du[j % 4] == kInf) return c;
  const double c0 = edge + du[j % 4], s = ds[(j / 4) % 4], bend = (j / 16) % 2 ? -0.1 : 0.0;
  c.c0 = c0;
  for (int k = 0; k < 3; ++k) c.c[k] = c0 + (k + 1) * s + k * bend;
  return c;
}

// The kernel's form of per-position ceilings.
struct Ceilings {
  std::vector<double> c[2][3], c0[2];  // [end][k - 1][position], [end][position]
  std::vector<Ceil> lo, hi;
  EdgeRise rise() const {
    auto side = [&](int e) { return EdgeCeiling{{c[e][0].data(), c[e][1].data(), c[e][2].data()}, c0[e].data()}; };
    return EdgeRise{side(0), side(1)};
  }
  void add(Ceil l, Ceil h) {
    for (int k = 0; k < 3; ++k) {
      c[0][k].push_back(l.c[k]);
      c[1][k].push_back(h.c[k]);
    }
    c0[0].push_back(l.c0);
    c0[1].push_back(h.c0);
    lo.push_back(l);
    hi.push_back(h);
  }
};

void line_derivative(int scheme, const std::vector<double>& v, double dx, AxisBoundary b, std::vector<double>& L,
                     std::vector<double>& R, EdgeRise rise = {}) {
  const std::size_t n = v.size();
  std::vector<double> line(n + 6);
  fill_ghosted_line(v.data(), n, 1, b, line.data(), rise);
  StencilRows rows{};
  for (int r = 0; r < 7; ++r) rows.row[r] = line.data() + r;
  L.assign(n, 0.0);
  R.assign(n, 0.0);
  kKernels[scheme](rows, n, 1.0 / dx, L.data(), R.data());
}

class Twin : public ::testing::TestWithParam<int> {};

TEST_P(Twin, LineMatchesLiteralTranscription) {
  const int scheme = GetParam();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (AxisBoundary b : {AxisBoundary::extrapolate, AxisBoundary::periodic}) {
    // rough data (exercises every stencil choice), smooth data, flat data
    // (WENO weights from the epsilon floor alone: must give 0, not NaN)
    for (int kind = 0; kind < 3 * 33; ++kind) {
      const std::size_t n = 37;
      const double dx = 0.13;
      std::vector<double> v(n);
      for (std::size_t i = 0; i < n; ++i)
        v[i] = kind % 3 == 0   ? U(rng)
               : kind % 3 == 1 ? std::sin(0.3 * static_cast<double>(i)) + 0.01 * static_cast<double>(i * i)
                               : 2.5;
      // kind / 3 == 0: no ceiling; else ceilings of every sort at both ends
      Ceilings c;
      const std::size_t cj = static_cast<std::size_t>(kind / 3);
      if (cj > 0) c.add(ceiling_for(v[0], cj - 1), ceiling_for(v[n - 1], cj + 2));
      std::vector<double> L, R;
      line_derivative(scheme, v, dx, b, L, R, cj > 0 ? c.rise() : EdgeRise{});
      const Line phi = cj > 0 ? extend(v, b, c.lo[0], c.hi[0]) : extend(v, b);
      for (std::size_t i = 0; i < n; ++i) {
        const double l = derivative_literal(scheme, phi, static_cast<long>(i), dx, true);
        const double r = derivative_literal(scheme, phi, static_cast<long>(i), dx, false);
        EXPECT_NEAR(L[i], l, 1e-11 * (1 + std::fabs(l))) << kNames[scheme] << " left at " << i << " kind " << kind;
        EXPECT_NEAR(R[i], r, 1e-11 * (1 + std::fabs(r))) << kNames[scheme] << " right at " << i << " kind " << kind;
      }
    }
  }
}

// Along axis 0 of a 2-D array: rows gathered by stencil_rows_along (ghost rows
// extrapolated or wrapped) must give the same as the line kernel per column.
TEST_P(Twin, OuterAxisMatchesLiteralTranscription) {
  const int scheme = GetParam();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const std::size_t n0 = 9, n1 = 13;
  const double dx = 0.25;
  std::vector<double> a(n0 * n1);
  for (double& x : a) x = U(rng);
  for (AxisBoundary b : {AxisBoundary::extrapolate, AxisBoundary::periodic}) {
    std::vector<double> scratch(6 * n1), L(n1), R(n1);
    Ceilings c;
    for (std::size_t j = 0; j < n1; ++j) c.add(ceiling_for(a[j], j), ceiling_for(a[(n0 - 1) * n1 + j], j + 5));
    for (std::size_t i = 0; i < n0; ++i) {
      const StencilRows rows = stencil_rows_along(a.data() + i * n1, i, n0, n1, n1, b, scratch.data(), c.rise());
      kKernels[scheme](rows, n1, 1.0 / dx, L.data(), R.data());
      for (std::size_t j = 0; j < n1; ++j) {
        std::vector<double> col(n0);
        for (std::size_t k = 0; k < n0; ++k) col[k] = a[k * n1 + j];
        const Line phi = extend(col, b, c.lo[j], c.hi[j]);
        const double l = derivative_literal(scheme, phi, static_cast<long>(i), dx, true);
        const double r = derivative_literal(scheme, phi, static_cast<long>(i), dx, false);
        EXPECT_NEAR(L[j], l, 1e-11 * (1 + std::fabs(l))) << kNames[scheme] << " (" << i << "," << j << ")";
        EXPECT_NEAR(R[j], r, 1e-11 * (1 + std::fabs(r))) << kNames[scheme] << " (" << i << "," << j << ")";
      }
    }
  }
}

// The strided WENO5 (shared smoothness indicators, used on padded copies)
// against the literal twin: on a ghosted line (stride 1) and along axis 0 of
// a padded 2-D block (stride = row length).
TEST(Weno5Strided, MatchesLiteralTranscription) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double dx = 0.07;
  for (AxisBoundary b : {AxisBoundary::extrapolate, AxisBoundary::periodic})
    for (int kind = 0; kind < 3; ++kind) {
      const std::size_t n0 = 11, n1 = 6;
      std::vector<double> a(n0 * n1);
      for (std::size_t i = 0; i < a.size(); ++i)
        a[i] = kind == 0 ? U(rng) : kind == 1 ? std::cos(0.2 * static_cast<double>(i)) : -1.0;
      // padded copy along axis 0 of two stacked blocks (outer = 2): chunks of
      // n0 rows of n1 values, 3 ghost rows each side; compact outputs
      std::vector<double> two(a);
      for (std::size_t i = 0; i < a.size(); ++i) two.push_back(0.5 * a[a.size() - 1 - i] - 0.1);
      const std::size_t chunk = n0 * n1, pchunk = (n0 + 6) * n1;
      std::vector<double> pad(2 * pchunk), work(3 * (pchunk + chunk + n1)), L(2 * chunk), R(2 * chunk);
      Ceilings c;  // chunk o, position j at o n1 + j
      for (std::size_t o = 0; o < 2; ++o)
        for (std::size_t j = 0; j < n1; ++j)
          c.add(ceiling_for(two[o * chunk + j], o * n1 + j), ceiling_for(two[o * chunk + (n0 - 1) * n1 + j], j + 3));
      fill_padded_axis(two.data(), 2, n0, n1, b, pad.data(), c.rise());
      weno5_strided(pad.data() + 3 * n1, 2, chunk, pchunk, n1, 1.0 / dx, L.data(), R.data(), work.data());
      for (std::size_t o = 0; o < 2; ++o)
        for (std::size_t i = 0; i < n0; ++i)
          for (std::size_t j = 0; j < n1; ++j) {
            std::vector<double> col(n0);
            for (std::size_t k = 0; k < n0; ++k) col[k] = two[o * chunk + k * n1 + j];
            const std::size_t cj = o * n1 + j;
            const Line phi = extend(col, b, c.lo[cj], c.hi[cj]);
            const double l = derivative_literal(3, phi, static_cast<long>(i), dx, true);
            const double r = derivative_literal(3, phi, static_cast<long>(i), dx, false);
            const std::size_t at = o * chunk + i * n1 + j;
            EXPECT_NEAR(L[at], l, 1e-11 * (1 + std::fabs(l))) << o << ":" << i << "," << j << " kind " << kind;
            EXPECT_NEAR(R[at], r, 1e-11 * (1 + std::fabs(r))) << o << ":" << i << "," << j << " kind " << kind;
          }
      // and as a line (stride 1), against weno5_row on the same data
      std::vector<double> line(n0 + 6), L1(n0), R1(n0), L2(n0), R2(n0), w(3 * (n0 + 1));
      fill_ghosted_line(a.data(), n0, n1, b, line.data());
      weno5_strided(line.data() + 3, 1, n0, n0 + 6, 1, 1.0 / dx, L1.data(), R1.data(), w.data());
      StencilRows rows{};
      for (int r = 0; r < 7; ++r) rows.row[r] = line.data() + r;
      weno5_row(rows, n0, 1.0 / dx, L2.data(), R2.data());
      for (std::size_t i = 0; i < n0; ++i) {
        EXPECT_NEAR(L1[i], L2[i], 1e-12 * (1 + std::fabs(L2[i])));
        EXPECT_NEAR(R1[i], R2[i], 1e-12 * (1 + std::fabs(R2[i])));
      }
    }
}

// The split WENO5 (left weights per row, kept for the next row) along axis 0
// of a 2-D array, walking the rows in order as the solver does, against the
// literal twin.
TEST(Weno5Rolling, MatchesLiteralTranscription) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const std::size_t n0 = 10, n1 = 7;
  const double dx = 0.3;
  std::vector<double> a(n0 * n1);
  for (double& x : a) x = U(rng);
  for (AxisBoundary b : {AxisBoundary::extrapolate, AxisBoundary::periodic}) {
    std::vector<double> scratch(6 * n1), L(n1), R(n1);
    std::vector<double> cur(3 * n1), next(3 * n1);
    Ceilings c;
    for (std::size_t j = 0; j < n1; ++j) c.add(ceiling_for(a[j], j + 1), ceiling_for(a[(n0 - 1) * n1 + j], j + 2));
    for (std::size_t i = 0; i < n0; ++i) {
      const StencilRows rows = stencil_rows_along(a.data() + i * n1, i, n0, n1, n1, b, scratch.data(), c.rise());
      if (i == 0) weno5_left_betas(rows, 0, n1, 1.0 / dx, cur.data(), cur.data() + n1, cur.data() + 2 * n1);
      weno5_left_betas(rows, 1, n1, 1.0 / dx, next.data(), next.data() + n1, next.data() + 2 * n1);
      const double* bc[3] = {cur.data(), cur.data() + n1, cur.data() + 2 * n1};
      const double* bn[3] = {next.data(), next.data() + n1, next.data() + 2 * n1};
      weno5_from_betas(rows, n1, 1.0 / dx, bc, bn, L.data(), R.data());
      for (std::size_t j = 0; j < n1; ++j) {
        std::vector<double> col(n0);
        for (std::size_t k = 0; k < n0; ++k) col[k] = a[k * n1 + j];
        const Line phi = extend(col, b, c.lo[j], c.hi[j]);
        const double l = derivative_literal(3, phi, static_cast<long>(i), dx, true);
        const double r = derivative_literal(3, phi, static_cast<long>(i), dx, false);
        EXPECT_NEAR(L[j], l, 1e-11 * (1 + std::fabs(l))) << "(" << i << "," << j << ")";
        EXPECT_NEAR(R[j], r, 1e-11 * (1 + std::fabs(r))) << "(" << i << "," << j << ")";
      }
      std::swap(cur, next);
    }
  }
}

// Observed order of accuracy: L-infinity error of D- and D+ for
// f = sin(x) + cos(2x)/2 (periodic on [0, 2 pi)) under halving of dx.
TEST_P(Twin, ObservedOrder) {
  const int scheme = GetParam();
  const double bars[] = {0.9, 1.8, 2.8, 4.5};
  const std::size_t sizes[] = {32, 64, 128, 256};
  double err[4];
  for (int s = 0; s < 4; ++s) {
    const std::size_t n = sizes[s];
    const double dx = 2 * std::numbers::pi / static_cast<double>(n);
    std::vector<double> v(n), exact(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = dx * static_cast<double>(i);
      v[i] = std::sin(x) + 0.5 * std::cos(2 * x);
      exact[i] = std::cos(x) - std::sin(2 * x);
    }
    std::vector<double> L, R;
    line_derivative(scheme, v, dx, AxisBoundary::periodic, L, R);
    double e = 0;
    for (std::size_t i = 0; i < n; ++i) e = std::max({e, std::fabs(L[i] - exact[i]), std::fabs(R[i] - exact[i])});
    err[s] = e;
  }
  for (int s = 1; s < 4; ++s) {
    const double order = std::log2(err[s - 1] / err[s]);
    std::printf("[ order ] %-7s n=%4zu err=%.3e order=%.2f\n", kNames[scheme], sizes[s], err[s], order);
  }
  const double last = std::log2(err[2] / err[3]);
  EXPECT_GE(last, bars[scheme]) << kNames[scheme];
}

INSTANTIATE_TEST_SUITE_P(Schemes, Twin, ::testing::Values(0, 1, 2, 3),
                         [](const ::testing::TestParamInfo<int>& i) { return std::string(kNames[i.param]); });

}  // namespace

namespace {

// weno5_strided along the unit-stride axis with short chunks, given run
// buffers (one run over the whole buffer, then compaction), against one
// call per chunk: bitwise the same, in both precisions.
template <class T>
void short_chunks_match_per_chunk(std::size_t chunk) {
  const std::size_t outer = 9, pchunk = chunk + 6, n = (outer - 1) * pchunk + chunk;
  ASSERT_LT(chunk, kWenoShortChunk);
  std::vector<T> pad(outer * pchunk);
  for (std::size_t i = 0; i < pad.size(); ++i)
    pad[i] = static_cast<T>(std::sin(0.37 * static_cast<double>(i)) + 0.01 * static_cast<double>(i % 5));
  std::vector<T> L(outer * chunk), R(outer * chunk), work(3 * (n + 1)), runl(n), runr(n);
  weno5_strided<T>(pad.data() + 3, outer, chunk, pchunk, 1, T(20), L.data(), R.data(), work.data(), runl.data(),
                   runr.data());
  for (std::size_t o = 0; o < outer; ++o) {
    std::vector<T> l1(chunk), r1(chunk), w1(3 * (chunk + 1));
    weno5_strided<T>(pad.data() + o * pchunk + 3, 1, chunk, pchunk, 1, T(20), l1.data(), r1.data(), w1.data());
    for (std::size_t j = 0; j < chunk; ++j) {
      ASSERT_EQ(L[o * chunk + j], l1[j]) << "chunk " << chunk << ", " << o << ":" << j;
      ASSERT_EQ(R[o * chunk + j], r1[j]) << "chunk " << chunk << ", " << o << ":" << j;
    }
  }
}

}  // namespace

TEST(Weno5Strided, ShortChunksAlongTheLastAxisMatchOneCallPerChunk) {
  // chunks shorter than, as long as and between whole vectors of either precision
  for (std::size_t chunk : {3, 7, 8, 9, 16, 21, 31}) {
    short_chunks_match_per_chunk<double>(chunk);
    short_chunks_match_per_chunk<float>(chunk);
  }
}

namespace {

// weno5_strided's central form (Central = true: the costate (D- + D+) / 2
// into `left`, the jump D+ - D- into `right`, the form the solver's block
// loop reads) against the plain form followed by sides_to_central: bitwise,
// on long chunks and on short chunks along the unit-stride axis (formed in
// their compaction), in both precisions.
template <class T>
void central_strided_matches_plain(std::size_t outer, std::size_t chunk, std::size_t stride, bool runs) {
  const std::size_t pchunk = chunk + 6 * stride, n = (outer - 1) * pchunk + chunk;
  std::vector<T> pad(outer * pchunk);
  for (std::size_t i = 0; i < pad.size(); ++i) {
    const double x = 0.21 * static_cast<double>(i);
    pad[i] = static_cast<T>(i % 13 == 0 ? 1.5 : std::sin(x) + 0.4 * std::fabs(std::cos(0.3 * x)));  // kinks, spikes
  }
  std::vector<T> L(outer * chunk), R(outer * chunk), P(outer * chunk), J(outer * chunk), w(3 * (n + stride)),
      runl(n), runr(n);
  T* rl = runs ? runl.data() : nullptr;
  T* rr = runs ? runr.data() : nullptr;
  const T* c = pad.data() + 3 * stride;
  weno5_strided<T, false>(c, outer, chunk, pchunk, stride, T(9.5), L.data(), R.data(), w.data(), rl, rr);
  weno5_strided<T, true>(c, outer, chunk, pchunk, stride, T(9.5), P.data(), J.data(), w.data(), rl, rr);
  std::vector<T> p(L.size());
  sides_to_central(p.data(), L.data(), R.data(), L.size());
  for (std::size_t j = 0; j < L.size(); ++j) {
    ASSERT_EQ(P[j], p[j]) << "costate at " << j << " (chunk " << chunk << ", stride " << stride << ")";
    ASSERT_EQ(J[j], R[j]) << "jump at " << j << " (chunk " << chunk << ", stride " << stride << ")";
  }
}

}  // namespace

TEST(Weno5Strided, CentralFormIsThePlainFormThroughSidesToCentral) {
  for (bool runs : {false, true}) {
    central_strided_matches_plain<double>(9, 21, 1, runs);  // short chunks (a run when given buffers)
    central_strided_matches_plain<float>(9, 21, 1, runs);
    central_strided_matches_plain<double>(1, 41 * 21, 21, runs);  // one long chunk at stride 21
    central_strided_matches_plain<float>(3, 50, 1, runs);         // chunks too long for a run
  }
}

// sides_to_central against its definition (right becomes the jump, in place).
TEST(SidesToCentral, MeanAndJump) {
  std::vector<double> l = {1.0, -2.0, 0.5, 3.0}, r = {3.0, -2.0, -0.5, 1e300}, p(4);
  sides_to_central(p.data(), l.data(), r.data(), 4);
  EXPECT_EQ(p, (std::vector<double>{2.0, -2.0, 0.0, 0.5 * 1e300}));
  EXPECT_EQ(r, (std::vector<double>{2.0, 0.0, -1.0, 1e300}));
}

// The global Lax-Friedrichs terms of several axes in one pass against one
// pass per axis, in order (the form before it was fused): bitwise.
TEST(LaxFriedrichs, GlobalTermsOfAllAxesInOnePassMatchOnePassPerAxis) {
  for (int axes = 0; axes <= 6; ++axes) {
    const std::size_t n = 37;
    std::vector<std::vector<double>> jump(6, std::vector<double>(n));
    for (int k = 0; k < 6; ++k)
      for (std::size_t j = 0; j < n; ++j) jump[k][j] = std::sin(1.7 * k + 0.31 * static_cast<double>(j)) * (k + 1);
    const double a[6] = {0.5, 1.25, 0.1, 3.0, 0.7, 2.2};
    const double* jp[6];
    for (int k = 0; k < 6; ++k) jp[k] = jump[k].data();
    std::vector<double> fused(n), split(n);
    for (std::size_t j = 0; j < n; ++j) fused[j] = split[j] = std::cos(0.9 * static_cast<double>(j));
    lax_friedrichs_add_global(fused.data(), a, jp, axes, n);
    for (int k = 0; k < axes; ++k)
      for (std::size_t j = 0; j < n; ++j) split[j] += a[k] * jump[k][j];
    for (std::size_t j = 0; j < n; ++j) ASSERT_EQ(fused[j], split[j]) << axes << " axes, node " << j;
  }
}
