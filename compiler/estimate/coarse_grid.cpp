// coarse_grid: the error estimate's coarser grid and prolong() (see coarse_grid.hpp).
#include "compiler/estimate/coarse_grid.hpp"

#include "runtime/interpolate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hjc::estimate {

std::vector<rt::Axis> coarse_axes(std::span<const rt::Axis> fine) {
  std::vector<rt::Axis> out(fine.begin(), fine.end());
  for (auto& a : out) {
    const std::size_t least = a.periodic ? 8 : 5;
    if (a.nodes < least)
      throw std::invalid_argument(fmt::format(
          "the error estimate solves on a grid with half the nodes per axis, but axis {} has {} nodes{}: use at "
          "least {}",
          a.name, a.nodes, a.periodic ? " (periodic)" : "", least));
    a.nodes = (a.nodes + 1) / 2;
  }
  return out;
}

namespace {

/// Where fine node i falls between two nodes of the coarse axis `c`.
struct Weight {
  std::size_t lo = 0, hi = 0;
  double w = 0;  // of `hi`
};

std::vector<Weight> weights(const rt::Axis& c, const rt::Axis& f) {
  std::vector<Weight> out(f.nodes);
  const double hc = c.spacing(), hf = f.spacing();
  const double n = static_cast<double>(c.nodes);
  for (std::size_t i = 0; i < f.nodes; ++i) {
    double s = static_cast<double>(i) * hf / hc;
    if (std::abs(s - std::round(s)) <= 1e-9 * std::max(1.0, s)) s = std::round(s);  // a coarse node
    Weight w;
    if (c.periodic) {
      s = std::fmod(s, n);
      auto lo = static_cast<std::size_t>(std::floor(s));
      if (lo >= c.nodes) lo = 0, s = 0;
      w = {lo, (lo + 1) % c.nodes, s - static_cast<double>(lo)};
    } else {
      s = std::clamp(s, 0.0, n - 1);
      auto lo = std::min(static_cast<std::size_t>(std::floor(s)), c.nodes - 2);
      w = {lo, lo + 1, s - static_cast<double>(lo)};
    }
    out[i] = w;
  }
  return out;
}

}  // namespace

namespace {

/// One axis of carry() where it is the last (unit stride): each line of `nin`
/// values of `cur` to `w.size()` values of `next`, node i the weighted
/// mean of the two it falls between (a copy where its weight is 0).
void carry_lines(const std::vector<Weight>& w, const std::vector<double>& cur, std::size_t nin,
                 std::vector<double>& next) {
  const std::size_t nout = w.size();
  std::vector<std::size_t> lo(nout), hi(nout);
  std::vector<double> wt(nout);
  for (std::size_t i = 0; i < nout; ++i) lo[i] = w[i].lo, hi[i] = w[i].hi, wt[i] = w[i].w;
  const std::size_t lines = cur.size() / nin;
  for (std::size_t l = 0; l < lines; ++l) {
    const double* __restrict in = cur.data() + l * nin;
    double* __restrict out = next.data() + l * nout;
    for (std::size_t i = 0; i < nout; ++i) {
      const double a = in[lo[i]], b = in[hi[i]], x = wt[i];
      out[i] = x == 0.0 ? a : (1.0 - x) * a + x * b;  // a select: 0 x b is not always 0 (b infinite)
    }
  }
}

/// prolong() with axis 0 taken at `layers0` (every layer of `to` when null).
std::vector<double> carry(std::span<const rt::Axis> from, std::span<const double> values, std::span<const rt::Axis> to,
                          const std::vector<std::size_t>* layers0) {
  const std::size_t d = from.size();
  if (to.size() != d || values.size() != rt::node_count(from))
    throw std::invalid_argument("prolong: the grids or the values do not match");
  std::vector<std::size_t> shape;
  for (const auto& a : from) shape.push_back(a.nodes);
  std::vector<double> cur(values.begin(), values.end()), next;
  for (std::size_t k = 0; k < d; ++k) {
    const bool pick = k == 0 && layers0 != nullptr;
    if (from[k].nodes == to[k].nodes && !pick) continue;  // same axis: nothing to carry over
    std::vector<Weight> wk;
    if (from[k].nodes == to[k].nodes)
      for (std::size_t i = 0; i < to[k].nodes; ++i) wk.push_back({i, i, 0.0});  // the same nodes: a copy
    else
      wk = weights(from[k], to[k]);
    if (pick) {
      std::vector<Weight> picked;
      for (std::size_t i : *layers0) {
        if (i >= wk.size()) throw std::invalid_argument("prolong: a layer beyond the axis");
        picked.push_back(wk[i]);
      }
      wk.swap(picked);
    }
    std::size_t outer = 1, inner = 1;
    for (std::size_t j = 0; j < k; ++j) outer *= shape[j];
    for (std::size_t j = k + 1; j < d; ++j) inner *= shape[j];
    const std::size_t nin = shape[k], nout = wk.size();
    next.resize(outer * nout * inner);  // every value is written below: no need to clear what a pass left
    if (inner == 1) {  // the last axis: a line at a time, in one pass that vectorizes (the same values)
      carry_lines(wk, cur, nin, next);
      cur.swap(next);
      shape[k] = nout;
      continue;
    }
    for (std::size_t o = 0; o < outer; ++o)
      for (std::size_t i = 0; i < nout; ++i) {
        const Weight& w = wk[i];
        const double* a = cur.data() + (o * nin + w.lo) * inner;
        const double* b = cur.data() + (o * nin + w.hi) * inner;
        double* out = next.data() + (o * nout + i) * inner;
        if (w.w == 0.0)
          std::copy(a, a + inner, out);
        else
          for (std::size_t m = 0; m < inner; ++m) out[m] = (1.0 - w.w) * a[m] + w.w * b[m];
      }
    cur.swap(next);
    shape[k] = nout;
  }
  return cur;
}

}  // namespace

std::vector<double> prolong(std::span<const rt::Axis> from, std::span<const double> values,
                            std::span<const rt::Axis> to) {
  return carry(from, values, to, nullptr);
}

std::vector<double> prolong_layers(std::span<const rt::Axis> from, std::span<const double> values,
                                   std::span<const rt::Axis> to, std::span<const std::size_t> layers0) {
  const std::vector<std::size_t> layers(layers0.begin(), layers0.end());
  return carry(from, values, to, &layers);
}

}  // namespace hjc::estimate
