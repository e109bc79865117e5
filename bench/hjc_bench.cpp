// hjc-bench: fixed GRA stage solves in 2-D, 3-D (Air3D) and 4-D, for 1 and 2
// threads. Counters:
//   node_updates/s  nodes x steps x RK stages / wall seconds (the figure every
//                   performance change is judged by)
//   ms/rk_stage     wall time of one Runge-Kutta stage over the whole grid
//   updates/cpu_s   the same per CPU second of all threads (per-thread
//                   throughput; robust to other jobs on a shared machine)
//   steps           time steps of one solve
// The second argument, where given, is 0 to solve without the local bounds
// (SolverSettings::local_bounds): their cost, measured in the same run. The
// third, where given, is 1 to solve in single precision (float32).
// Run: build/bench/hjc-bench  (--benchmark_filter=air3d etc.)

#include "bench/problems.hpp"
#include "runtime/stage_solver.hpp"

#include "runtime/derivatives/eno3.hpp"
#include "runtime/derivatives/upwind1.hpp"
#include "runtime/derivatives/weno5.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <ctime>

using namespace hjc::bench;

namespace {

void run(benchmark::State& state, const BenchProblem& p, Scheme scheme) {
  SolverSettings set;
  set.threads = static_cast<int>(state.range(0));
  set.scheme = scheme;
  if (state.range(1) == 0) set.local_bounds = false;
  if (state.range(2) == 1) set.precision = Precision::float32;
  double updates = 0, stages = 0, wall = 0;
  std::size_t steps = 0;
  const std::clock_t cpu0 = std::clock();
  for (auto _ : state) {
    const GroupResult r = solve_stage(p.grid, p.stage, set);
    benchmark::DoNotOptimize(r.stages[0].value_t0.data());
    updates += static_cast<double>(p.grid.size()) * static_cast<double>(r.steps * r.rk_stages);
    stages += static_cast<double>(r.steps * r.rk_stages);
    wall += r.wall_seconds;
    steps = r.steps;
  }
  const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;  // all threads of the process
  state.counters["node_updates/s"] = benchmark::Counter(updates / wall);
  // per CPU-second of all threads: what one thread does when it has a core
  // to itself (robust to other load on a shared machine)
  state.counters["updates/cpu_s"] = benchmark::Counter(updates / cpu);
  state.counters["ms/rk_stage"] = benchmark::Counter(1e3 * wall / stages);
  state.counters["steps"] = benchmark::Counter(static_cast<double>(steps));
  state.counters["nodes"] = benchmark::Counter(static_cast<double>(p.grid.size()));
  state.counters["threads"] = benchmark::Counter(static_cast<double>(set.threads));
  state.counters["local"] = benchmark::Counter(set.local_bounds ? 1.0 : 0.0);
  state.counters["single"] = benchmark::Counter(set.precision == Precision::float32 ? 1.0 : 0.0);
}

void BM_drone2d_weno5(benchmark::State& s) {
  static const BenchProblem p = drone2d();
  run(s, p, Scheme::weno5);
}
void BM_drone2d_eno3(benchmark::State& s) {
  static const BenchProblem p = drone2d();
  run(s, p, Scheme::eno3);
}
void BM_air3d_weno5(benchmark::State& s) {
  static const BenchProblem p = air3d();
  run(s, p, Scheme::weno5);
}
void BM_robots4d_weno5(benchmark::State& s) {
  static const BenchProblem p = robots4d();
  run(s, p, Scheme::weno5);
}

// One derivative kernel on a row of 201 values (both sides): ns per node.
template <class T>
void kernel(benchmark::State& state, DerivativeRowKernelT<T> k) {
  const std::size_t n = 201;
  std::vector<T> line(n + 6), L(n), R(n);
  for (std::size_t i = 0; i < line.size(); ++i) line[i] = static_cast<T>(std::sin(0.05 * static_cast<double>(i)));
  StencilRowsT<T> rows{};
  for (int r = 0; r < 7; ++r) rows.row[r] = line.data() + r;
  for (auto _ : state) {
    k(rows, n, 10.0, L.data(), R.data());
    benchmark::DoNotOptimize(L.data());
    benchmark::DoNotOptimize(R.data());
    benchmark::ClobberMemory();
  }
  state.counters["nodes/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
void BM_kernel_weno5(benchmark::State& s) { kernel<double>(s, &weno5_row<double>); }
void BM_kernel_weno5_single(benchmark::State& s) { kernel<float>(s, &weno5_row<float>); }
// The strided WENO5 on a padded block: 40 rows of 50 (Air3D's inner axes), stride 50.
void BM_kernel_weno5_strided(benchmark::State& state) {
  const std::size_t stride = 50, n = 40 * stride;
  std::vector<double> buf(n + 6 * stride), L(n), R(n), work(3 * (n + stride));
  for (std::size_t i = 0; i < buf.size(); ++i) buf[i] = std::sin(0.001 * static_cast<double>(i));
  for (auto _ : state) {
    weno5_strided(buf.data() + 3 * stride, 1, n, n + 6 * stride, stride, 10.0, L.data(), R.data(), work.data());
    benchmark::DoNotOptimize(L.data());
    benchmark::ClobberMemory();
  }
  state.counters["nodes/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
// weno5_row on the same block, for comparison.
void BM_kernel_weno5_rows_block(benchmark::State& state) {
  const std::size_t stride = 50, n = 40 * stride;
  std::vector<double> buf(n + 6 * stride), L(n), R(n);
  for (std::size_t i = 0; i < buf.size(); ++i) buf[i] = std::sin(0.001 * static_cast<double>(i));
  StencilRows rows{};
  for (int r = 0; r < 7; ++r) rows.row[r] = buf.data() + static_cast<std::size_t>(r) * stride;
  for (auto _ : state) {
    weno5_row(rows, n, 10.0, L.data(), R.data());
    benchmark::DoNotOptimize(L.data());
    benchmark::ClobberMemory();
  }
  state.counters["nodes/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
void BM_kernel_eno3(benchmark::State& s) { kernel<double>(s, &eno3_row<double>); }
void BM_kernel_upwind1(benchmark::State& s) { kernel<double>(s, &upwind1_row<double>); }

}  // namespace

BENCHMARK(BM_kernel_weno5);
BENCHMARK(BM_kernel_weno5_single);
BENCHMARK(BM_kernel_weno5_strided);
BENCHMARK(BM_kernel_weno5_rows_block);
BENCHMARK(BM_kernel_eno3);
BENCHMARK(BM_kernel_upwind1);

// {threads, local bounds, single precision}
BENCHMARK(BM_drone2d_weno5)
    ->Args({1, 1, 0})->Args({2, 1, 0})->Args({1, 0, 0})->Args({1, 1, 1})->Args({2, 1, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_drone2d_eno3)->Args({1, 1, 0})->Args({2, 1, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_air3d_weno5)
    ->Args({1, 1, 0})->Args({2, 1, 0})->Args({1, 0, 0})->Args({1, 1, 1})->Args({2, 1, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_robots4d_weno5)
    ->Args({1, 1, 0})->Args({2, 1, 0})->Args({1, 0, 0})->Args({1, 1, 1})->Args({2, 1, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

BENCHMARK_MAIN();
