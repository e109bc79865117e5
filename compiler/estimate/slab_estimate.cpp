// slab_estimate: the error estimate by slabs of axis 0 (see slab_estimate.hpp).
#include "compiler/estimate/slab_estimate.hpp"

#include "compiler/estimate/coarse_grid.hpp"
#include "runtime/interpolate.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <exception>
#include <mutex>

namespace hjc::estimate {

namespace {

std::vector<double> whole(std::span<const rt::Axis> fine_axes, std::span<const double> fine,
                          std::span<const rt::Axis> coarse_axes, std::span<const double> coarse,
                          std::span<const double> coarser_difference, rt::Precision precision) {
  const auto carried = prolong(coarse_axes, coarse, fine_axes);
  if (coarser_difference.empty()) return estimate_error(fine_axes, fine, carried, {}, precision);
  return estimate_error(fine_axes, fine, carried, prolong(coarse_axes, coarser_difference, fine_axes), precision);
}

}  // namespace

std::vector<double> estimate_error_on_slabs(rt::ThreadPool* pool, std::span<const rt::Axis> fine_axes,
                                            std::span<const double> fine, std::span<const rt::Axis> coarse_axes,
                                            std::span<const double> coarse,
                                            std::span<const double> coarser_difference, rt::Precision precision,
                                            std::size_t halo) {
  const std::size_t parts = pool ? pool->size() : 1;
  const std::size_t n0 = fine_axes.empty() ? 0 : fine_axes[0].nodes;
  const bool periodic = !fine_axes.empty() && fine_axes[0].periodic;
  // each slab at least 2 halos and a layer long: a window then holds no layer twice on a periodic axis
  if (parts < 2 || n0 < parts * (2 * kSlabHalo + 1) || fine.size() != rt::node_count(fine_axes))
    return whole(fine_axes, fine, coarse_axes, coarse, coarser_difference, precision);

  Window base;
  base.total = n0;
  base.periodic = periodic;
  for (double v : fine) base.vmax = std::max(base.vmax, std::abs(v));  // as estimate_error takes it: NaN ignored
  const std::size_t layer = fine.size() / n0;
  const auto slabs = rt::make_slabs(n0, parts, 0);
  std::vector<double> out(fine.size());
  std::exception_ptr failure;
  std::mutex mu;
  pool->run(slabs.size(), [&](std::size_t task, std::size_t) {
    try {
      const rt::Slab& s = slabs[task];
      // the window's layers of the whole axis: the slab and `halo` on each side, wrapped or cut at the ends
      std::vector<std::size_t> layers;
      const auto lo = static_cast<std::ptrdiff_t>(s.begin) - static_cast<std::ptrdiff_t>(halo);
      const auto hi = static_cast<std::ptrdiff_t>(s.end + halo);
      const auto n = static_cast<std::ptrdiff_t>(n0);
      for (std::ptrdiff_t j = lo; j < hi; ++j) {
        if (periodic)
          layers.push_back(static_cast<std::size_t>(((j % n) + n) % n));
        else if (j >= 0 && j < n)
          layers.push_back(static_cast<std::size_t>(j));
      }
      const std::size_t first = periodic ? 0 : static_cast<std::size_t>(std::max<std::ptrdiff_t>(lo, 0));
      const std::size_t keep_from = periodic ? halo : s.begin - first;  // the slab's first layer in the window

      std::vector<rt::Axis> axes(fine_axes.begin(), fine_axes.end());
      axes[0].nodes = layers.size();
      axes[0].periodic = false;
      std::vector<double> v;
      v.reserve(layers.size() * layer);
      for (std::size_t k : layers) v.insert(v.end(), fine.begin() + k * layer, fine.begin() + (k + 1) * layer);
      const auto carried = prolong_layers(coarse_axes, coarse, fine_axes, layers);
      const auto d2 = coarser_difference.empty()
                          ? std::vector<double>{}
                          : prolong_layers(coarse_axes, coarser_difference, fine_axes, layers);
      Window w = base;
      w.offset = first;
      const auto e = estimate_error(axes, v, carried, d2, precision, &w);
      std::copy_n(e.data() + keep_from * layer, (s.end - s.begin) * layer, out.data() + s.begin * layer);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!failure) failure = std::current_exception();
    }
  });
  if (failure) std::rethrow_exception(failure);
  return out;
}

}  // namespace hjc::estimate
