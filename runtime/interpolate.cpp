#include "runtime/interpolate.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hjc::rt {

std::size_t node_count(std::span<const Axis> axes) noexcept {
  std::size_t n = 1;
  for (const auto& a : axes) n *= a.nodes;
  return n;
}

namespace {

/// Axis::spacing, also for a one-node axis (0), without needing the Grid's checks.
double spacing_of(const Axis& a) {
  if (a.periodic) return a.nodes == 0 ? 0.0 : (a.hi - a.lo) / static_cast<double>(a.nodes);
  return a.nodes < 2 ? 0.0 : (a.hi - a.lo) / static_cast<double>(a.nodes - 1);
}

/// Where x falls on one axis: the two neighbouring nodes and the weight of the upper one.
struct Bracket {
  std::size_t lo = 0;
  std::size_t hi = 0;
  double w = 0.0;  // weight of `hi`; 1 - w of `lo`
};

Bracket bracket(const Axis& a, double x) {
  if (!std::isfinite(x))
    throw OutsideGrid(fmt::format("{} = {} is not a finite number", a.name.empty() ? "coordinate" : a.name, x));
  const double h = spacing_of(a);
  if (a.nodes < 2 || h <= 0.0) {
    if (!a.periodic && std::abs(x - a.lo) > 1e-9 * std::max(1.0, std::abs(a.lo)))
      throw OutsideGrid(fmt::format("{} = {} is outside the grid: the axis has the single node {}",
                                    a.name, x, a.lo));
    return {};
  }
  double s = (x - a.lo) / h;
  const double n = static_cast<double>(a.nodes);
  if (a.periodic) {
    s = std::fmod(s, n);
    if (s < 0) s += n;
    auto lo = static_cast<std::size_t>(std::floor(s));
    if (lo >= a.nodes) lo = 0, s = 0;  // s rounded up to n
    return {lo, (lo + 1) % a.nodes, s - static_cast<double>(lo)};
  }
  constexpr double tol = 1e-9;
  if (s < -tol || s > n - 1 + tol)
    throw OutsideGrid(fmt::format("{} = {} is outside the grid: {} ranges over [{}, {}]", a.name, x, a.name,
                                  a.lo, a.hi));
  s = std::clamp(s, 0.0, n - 1);
  auto lo = static_cast<std::size_t>(std::floor(s));
  if (lo > a.nodes - 2) lo = a.nodes - 2;
  return {lo, lo + 1, s - static_cast<double>(lo)};
}

/// Row-major strides.
std::vector<std::size_t> strides_of(std::span<const Axis> axes) {
  std::vector<std::size_t> st(axes.size(), 1);
  for (std::size_t k = axes.size(); k-- > 1;) st[k - 1] = st[k] * axes[k].nodes;
  return st;
}

void check_sizes(std::span<const Axis> axes, std::span<const double> values, std::span<const double> x) {
  if (x.size() != axes.size())
    throw std::invalid_argument(
        fmt::format("a point needs {} coordinates (one per axis), got {}", axes.size(), x.size()));
  if (values.size() != node_count(axes))
    throw std::invalid_argument(
        fmt::format("value array has {} entries, the grid {} nodes", values.size(), node_count(axes)));
}

/// Sum over the 2^d corners of weight * f(flat index of the corner, corner index per axis).
template <class F>
double over_corners(const std::vector<Bracket>& br, const std::vector<std::size_t>& st, F&& f) {
  const std::size_t d = br.size();
  double sum = 0.0;
  std::vector<std::size_t> idx(d);
  for (std::size_t mask = 0; mask < (std::size_t{1} << d); ++mask) {
    double w = 1.0;
    std::size_t flat = 0;
    for (std::size_t k = 0; k < d; ++k) {
      const bool up = (mask >> k) & 1u;
      w *= up ? br[k].w : 1.0 - br[k].w;
      idx[k] = up ? br[k].hi : br[k].lo;
      flat += idx[k] * st[k];
    }
    if (w == 0.0) continue;  // keeps +-inf at an unused corner from making NaN
    sum += w * f(flat, idx);
  }
  return sum;
}

}  // namespace

double interpolate(std::span<const Axis> axes, std::span<const double> values, std::span<const double> x) {
  check_sizes(axes, values, x);
  std::vector<Bracket> br(axes.size());
  for (std::size_t k = 0; k < axes.size(); ++k) br[k] = bracket(axes[k], x[k]);
  const auto st = strides_of(axes);
  return over_corners(br, st, [&](std::size_t flat, const std::vector<std::size_t>&) { return values[flat]; });
}

double cell_max(std::span<const Axis> axes, std::span<const double> values, std::span<const double> x) {
  check_sizes(axes, values, x);
  std::vector<Bracket> br(axes.size());
  for (std::size_t k = 0; k < axes.size(); ++k) br[k] = bracket(axes[k], x[k]);
  const auto st = strides_of(axes);
  double most = -std::numeric_limits<double>::infinity();
  for (std::size_t mask = 0; mask < (std::size_t{1} << axes.size()); ++mask) {
    std::size_t flat = 0;
    bool weighted = true;
    for (std::size_t k = 0; k < axes.size(); ++k) {
      const bool up = (mask >> k) & 1u;
      weighted = weighted && (up ? br[k].w : 1.0 - br[k].w) > 0.0;
      flat += (up ? br[k].hi : br[k].lo) * st[k];
    }
    if (weighted) most = std::max(most, values[flat]);
  }
  return most;
}

std::vector<double> interpolate_gradient(std::span<const Axis> axes, std::span<const double> values,
                                         std::span<const double> x) {
  check_sizes(axes, values, x);
  const std::size_t d = axes.size();
  std::vector<Bracket> br(d);
  for (std::size_t k = 0; k < d; ++k) br[k] = bracket(axes[k], x[k]);
  const auto st = strides_of(axes);
  std::vector<double> grad(d, 0.0);
  for (std::size_t a = 0; a < d; ++a) {
    const auto& ax = axes[a];
    const double h = spacing_of(ax);
    if (ax.nodes < 2 || h <= 0.0) continue;
    grad[a] = over_corners(br, st, [&](std::size_t flat, const std::vector<std::size_t>& idx) {
      const std::size_t i = idx[a];
      const std::size_t base = flat - i * st[a];
      auto at = [&](std::size_t j) { return values[base + j * st[a]]; };
      if (ax.periodic) {
        const std::size_t n = ax.nodes;
        return (at((i + 1) % n) - at((i + n - 1) % n)) / (2 * h);
      }
      if (i == 0) return (at(1) - at(0)) / h;
      if (i + 1 == ax.nodes) return (at(i) - at(i - 1)) / h;
      return (at(i + 1) - at(i - 1)) / (2 * h);
    });
  }
  return grad;
}

}  // namespace hjc::rt
