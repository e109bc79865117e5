// Grid index/physical space, ghost filling (padded copies vs the literal
// extension rule), slabs and the thread pool, a thread's block scratch.

#include "literal.hpp"
#include "runtime/aligned.hpp"
#include "runtime/blocks.hpp"
#include "runtime/boundary.hpp"
#include "runtime/grid.hpp"
#include "runtime/parallel.hpp"

#include <algorithm>
#include <array>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <unistd.h>

using namespace hjc::rt;
using hjc::test::ghost_literal;
using hjc::test::rise_literal;

// kInf: runtime/problem.hpp (through blocks.hpp)

TEST(Grid, SpacingCoordinatesAndIndices) {
  const Grid g({Axis{"x", -1, 1, 5, false}, Axis{"y", 0, 3, 4, false}, Axis{"th", 0, 2 * std::numbers::pi, 8, true}});
  EXPECT_EQ(g.dims(), 3);
  EXPECT_EQ(g.size(), 5u * 4 * 8);
  EXPECT_DOUBLE_EQ(g.spacing(0), 0.5);
  EXPECT_DOUBLE_EQ(g.spacing(1), 1.0);
  EXPECT_DOUBLE_EQ(g.spacing(2), std::numbers::pi / 4);  // periodic: (hi - lo) / n
  EXPECT_EQ(g.stride(2), 1u);
  EXPECT_EQ(g.stride(1), 8u);
  EXPECT_EQ(g.stride(0), 32u);
  EXPECT_EQ(g.boundary(2), AxisBoundary::periodic);
  EXPECT_EQ(g.boundary(0), AxisBoundary::extrapolate);
  const auto c = g.coords(0);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_DOUBLE_EQ(c.front(), -1.0);
  EXPECT_DOUBLE_EQ(c.back(), 1.0);
  EXPECT_LT(g.coords(2).back(), 2 * std::numbers::pi);  // no duplicate node at hi
  for (std::size_t f = 0; f < g.size(); ++f) EXPECT_EQ(g.flat(g.multi(f)), f);
  const MultiIndex m{2, 3, 5};
  std::vector<double> x(3);
  g.point(g.flat(m), x);
  EXPECT_DOUBLE_EQ(x[0], 0.0);
  EXPECT_DOUBLE_EQ(x[1], 3.0);
  EXPECT_DOUBLE_EQ(x[2], 5 * std::numbers::pi / 4);
}

// Chunks of runs (inner > 1) and of single values (inner = 1, the
// unit-stride axis, whose six ghosts per chunk are made one by one).
class PaddedCopy : public ::testing::TestWithParam<std::array<std::size_t, 2>> {};

TEST_P(PaddedCopy, FollowsTheGhostRule) {
  const std::size_t outer = 2, n = GetParam()[0], inner = GetParam()[1];
  std::vector<double> src(outer * n * inner);
  for (std::size_t i = 0; i < src.size(); ++i) src[i] = static_cast<double>(i * i % 17) - 0.5 * static_cast<double>(i);
  for (AxisBoundary b : {AxisBoundary::extrapolate, AxisBoundary::periodic}) {
    std::vector<double> dst(outer * (n + 6) * inner, -99.0);
    // ceilings (claimable values c_k and c_0) per chunk position and end:
    // some cap, some do not, some bend
    std::vector<double> c[2][3], c0[2];
    for (std::size_t j = 0; j < outer * inner; ++j) {
      const double jj = static_cast<double>(j);
      const double lo0 = j % 3 == 2 ? kInf : src[(j / inner) * n * inner + j % inner] + 0.5 - 0.4 * jj;
      const double hi0 = j % 4 == 3 ? kInf : 1.0 - jj;
      c0[0].push_back(lo0);
      c0[1].push_back(hi0);
      for (int k = 0; k < 3; ++k) {
        const double kk = static_cast<double>(k + 1);
        c[0][k].push_back(lo0 + kk * (0.3 - 0.2 * jj));
        c[1][k].push_back(hi0 + kk * (0.25 * jj - 0.5) - 0.1 * kk * kk);
      }
    }
    auto side = [&](int e) { return EdgeCeiling{{c[e][0].data(), c[e][1].data(), c[e][2].data()}, c0[e].data()}; };
    fill_padded_axis(src.data(), outer, n, inner, b, dst.data(), EdgeRise{side(0), side(1)});
    for (std::size_t o = 0; o < outer; ++o)
      for (std::size_t j = 0; j < inner; ++j) {
        auto v = [&](long k) { return src[o * n * inner + static_cast<std::size_t>(k) * inner + j]; };
        const long N = static_cast<long>(n);
        for (long k = -3; k < N + 3; ++k) {
          double want;
          const std::size_t at = o * inner + j;
          if (k >= 0 && k < N) want = v(k);
          else if (b == AxisBoundary::periodic) want = v((k + N) % N);
          else if (k < 0) want = ghost_literal(v(0), v(1), c[0][-k - 1][at], rise_literal(c[0][-k - 1][at], c0[0][at]), -k);
          else want = ghost_literal(v(N - 1), v(N - 2), c[1][k - N][at], rise_literal(c[1][k - N][at], c0[1][at]), k - N + 1);
          const double got = dst[o * (n + 6) * inner + static_cast<std::size_t>(k + 3) * inner + j];
          EXPECT_DOUBLE_EQ(got, want) << "o=" << o << " j=" << j << " k=" << k;
        }
      }
  }
}

INSTANTIATE_TEST_SUITE_P(Boundary, PaddedCopy,
                         ::testing::Values(std::array<std::size_t, 2>{5, 3}, std::array<std::size_t, 2>{5, 1},
                                           std::array<std::size_t, 2>{8, 1}, std::array<std::size_t, 2>{21, 1},
                                           std::array<std::size_t, 2>{11, 2}));

TEST(Parallel, BalancedSlabsMoveTowardEqualCostAndStayAPartition) {
  const auto slabs = make_slabs(100, 2, 3);  // [0, 50) and [50, 100)
  // slab 1 costs three times slab 0 per layer: equal cost puts the boundary
  // at layer 66.7 (cost 3 per layer above 50); half the way from 50: 58
  auto out = balance_slabs(slabs, {50.0, 150.0});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].begin, 0u);
  EXPECT_EQ(out[0].end, 58u);
  EXPECT_EQ(out[1].begin, 58u);
  EXPECT_EQ(out[1].end, 100u);
  // repeated with the cost each slab would now take, it converges to the equal split
  for (int round = 0; round < 20; ++round) {
    const double c0 = static_cast<double>(std::min<std::size_t>(out[0].end, 50)) +
                      3.0 * static_cast<double>(out[0].end > 50 ? out[0].end - 50 : 0);
    out = balance_slabs(out, {c0, 200.0 - c0});
  }
  EXPECT_NEAR(static_cast<double>(out[0].end), 66.7, 1.0);
  // equal costs, zero costs, one slab: unchanged
  EXPECT_EQ(balance_slabs(slabs, {1.0, 1.0})[0].end, 50u);
  EXPECT_EQ(balance_slabs(slabs, {0.0, 0.0})[0].end, 50u);
  EXPECT_EQ(balance_slabs(make_slabs(10, 1, 3), {5.0})[0].end, 10u);
  // all the cost in one slab of three: every slab keeps a layer, in order
  const auto three = balance_slabs(make_slabs(9, 3, 3), {0.0, 0.0, 1.0});
  for (std::size_t k = 0; k < 3; ++k) EXPECT_LT(three[k].begin, three[k].end);
  EXPECT_EQ(three[0].begin, 0u);
  EXPECT_EQ(three[1].begin, three[0].end);
  EXPECT_EQ(three[2].begin, three[1].end);
  EXPECT_EQ(three[2].end, 9u);
}

TEST(Parallel, SlabsCoverTheLayersAndThePoolRunsEveryTask) {
  for (std::size_t n0 : {1u, 2u, 7u, 100u})
    for (std::size_t parts : {1u, 2u, 3u, 16u}) {
      const auto slabs = make_slabs(n0, parts, 3);
      ASSERT_FALSE(slabs.empty());
      EXPECT_EQ(slabs.front().begin, 0u);
      EXPECT_EQ(slabs.back().end, n0);
      for (std::size_t k = 1; k < slabs.size(); ++k) EXPECT_EQ(slabs[k].begin, slabs[k - 1].end);
      for (const Slab& s : slabs) EXPECT_LT(s.begin, s.end);
    }
  ThreadPool pool(3);
  for (int round = 0; round < 50; ++round) {
    std::vector<std::atomic<int>> hits(17);
    pool.run(hits.size(), [&](std::size_t t, std::size_t w) {
      EXPECT_LT(w, pool.size());
      hits[t]++;
    });
    for (auto& h : hits) EXPECT_EQ(h.load(), 1);
  }
}

// A count past kMaxThreads is refused before any thread starts, with the
// setting's name and the limit; 1 and kMaxThreads are counts.
TEST(Parallel, ThreadCountsPastTheLimitAreRefusedByName) {
  EXPECT_EQ(thread_count_problem(1, "--threads"), "");
  EXPECT_EQ(thread_count_problem(static_cast<long long>(kMaxThreads), "--threads"), "");
  const std::string over = thread_count_problem(static_cast<long long>(kMaxThreads) + 1, "--threads");
  EXPECT_EQ(over.rfind("--threads: 1025 is more than the 1024 threads hjc starts (this machine has ", 0), 0u) << over;
  EXPECT_EQ(thread_count_problem(0, "threads"), "threads: 0 is not a thread count (1 or more)");
  EXPECT_EQ(thread_count_problem(-4, ""), "-4 is not a thread count (1 or more)");
  try {
    ThreadPool pool(kMaxThreads + 1);
    FAIL() << "a pool of " << pool.size() << " threads started";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1025 is more than the 1024"), std::string::npos) << e.what();
  }
}

// A machine that refuses a thread (here: too little address space for the
// stacks) gets an exception naming the thread, after the pool joined the
// ones it started, instead of std::terminate. Run in a child process, whose
// limit does not reach the test's own threads: its exit code says what
// happened (0: the exception, with its words).
[[noreturn]] void start_a_pool_within_32_more_mib() {
  // the address space in use now, and 32 MiB more: 1000 stacks of any usual size (128 KiB to 8 MiB) do not fit
  std::size_t pages = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%zu", &pages) != 1) pages = 0;
    std::fclose(f);
  }
  if (pages == 0) std::_Exit(6);
  rlimit small{};
  small.rlim_cur = small.rlim_max = pages * static_cast<std::size_t>(sysconf(_SC_PAGESIZE)) + (std::size_t{32} << 20);
  if (setrlimit(RLIMIT_AS, &small) != 0) std::_Exit(3);
  try {
    ThreadPool pool(1000);
    std::_Exit(4);  // it started them all: the limit did not bite
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    std::_Exit(what.starts_with("could not start thread ") && what.find(" of 1000 (") != std::string::npos ? 0 : 5);
  }
}

TEST(Parallel, APoolTheMachineRefusesThrowsAndJoinsTheThreadsItStarted) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer reserves more address space than the limit leaves";
#else
  EXPECT_EXIT(start_a_pool_within_32_more_mib(), ::testing::ExitedWithCode(0), "");
#endif
}

// A thread's block scratch: every array on a 64-byte boundary (the kernels'
// full-width loads and stores then never straddle cache lines), the arrays
// disjoint and inside the allocation, for row lengths that are and are not
// a multiple of a vector, in both precisions; likewise the double scratch
// of a float solver.
template <class T>
void scratch_is_aligned_and_disjoint(const Grid& g) {
  const BlockPlan plan(g);
  const int d = g.dims();
  const BlockScratchT<T> sc(d, plan);
  std::vector<std::pair<const T*, std::size_t>> arrays;
  for (int k = 0; k < d; ++k)
    for (const T* a : {sc.left[k], sc.right[k], sc.p[k]}) arrays.emplace_back(a, plan.len);
  for (const T* a : {sc.hhat, sc.alpha, sc.ham.s, sc.ham.dot, sc.ham.nn, sc.ham.sp, sc.ham.sm})
    arrays.emplace_back(a, plan.len);
  arrays.emplace_back(sc.ghosts, 6 * plan.len);
  arrays.emplace_back(sc.m_ghosts, 6 * plan.len);
  for (const T* a : {sc.pad_in, sc.pad_left, sc.pad_right}) arrays.emplace_back(a, plan.pad);
  arrays.emplace_back(sc.weno, 3 * plan.pad);
  for (int c = 0; c < 3; ++c) {
    arrays.emplace_back(sc.beta_cur[c], plan.len);
    arrays.emplace_back(sc.beta_next[c], plan.len);
  }
  const T* lo = sc.mem.data();
  const T* hi = sc.mem.data() + sc.mem.size();
  std::sort(arrays.begin(), arrays.end());
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    const auto [a, n] = arrays[i];
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a) % 64, 0u) << "array " << i;
    EXPECT_GE(a, lo);
    EXPECT_LE(a + n, hi) << "array " << i;
    if (i + 1 < arrays.size()) {
      EXPECT_LE(a + n, arrays[i + 1].first) << "arrays " << i << " and " << i + 1 << " overlap";
    }
  }
  const WideScratch wide(plan);
  for (const double* a : {wide.sum, wide.alpha, wide.values, wide.ham.s, wide.ham.dot, wide.ham.nn, wide.ham.sp,
                          wide.ham.sm}) {
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a) % 64, 0u);
    EXPECT_LE(a + plan.len, wide.mem.data() + wide.mem.size());
  }
}

TEST(Blocks, ScratchArraysStartOnCacheLinesAndDoNotOverlap) {
  const Grid drone({Axis{"x", -10, 10, 201, false}, Axis{"y", -10, 10, 201, false}});
  const Grid air3d({Axis{"x", -6, 20, 51, false}, Axis{"y", -10, 10, 40, false}, Axis{"p", 0, 6.28, 50, true}});
  const Grid robots({Axis{"a", 0, 20, 41, false}, Axis{"b", 0, 4, 21, false}, Axis{"c", 0, 20, 41, false},
                     Axis{"e", 0, 4, 21, false}});
  for (const Grid* g : {&drone, &air3d, &robots}) {
    scratch_is_aligned_and_disjoint<double>(*g);
    scratch_is_aligned_and_disjoint<float>(*g);
  }
}

// The solver's value arrays (aligned.hpp): data() on a 64-byte boundary
// whatever the length and the type, also after a resize and a swap.
TEST(Blocks, ValueArraysStartOnACacheLine) {
  for (std::size_t n : {1, 7, 201, 2000, 100001}) {
    AlignedVector<double> d(n, 1.0);
    AlignedVector<float> f(n, 1.0f);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(d.data()) % 64, 0u) << n;
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(f.data()) % 64, 0u) << n;
    d.resize(3 * n + 5);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(d.data()) % 64, 0u) << n;
    AlignedVector<double> e(n + 3, 2.0);
    d.swap(e);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(d.data()) % 64, 0u) << n;
    EXPECT_EQ(d.size(), n + 3);
    EXPECT_EQ(e.size(), 3 * n + 5);
  }
}

// From 2 MiB on, a value array is mapped on its own on a 2 MiB boundary (so
// that its whole 2 MiB can be huge pages): it holds what it is given, grows
// and shrinks across the threshold, and a request the machine cannot meet
// is std::bad_alloc, not a crash.
TEST(Blocks, LargeValueArraysStartOnAHugePageBoundary) {
  const std::size_t big = kHugePage / sizeof(double);
  for (std::size_t n : {big - 1, big, big + 1, 3 * big + 77}) {
    AlignedVector<double> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = static_cast<double>(i) * 0.5;
    if (n * sizeof(double) >= kHugePage) {
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(d.data()) % kHugePage, 0u) << n;
    }
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(d.data()) % 64, 0u) << n;
    d.resize(n + big);  // reallocates: the values move over
    for (std::size_t i = 0; i < n; i += 4099) ASSERT_EQ(d[i], static_cast<double>(i) * 0.5) << n;
    EXPECT_EQ(d[n - 1], static_cast<double>(n - 1) * 0.5);
    d.resize(7);
    d.shrink_to_fit();  // back under the threshold: from operator new again
    EXPECT_EQ(d[6], 3.0);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(d.data()) % 64, 0u);
  }
  AlignedVector<float> f(2 * kHugePage / sizeof(float), 1.5f);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(f.data()) % kHugePage, 0u);
  EXPECT_EQ(f.back(), 1.5f);
  EXPECT_THROW(allocate_value_storage(std::size_t{1} << 62), std::bad_alloc);
  EXPECT_THROW(allocate_value_storage(static_cast<std::size_t>(-1) - 100), std::bad_alloc);
}

// prepare_for_writing is advice: on memory already written it changes no
// value, and any range (unaligned ends, shorter than a page, empty) is fine.
TEST(Blocks, PreparingMemoryForWritingKeepsItsValues) {
  for (std::size_t n : {std::size_t{0}, std::size_t{3}, std::size_t{1000}, std::size_t{700001}}) {
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = 1.0 / static_cast<double>(i + 1);
    prepare_for_writing(v.data(), n * sizeof(double));
    if (n > 10) prepare_for_writing(v.data() + 3, (n - 10) * sizeof(double));
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(v[i], 1.0 / static_cast<double>(i + 1)) << n << " " << i;
    std::vector<double> fresh;
    fresh.reserve(n);
    prepare_for_writing(fresh.data(), n * sizeof(double));
    fresh.assign(v.begin(), v.end());
    EXPECT_EQ(fresh, v);
  }
}
