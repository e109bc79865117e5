// The error estimate of one snapshot (compiler/estimate/slab_estimate.hpp) on
// Air3D's grid, 51 x 40 x 50 with psi periodic, against its coarser grids:
// the work `hjc compile --error-estimate` does for each of the 41 value
// arrays it writes, on 1 and 2 threads. Counter: ns/node, wall time over
// the fine grid's nodes.
//
// Alone, each iteration's arrays are fresh memory: the heap is trimmed
// between iterations, and most of the time goes to faulting pages in
// (2026-12-24, 2-core AMD EPYC: 11.2 ms on 1 thread, 9.1 on 2). In a
// compile the heap stays large and the same work took 2.2 and 1.6 ms per
// snapshot (timers around it, 40 snapshots); kept buffers brought the
// benchmark to 1.6 and 1.0 ms but the compile not below 1.6, so they were
// not kept (docs/accuracy.md, "What it costs").
// Run: build/bench/hjc-bench --benchmark_filter=error_estimate

#include "compiler/estimate/coarse_grid.hpp"
#include "compiler/estimate/slab_estimate.hpp"
#include "runtime/interpolate.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>

namespace {

using hjc::rt::Axis;

// An Air3D-like value on `axes`: a cone with a kink, rising toward the edges,
// shifted by `bias` (the coarser grids' error, of first order).
std::vector<double> value_on(const std::vector<Axis>& axes, double bias) {
  std::vector<double> v(hjc::rt::node_count(axes));
  const hjc::rt::Grid g(axes);
  std::vector<double> x(3);
  for (std::size_t i = 0; i < v.size(); ++i) {
    g.point(i, x);
    v[i] = std::min(std::hypot(x[0], x[1]) - 5 + 0.3 * std::cos(x[2]), 2 + 0.1 * x[0]) + bias * std::sin(x[0] + x[1]);
  }
  return v;
}

void BM_error_estimate_air3d(benchmark::State& state) {
  const std::vector<Axis> fine{Axis{"x", -6, 20, 51, false}, Axis{"y", -10, 10, 40, false},
                               Axis{"psi", 0, 2 * M_PI, 50, true}};
  const std::vector<Axis> coarse = hjc::estimate::coarse_axes(fine), coarser = hjc::estimate::coarse_axes(coarse);
  const auto vh = value_on(fine, 0.0), v2h = value_on(coarse, 0.02);
  // the coarser grid's difference, carried to the coarse grid's nodes
  const auto v4h = hjc::estimate::prolong(coarser, value_on(coarser, 0.05), coarse);
  std::vector<double> d2(v2h.size());
  for (std::size_t i = 0; i < d2.size(); ++i) d2[i] = std::abs(v2h[i] - v4h[i]);
  hjc::rt::ThreadPool pool(static_cast<std::size_t>(state.range(0)));
  double wall = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto e = hjc::estimate::estimate_error_on_slabs(&pool, fine, vh, coarse, v2h, d2, hjc::rt::Precision::float64);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(e.data());
  }
  state.counters["ns/node"] = benchmark::Counter(1e9 * wall / (static_cast<double>(state.iterations()) * vh.size()));
  state.counters["threads"] = benchmark::Counter(static_cast<double>(state.range(0)));
}

}  // namespace

BENCHMARK(BM_error_estimate_air3d)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
