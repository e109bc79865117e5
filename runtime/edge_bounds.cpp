#include "runtime/edge_bounds.hpp"

#include <algorithm>
#include <limits>

namespace hjc::rt {

std::size_t edge_bounds_doubles(const Grid& g) {
  std::size_t n = 0;
  for (int k = 0; k < g.dims(); ++k)
    if (g.boundary(k) != AxisBoundary::periodic) n += 2 * 3 * face_size(g, k);
  return n;
}

EdgeBounds::EdgeBounds(const Grid& g) : lo_(static_cast<std::size_t>(g.dims())), hi_(static_cast<std::size_t>(g.dims())) {
  constexpr double kLow = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < g.dims(); ++k) {
    if (g.boundary(k) == AxisBoundary::periodic) continue;
    const std::size_t m = face_size(g, k);
    for (Face* f : {&lo_[static_cast<std::size_t>(k)], &hi_[static_cast<std::size_t>(k)]}) {
      f->u_edge.assign(m, kLow);
      f->u_next.assign(m, kLow);
      f->slope.assign(m, 0.0);
    }
  }
}

namespace {

// u[j] <- max(u[j], min(a[j], b[j])) for j < n (a null array: its constant)
void running_max(double* __restrict u, const double* __restrict a, double av, const double* __restrict b, double bv,
                 std::size_t n) {
  if (a && b) {
    for (std::size_t j = 0; j < n; ++j) u[j] = std::max(u[j], std::min(a[j], b[j]));
  } else if (a) {
    for (std::size_t j = 0; j < n; ++j) u[j] = std::max(u[j], std::min(a[j], bv));
  } else if (b) {
    for (std::size_t j = 0; j < n; ++j) u[j] = std::max(u[j], std::min(av, b[j]));
  } else {
    const double c = std::min(av, bv);
    for (std::size_t j = 0; j < n; ++j) u[j] = std::max(u[j], c);
  }
}

void slopes(const std::vector<double>& edge, const std::vector<double>& next, std::vector<double>& slope) {
  const std::size_t n = slope.size();
  const double* __restrict e = edge.data();
  const double* __restrict x = next.data();
  double* __restrict a = slope.data();
  for (std::size_t j = 0; j < n; ++j) {
    const double d = e[j] - x[j];
    a[j] = d == d ? d : 0.0;  // NaN (inf - inf) -> 0
  }
}

}  // namespace

void EdgeBounds::absorb(const Grid& g, TubeView a, TubeView b) {
  constexpr double kLow = -std::numeric_limits<double>::infinity();
  if ((!a.values && a.value == kLow) || (!b.values && b.value == kLow)) return;  // claims nothing
  for (int k = 0; k < g.dims(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (lo_[ku].slope.empty()) continue;
    const std::size_t n = g.extent(k), s = g.stride(k), outer = g.size() / (n * s);
    for (std::size_t o = 0; o < outer; ++o) {
      const std::size_t base = o * n * s;  // node (o, i_k = 0, j = 0)
      const std::size_t fo = o * s;
      auto take = [&](std::vector<double>& u, std::size_t i) {
        const std::size_t at = base + i * s;
        running_max(u.data() + fo, a.values ? a.values + at : nullptr, a.value, b.values ? b.values + at : nullptr,
                    b.value, s);
      };
      take(lo_[ku].u_edge, 0);
      take(lo_[ku].u_next, 1);
      take(hi_[ku].u_edge, n - 1);
      take(hi_[ku].u_next, n - 2);
    }
    slopes(lo_[ku].u_edge, lo_[ku].u_next, lo_[ku].slope);
    slopes(hi_[ku].u_edge, hi_[ku].u_next, hi_[ku].slope);
  }
}

namespace {

// The range of the ghosts beyond `count` edge nodes e[j * step] (inner
// neighbours x[j * step]) with ceilings u[j], sl[j]: ghosts above their edge
// value into hi, below it into lo. Where V falls toward the edge (d < 0)
// the ghosts are linear and below it, the lowest 3 cells out; where it
// rises they are at or above it and the ceiling decides.
void fold_ghosts(const double* __restrict e, const double* __restrict x, std::size_t step, const double* __restrict u,
                 const double* __restrict sl, std::size_t count, double& lo, double& hi) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double a = lo, b = hi;
  for (std::size_t j = 0; j < count; ++j) {
    const double ej = e[j * step], d = ej - x[j * step];
    const double fall = d < 0.0 ? ej + 3.0 * d : kInf;
    a = fall < a ? fall : a;
    if (d > 0.0) {
      const double g1 = extrapolated_ghost(ej, x[j * step], u[j], sl[j], 1.0);
      const double g2 = extrapolated_ghost(ej, x[j * step], u[j], sl[j], 2.0);
      const double g3 = extrapolated_ghost(ej, x[j * step], u[j], sl[j], 3.0);
      const double g = std::max(g1, std::max(g2, g3));
      b = g > ej && g > b ? g : b;
    }
  }
  lo = a;
  hi = b;
}

}  // namespace

void EdgeBounds::ghost_range(const Grid& g, const double* v, std::size_t layer0, std::size_t layer1, double& lo,
                             double& hi) const {
  const int d = g.dims();
  for (int k = 0; k < d; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (lo_[ku].slope.empty()) continue;
    const std::size_t n = g.extent(k), s = g.stride(k), outer = g.size() / (n * s);
    // faces of axis k: outer index o = (i_0 .. i_{k-1}); the slab owns the
    // o whose i_0 is in [layer0, layer1) (axis 0 itself: its ends, if owned)
    std::size_t o0 = 0, o1 = outer;
    if (k > 0) {
      const std::size_t per_layer = outer / g.extent(0);
      o0 = layer0 * per_layer;
      o1 = layer1 * per_layer;
    }
    for (int end = 0; end < 2; ++end) {
      if (k == 0 && d > 1 && !(end == 0 ? layer0 == 0 : layer1 == g.extent(0))) continue;
      if (k == 0 && d == 1 && layer0 != 0) continue;
      const Face& f = end == 0 ? lo_[ku] : hi_[ku];
      const std::size_t ie = end == 0 ? 0 : n - 1, ix = end == 0 ? 1 : n - 2;
      if (s == 1) {  // the last axis: one face node per outer index, at stride n
        fold_ghosts(v + o0 * n + ie, v + o0 * n + ix, n, f.u_edge.data() + o0, f.slope.data() + o0, o1 - o0, lo, hi);
      } else {
        for (std::size_t o = o0; o < o1; ++o)
          fold_ghosts(v + o * n * s + ie * s, v + o * n * s + ix * s, 1, f.u_edge.data() + o * s,
                      f.slope.data() + o * s, s, lo, hi);
      }
    }
  }
}

EdgeRise EdgeBounds::rise(int k, std::size_t face) const {
  const auto ku = static_cast<std::size_t>(k);
  if (ku >= lo_.size() || lo_[ku].slope.empty()) return {};
  const Face& l = lo_[ku];
  const Face& h = hi_[ku];
  return EdgeRise{EdgeCeiling{l.u_edge.data() + face, l.slope.data() + face},
                  EdgeCeiling{h.u_edge.data() + face, h.slope.data() + face}};
}

}  // namespace hjc::rt
