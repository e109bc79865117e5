#include "runtime/edge_bounds.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

namespace hjc::rt {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kLazyPiece = 512;  // face nodes per lazily computed run in ghost_range(), ghosts_of()

// e extrapolated k cells out from the edge value e and inner neighbour n
// (a non-finite slope, e.g. from an infinite tube, counts as 0)
inline double extrapolate(double e, double n, double k) {
  const double s = e - n;
  return e + k * (std::isfinite(s) ? s : 0.0);
}

// u[j] <- max(u[j], src[j]) for j < n (a null array: its constant)
void running_max(double* __restrict u, const double* __restrict src, double value, std::size_t n) {
  if (src) {
    for (std::size_t j = 0; j < n; ++j) u[j] = std::max(u[j], src[j]);
  } else {
    for (std::size_t j = 0; j < n; ++j) u[j] = std::max(u[j], value);
  }
}

// The range of the ghosts beyond `count` edge nodes e[j * step] (inner
// neighbours x[j * step]) with ceilings c_1..c_3[j] and c_0[j]: ghosts above their
// edge value into hi, below it into lo. Where V falls toward the edge
// (d < 0) the ghosts are linear and below it, the lowest 3 cells out; where
// it rises they are at or above it and the ceiling decides.
template <class T>
void fold_ghosts(const T* __restrict e, const T* __restrict x, std::size_t step, EdgeCeiling c, std::size_t count,
                 double& lo, double& hi) {
  const double* __restrict c1 = c.cap[0];
  const double* __restrict c2 = c.cap[1];
  const double* __restrict c3 = c.cap[2];
  const double* __restrict c0 = c.base;
  // Branch-free and in kLanes running minima and maxima (the capped ghosts
  // are made everywhere and kept where V rises), so that the loop
  // vectorizes without reordering a reduction; min and max do not depend on
  // the order, so the range is the node-by-node one.
  constexpr std::size_t kLanes = 8;
  double lv[kLanes], hv[kLanes];
  for (std::size_t w = 0; w < kLanes; ++w) {
    lv[w] = lo;
    hv[w] = hi;
  }
  auto node = [&](std::size_t j, double& l, double& h) {
    const double ej = e[j * step], xj = x[j * step], d = ej - xj;
    const double fall = d < 0.0 ? ej + 3.0 * d : kInf;
    l = fall < l ? fall : l;
    const double g1 = extrapolated_ghost(ej, xj, c1[j], ceiling_rise(c1[j], c0[j]), 1.0);
    const double g2 = extrapolated_ghost(ej, xj, c2[j], ceiling_rise(c2[j], c0[j]), 2.0);
    const double g3 = extrapolated_ghost(ej, xj, c3[j], ceiling_rise(c3[j], c0[j]), 3.0);
    const double g12 = g1 > g2 ? g1 : g2;
    const double g = g12 > g3 ? g12 : g3;
    const double up = d > 0.0 && g > ej ? g : -kInf;
    h = up > h ? up : h;
  };
  std::size_t j = 0;
  for (; j + kLanes <= count; j += kLanes)
    for (std::size_t w = 0; w < kLanes; ++w) node(j + w, lv[w], hv[w]);
  for (; j < count; ++j) node(j, lv[0], hv[0]);
  for (std::size_t w = 0; w < kLanes; ++w) {
    lo = lv[w] < lo ? lv[w] : lo;
    hi = hv[w] > hi ? hv[w] : hi;
  }
}

}  // namespace

std::size_t traced_ghosts_doubles(const Grid& g) {
  std::size_t n = 0;
  for (int k = 0; k < g.dims(); ++k)
    if (g.boundary(k) != AxisBoundary::periodic) n += 2 * 2 * face_size(g, k);
  return n;
}

std::size_t edge_bounds_doubles(const Grid& g, bool tubes_change, bool lazy, bool traced,
                                const std::vector<char>& stored_axes) {
  if (lazy && !tubes_change) {
    if (!traced) return 0;
    // a stored axis: its ceilings (4 per face node, both ends); a recomputed
    // one: the terminal's two face layers (start() keeps only those)
    std::size_t n = 0;
    for (int k = 0; k < g.dims(); ++k)
      if (g.boundary(k) != AxisBoundary::periodic) {
        const bool store = static_cast<std::size_t>(k) < stored_axes.size() && stored_axes[static_cast<std::size_t>(k)];
        n += 2 * (store ? 4 : 2) * face_size(g, k);
      }
    return n;
  }
  std::size_t n = 0;
  for (int k = 0; k < g.dims(); ++k)
    if (g.boundary(k) != AxisBoundary::periodic) n += 2 * (4 + (tubes_change ? 8 : 0)) * face_size(g, k);
  return n;
}

EdgeBounds::EdgeBounds(const Grid& g, bool tubes_change, bool lazy)
    : tubes_change_(tubes_change),
      lazy_(lazy && !tubes_change),
      edge_(static_cast<std::size_t>(g.dims()), 0),
      n_(static_cast<std::size_t>(g.dims())),
      s_(static_cast<std::size_t>(g.dims())),
      lo_(static_cast<std::size_t>(g.dims())),
      hi_(static_cast<std::size_t>(g.dims())) {
  for (int k = 0; k < g.dims(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    n_[ku] = g.extent(k);
    s_[ku] = g.stride(k);
    if (g.boundary(k) == AxisBoundary::periodic) continue;
    edge_[ku] = 1;
    if (lazy_) continue;
    const std::size_t m = face_size(g, k);
    for (Face* f : {&lo_[ku], &hi_[ku]}) {
      for (auto& c : f->cap) c.assign(m, -kInf);
      f->base.assign(m, -kInf);
      if (!tubes_change) continue;
      for (auto* v : {&f->r_e, &f->r_n, &f->q_e, &f->q_n, &f->l_e}) v->assign(m, -kInf);
      for (auto& v : f->l_out) v.assign(m, -kInf);
    }
  }
}

namespace {

// The ceilings of one face node from its ingredients: r, q at the edge node
// and its neighbour, l at the edge node and 1..3 cells out.
inline void ceilings(double re, double rn, double qe, double qn, double le, const double lk[3], double cap[3],
                     double& base) {
  base = std::min(qe, std::max(re, le));
  for (int k = 0; k < 3; ++k) {
    const double kk = static_cast<double>(k + 1);
    cap[k] = std::min(extrapolate(qe, qn, kk), std::max(extrapolate(re, rn, kk), lk[k]));
  }
}

}  // namespace

void EdgeBounds::derive(Face& f) const {
  const std::size_t m = f.base.size();
  for (std::size_t j = 0; j < m; ++j) {
    const double lk[3] = {f.l_out[0][j], f.l_out[1][j], f.l_out[2][j]};
    double cap[3];
    ceilings(f.r_e[j], f.r_n[j], f.q_e[j], f.q_n[j], f.l_e[j], lk, cap, f.base[j]);
    for (int k = 0; k < 3; ++k) f.cap[k][j] = cap[k];
  }
}

namespace {

// Calls f(face, edge offset, neighbour offset, count) for every run of one
// end face of axis k: face nodes [face, face + count) sit at flat offsets
// edge + j, neighbour + j.
template <class F>
void for_face_runs(const Grid& g, int k, int end, F&& f) {
  const std::size_t n = g.extent(k), s = g.stride(k), outer = g.size() / (n * s);
  const std::size_t ie = end == 0 ? 0 : n - 1, ix = end == 0 ? 1 : n - 2;
  for (std::size_t o = 0; o < outer; ++o) f(o * s, o * n * s + ie * s, o * n * s + ix * s, s);
}

}  // namespace

namespace {

// Whether traced ghosts are of a grid of these face sizes.
bool traced_fits(const Grid& g, const EdgeGhosts& t) {
  if (t.lo_layers.size() != static_cast<std::size_t>(g.dims()) || t.hi_layers.size() != t.lo_layers.size()) return false;
  for (int k = 0; k < g.dims(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const std::size_t m = g.boundary(k) == AxisBoundary::periodic ? 0 : face_size(g, k);
    for (const auto* layers : {&t.lo_layers[ku], &t.hi_layers[ku]})
      for (const auto& v : *layers)
        if (v.size() != m) return false;
  }
  return true;
}

}  // namespace

void EdgeBounds::start(const Grid& g, TubeView l, std::shared_ptr<const EdgeGhosts> l_ghosts, TubeView r,
                       TubeView q) {
  if (l_ghosts && l_ghosts->traced() && !traced_fits(g, *l_ghosts))
    throw std::logic_error("EdgeBounds: the terminal's traced ghosts are of another grid");
  if (lazy_) {
    const bool traced = l_ghosts && l_ghosts->traced();
    if ((l.values && !traced) || (l_ghosts && !l_ghosts->empty() && !traced))
      throw std::logic_error("EdgeBounds: lazy ceilings need a constant terminal or one with traced ghosts");
    r_ = r;
    q_ = q;
    l_ = l.value;
    trace_ = traced ? l_ghosts : nullptr;
    if (!trace_) return;
    // the axes whose ceilings are stored all the same (store_axes)
    for (int k = 0; k < g.dims(); ++k)
      if (edge(k) && stored(k))
        for (Face* f : {&lo_[static_cast<std::size_t>(k)], &hi_[static_cast<std::size_t>(k)]}) {
          for (auto& c : f->cap) c.assign(face_size(g, k), -kInf);
          f->base.assign(face_size(g, k), -kInf);
        }
  }
  auto at = [](const TubeView& t, std::size_t i) { return tube_at(t, i); };
  std::vector<double> traced_lk, scratch;  // a run's ghosts of a traced terminal
  for (int k = 0; k < g.dims(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (!edge(k) || (lazy_ && !stored(k))) continue;
    for (int end = 0; end < 2; ++end) {
      Face& f = end == 0 ? lo_[ku] : hi_[ku];
      const bool traced = l_ghosts && l_ghosts->traced();
      const auto* given = l_ghosts && !l_ghosts->empty() && !traced ? &(end == 0 ? l_ghosts->lo : l_ghosts->hi)[ku]
                                                                    : nullptr;
      if (given && (*given)[0].size() != f.base.size()) given = nullptr;
      for_face_runs(g, k, end, [&](std::size_t fa, std::size_t e, std::size_t x, std::size_t count) {
        if (traced) {
          traced_lk.resize(3 * count);
          scratch.resize(4 * count);
          l_ghosts->ghosts(k, end, fa, count, traced_lk.data(), scratch.data());
        }
        for (std::size_t j = 0; j < count; ++j) {
          const double le = at(l, e + j), ln = at(l, x + j);
          double lk[3];
          for (int c = 0; c < 3; ++c)
            lk[c] = traced  ? traced_lk[static_cast<std::size_t>(c) * count + j]
                    : given ? (*given)[static_cast<std::size_t>(c)][fa + j]
                            : extrapolate(le, ln, static_cast<double>(c + 1));
          const double re = at(r, e + j), rn = at(r, x + j), qe = at(q, e + j), qn = at(q, x + j);
          double cap[3];
          ceilings(re, rn, qe, qn, le, lk, cap, f.base[fa + j]);
          for (int c = 0; c < 3; ++c) f.cap[c][fa + j] = cap[c];
          if (tubes_change_) {
            f.r_e[fa + j] = re;
            f.r_n[fa + j] = rn;
            f.q_e[fa + j] = qe;
            f.q_n[fa + j] = qn;
            f.l_e[fa + j] = le;
            for (int c = 0; c < 3; ++c) f.l_out[c][fa + j] = lk[c];
          }
        }
      });
    }
  }
  if (lazy_ && trace_) {
    // the terminal's layers of the recomputed axes only: the stored axes'
    // are read once, above, and the traced stage's ghosts are released
    // with the terminal
    auto kept = std::make_shared<EdgeGhosts>();
    kept->bounds = trace_->bounds;
    kept->fields = trace_->fields;
    kept->lo_layers.resize(trace_->lo_layers.size());
    kept->hi_layers.resize(trace_->hi_layers.size());
    for (int k = 0; k < g.dims(); ++k)
      if (edge(k) && !stored(k)) {
        const auto ku = static_cast<std::size_t>(k);
        kept->lo_layers[ku] = trace_->lo_layers[ku];
        kept->hi_layers[ku] = trace_->hi_layers[ku];
      }
    trace_ = std::move(kept);
  }
}

template <class T>
EdgeGhosts EdgeBounds::ghosts_of(const Grid& g, const T* v) const {
  EdgeGhosts out;
  out.lo.resize(lo_.size());
  out.hi.resize(hi_.size());
  for (int k = 0; k < g.dims(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (!edge(k)) continue;
    std::vector<double> scratch;
    for (int end = 0; end < 2; ++end) {
      auto& dst = (end == 0 ? out.lo : out.hi)[ku];
      for (auto& a : dst) a.assign(face_size(g, k), 0.0);
      for_face_runs(g, k, end, [&](std::size_t at, std::size_t e, std::size_t x, std::size_t run) {
        const std::size_t piece = lazy_ ? kLazyPiece : run;
        for (std::size_t a = 0; a < run; a += piece) {
          const std::size_t count = std::min(piece, run - a);
          const EdgeCeiling c = ceiling_at(k, end, at + a, count, scratch, 0);
          for (std::size_t j = 0; j < count; ++j)
            for (int i = 0; i < 3; ++i)
              dst[static_cast<std::size_t>(i)][at + a + j] =
                  extrapolated_ghost(v[e + a + j], v[x + a + j], c.cap[i][j], ceiling_rise(c.cap[i][j], c.base[j]),
                                     static_cast<double>(i + 1));
        }
      });
    }
  }
  return out;
}

void EdgeBounds::absorb(const Grid& g, TubeView r, TubeView q) {
  if (!tubes_change_) return;
  std::vector<double> spread;
  for (int k = 0; k < g.dims(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (!edge(k)) continue;
    for (int end = 0; end < 2; ++end) {
      Face& f = end == 0 ? lo_[ku] : hi_[ku];
      for_face_runs(g, k, end, [&](std::size_t at, std::size_t e, std::size_t x, std::size_t count) {
        if (spread.size() < count) spread.resize(count);  // a sub field's run
        auto run = [&](double* u, const TubeView& t, std::size_t from) {
          const TubeView b = tube_block(t, from, count, spread.data());
          running_max(u, b.values, b.value, count);
        };
        run(f.r_e.data() + at, r, e);
        run(f.r_n.data() + at, r, x);
        run(f.q_e.data() + at, q, e);
        run(f.q_n.data() + at, q, x);
      });
      derive(f);
    }
  }
}

template <class T>
void EdgeBounds::ghost_range(const Grid& g, const T* v, std::size_t layer0, std::size_t layer1, double& lo,
                             double& hi, std::vector<double>& scratch) const {
  const int d = g.dims();
  for (int k = 0; k < d; ++k) {
    if (!edge(k)) continue;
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
      if (g.halo(k, end)) continue;  // a neighbouring rank's halo: not an edge
      const std::size_t ie = end == 0 ? 0 : n - 1, ix = end == 0 ? 1 : n - 2;
      if (s == 1) {  // the last axis: one face node per outer index, at stride n
        // (lazy ceilings in pieces, so that the scratch stays small)
        const std::size_t piece = lazy_ ? kLazyPiece : o1 - o0;
        for (std::size_t a = o0; a < o1; a += piece) {
          const std::size_t count = std::min(piece, o1 - a);
          fold_ghosts(v + a * n + ie, v + a * n + ix, n, ceiling_at(k, end, a, count, scratch, 0), count, lo, hi);
        }
      } else {
        const std::size_t piece = lazy_ ? kLazyPiece : s;
        for (std::size_t o = o0; o < o1; ++o)
          for (std::size_t a = 0; a < s; a += piece) {
            const std::size_t count = std::min(piece, s - a), e = o * n * s + ie * s + a, x = o * n * s + ix * s + a;
            fold_ghosts(v + e, v + x, 1, ceiling_at(k, end, o * s + a, count, scratch, 0), count, lo, hi);
          }
      }
    }
  }
}

EdgeCeiling EdgeBounds::ceiling(const Face& f, std::size_t at) {
  return EdgeCeiling{{f.cap[0].data() + at, f.cap[1].data() + at, f.cap[2].data() + at}, f.base.data() + at};
}

namespace {

// The ceilings of `count` contiguous face nodes whose edge nodes are at
// flat offsets e0 + i and inner neighbours at x0 + i, under a constant
// terminal l (ghosts lk) and fixed tubes: what ceilings() gives, node by
// node, in a loop without branches (`finite_or_zero` is extrapolate()'s
// slope rule: s - s is 0 exactly when s is finite), so that it vectorizes.
inline double finite_or_zero(double s) { return s - s == 0.0 ? s : 0.0; }

template <bool RField, bool QField>
void ceiling_run(TubeView r, TubeView q, double l, const double lk[3], std::size_t e0, std::size_t x0,
                 std::size_t step, std::size_t count, double* __restrict c1, double* __restrict c2,
                 double* __restrict c3, double* __restrict c0) {
  const double* __restrict rv = r.values;
  const double* __restrict qv = q.values;
  const double l1 = lk[0], l2 = lk[1], l3 = lk[2];
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t e = e0 + i * step, x = x0 + i * step;
    const double re = RField ? rv[e] : r.value, rn = RField ? rv[x] : r.value;
    const double qe = QField ? qv[e] : q.value, qn = QField ? qv[x] : q.value;
    const double dr = finite_or_zero(re - rn), dq = finite_or_zero(qe - qn);
    c0[i] = std::min(qe, std::max(re, l));
    c1[i] = std::min(qe + 1.0 * dq, std::max(re + 1.0 * dr, l1));
    c2[i] = std::min(qe + 2.0 * dq, std::max(re + 2.0 * dr, l2));
    c3[i] = std::min(qe + 3.0 * dq, std::max(re + 3.0 * dr, l3));
  }
}

// compute_ceilings for fixed kinds of r and q: the runs of one outer index
// are contiguous in the grid (step 1); on the last axis (stride 1) each
// run is one node, and the face is one run of step n instead
template <bool RField, bool QField>
void ceiling_runs(TubeView r, TubeView q, double l, const double lk[3], std::size_t n, std::size_t s,
                  std::size_t ie, std::size_t ix, std::size_t face, std::size_t count, double* out) {
  double* c1 = out;
  double* c2 = out + count;
  double* c3 = out + 2 * count;
  double* c0 = out + 3 * count;
  if (s == 1) {
    ceiling_run<RField, QField>(r, q, l, lk, face * n + ie, face * n + ix, n, count, c1, c2, c3, c0);
    return;
  }
  std::size_t o = face / s, j = face % s, done = 0;
  while (done < count) {
    const std::size_t m = std::min(count - done, s - j);
    const std::size_t e = o * n * s + ie * s + j, x = o * n * s + ix * s + j;
    ceiling_run<RField, QField>(r, q, l, lk, e, x, 1, m, c1 + done, c2 + done, c3 + done, c0 + done);
    done += m;
    j = 0;
    ++o;
  }
}

// A tube along one face of axis k: its value at the edge layer (e) and the
// inner one (x) for the face node with face multi-index i (the grid without
// axis k) is e[sum_j i_j m_j] (x alike). A constant has every m_j = 0.
struct FaceTube {
  const double *e = nullptr, *x = nullptr;
  std::array<std::size_t, kMaxDims> m{};
};

FaceTube face_tube(const TubeView& t, int k, std::size_t ie, std::size_t ix, const std::vector<std::size_t>& strides,
                   std::size_t part = 0) {
  FaceTube f;
  const int d = static_cast<int>(strides.size());
  if (!t.values && !t.sub) {
    f.e = f.x = &t.value;
    return f;
  }
  auto stride = [&](int a) { return t.sub ? t.sub->sub_stride(a, part) : strides[static_cast<std::size_t>(a)]; };
  const double* base = t.sub ? t.sub->data(part) : t.values;
  f.e = base + ie * stride(k);
  f.x = base + ix * stride(k);
  for (int a = 0, j = 0; a < d; ++a)
    if (a != k) f.m[static_cast<std::size_t>(j++)] = stride(a);
  return f;
}

// ceiling_run's arithmetic for m face nodes along a row of the face grid,
// the tubes read at steps rs and qs (kinds R, Q: 0 one value for the row,
// 1 contiguous, 2 any step; fixed at compile time, so that the loop
// vectorizes). With both 0 the row has one ceiling, filled.
template <int R, int Q>
[[gnu::always_inline]] inline void ceiling_row(const double* __restrict re, const double* __restrict rn,
                                               std::size_t rs, const double* __restrict qe,
                                               const double* __restrict qn, std::size_t qs, double l,
                                               const double lk[3], std::size_t m, double* __restrict c1,
                                               double* __restrict c2, double* __restrict c3, double* __restrict c0) {
  const std::size_t count = R == 0 && Q == 0 ? 1 : m;
  const std::size_t r_step = R == 0 ? 0 : R == 1 ? 1 : rs, q_step = Q == 0 ? 0 : Q == 1 ? 1 : qs;
  const double l1 = lk[0], l2 = lk[1], l3 = lk[2];
  for (std::size_t i = 0; i < count; ++i) {
    const double r_e = re[i * r_step], r_n = rn[i * r_step], q_e = qe[i * q_step], q_n = qn[i * q_step];
    const double dr = finite_or_zero(r_e - r_n), dq = finite_or_zero(q_e - q_n);
    c0[i] = std::min(q_e, std::max(r_e, l));
    c1[i] = std::min(q_e + 1.0 * dq, std::max(r_e + 1.0 * dr, l1));
    c2[i] = std::min(q_e + 2.0 * dq, std::max(r_e + 2.0 * dr, l2));
    c3[i] = std::min(q_e + 3.0 * dq, std::max(r_e + 3.0 * dr, l3));
  }
  if constexpr (R == 0 && Q == 0) {
    const double v0 = c0[0], v1 = c1[0], v2 = c2[0], v3 = c3[0];
    for (std::size_t i = 1; i < m; ++i) {
      c0[i] = v0;
      c1[i] = v1;
      c2[i] = v2;
      c3[i] = v3;
    }
  }
}

using CeilingRow = void (*)(const double*, const double*, std::size_t, const double*, const double*, std::size_t,
                            double, const double[3], std::size_t, double*, double*, double*, double*);

template <int R>
CeilingRow ceiling_row_for(std::size_t qs) {
  return qs == 0 ? &ceiling_row<R, 0> : qs == 1 ? &ceiling_row<R, 1> : &ceiling_row<R, 2>;
}

CeilingRow ceiling_row_for(std::size_t rs, std::size_t qs) {
  return rs == 0 ? ceiling_row_for<0>(qs) : rs == 1 ? ceiling_row_for<1>(qs) : ceiling_row_for<2>(qs);
}

// out[i] = v[i * step] (first part) or folded into out by min or max, for
// i < m; the step a template kind (0: one value, 1: contiguous, 2: any), so
// that the loops vectorize.
template <int Step>
void fold_row(const double* __restrict v, std::size_t step, bool first, bool is_min, std::size_t m,
              double* __restrict out) {
  const std::size_t st = Step == 0 ? 0 : Step == 1 ? 1 : step;
  if (first)
    for (std::size_t i = 0; i < m; ++i) out[i] = v[i * st];
  else if (is_min)
    for (std::size_t i = 0; i < m; ++i) out[i] = std::min(out[i], v[i * st]);
  else
    for (std::size_t i = 0; i < m; ++i) out[i] = std::max(out[i], v[i * st]);
}

// A folded tube's values at the edge layer (out_e) and the inner one (out_x)
// of axis k (layers ie, ix) for the `count` face nodes from face
// multi-index i0 (extents ext, the face grid's last axis `last`): part by
// part in their order, each walked row by row at its own strides
// (face_tube), as SubField::at folds them.
void fold_face(const TubeView& t, int k, std::size_t ie, std::size_t ix, const std::vector<std::size_t>& strides,
               const std::array<std::size_t, kMaxDims>& i0, const std::array<std::size_t, kMaxDims>& ext,
               std::size_t last, std::size_t count, double* out_e, double* out_x) {
  const std::size_t parts = t.sub ? t.sub->parts() : 1;
  const bool is_min = t.sub ? t.sub->is_min() : true;
  for (std::size_t p = 0; p < parts; ++p) {
    const FaceTube f = face_tube(t, k, ie, ix, strides, p);
    const std::size_t step = f.m[last];
    auto row = step == 0 ? &fold_row<0> : step == 1 ? &fold_row<1> : &fold_row<2>;
    std::array<std::size_t, kMaxDims> i = i0;
    std::size_t at = 0, done = 0;
    for (std::size_t j = 0; j <= last; ++j) at += i[j] * f.m[j];
    while (done < count) {
      const std::size_t m = std::min(ext[last] - i[last], count - done);
      row(f.e + at, step, p == 0, is_min, m, out_e + done);
      row(f.x + at, step, p == 0, is_min, m, out_x + done);
      done += m;
      at -= i[last] * step;
      i[last] = 0;
      for (std::size_t j = last; j-- > 0;) {  // the next row, carrying
        at += f.m[j];
        if (++i[j] < ext[j]) break;
        at -= ext[j] * f.m[j];
        i[j] = 0;
      }
    }
  }
}

// traced_ceilings' pass over `count` face nodes: r, q (this stage's tubes)
// and r1, q1 (the traced stage's) at the edge (e) and inner (n) layers, the
// traced stage's constant terminal l1 and its ghosts l1k, l's face layers
// le, lx; out: c_1..c_3, c_0 of this stage.
void traced_run(const double* __restrict re, const double* __restrict rn, const double* __restrict qe,
                const double* __restrict qn, const double* __restrict r1e, const double* __restrict r1n,
                const double* __restrict q1e, const double* __restrict q1n, double l1, const double l1k[3],
                const double* __restrict le, const double* __restrict lx, std::size_t count,
                double* __restrict out) {
  double* __restrict c1 = out;
  double* __restrict c2 = out + count;
  double* __restrict c3 = out + 2 * count;
  double* __restrict c0 = out + 3 * count;
  const double m1 = l1k[0], m2 = l1k[1], m3 = l1k[2];
  for (std::size_t j = 0; j < count; ++j) {
    // the traced stage's ceilings (ceiling_row)
    const double a_re = r1e[j], a_rn = r1n[j], a_qe = q1e[j], a_qn = q1n[j];
    const double a_dr = finite_or_zero(a_re - a_rn), a_dq = finite_or_zero(a_qe - a_qn);
    const double b0 = std::min(a_qe, std::max(a_re, l1));
    const double b1 = std::min(a_qe + 1.0 * a_dq, std::max(a_re + 1.0 * a_dr, m1));
    const double b2 = std::min(a_qe + 2.0 * a_dq, std::max(a_re + 2.0 * a_dr, m2));
    const double b3 = std::min(a_qe + 3.0 * a_dq, std::max(a_re + 3.0 * a_dr, m3));
    // l's ghosts (EdgeGhosts::ghosts)
    const double e = le[j], x = lx[j];
    const double g1 = extrapolated_ghost(e, x, b1, ceiling_rise(b1, b0), 1.0);
    const double g2 = extrapolated_ghost(e, x, b2, ceiling_rise(b2, b0), 2.0);
    const double g3 = extrapolated_ghost(e, x, b3, ceiling_rise(b3, b0), 3.0);
    // this stage's ceilings (ceiling_row, l per node)
    const double r_e = re[j], r_n = rn[j], q_e = qe[j], q_n = qn[j];
    const double dr = finite_or_zero(r_e - r_n), dq = finite_or_zero(q_e - q_n);
    c0[j] = std::min(q_e, std::max(r_e, e));
    c1[j] = std::min(q_e + 1.0 * dq, std::max(r_e + 1.0 * dr, g1));
    c2[j] = std::min(q_e + 2.0 * dq, std::max(r_e + 2.0 * dr, g2));
    c3[j] = std::min(q_e + 3.0 * dq, std::max(r_e + 3.0 * dr, g3));
  }
}

}  // namespace

void EdgeBounds::compute_ceilings(int k, int end, std::size_t face, std::size_t count, double* out) const {
  const auto ku = static_cast<std::size_t>(k);
  const std::size_t n = n_[ku], s = s_[ku];
  const std::size_t ie = end == 0 ? 0 : n - 1, ix = end == 0 ? 1 : n - 2;
  if (trace_) {
    traced_ceilings(k, ie, ix, face, count, out);
    return;
  }
  // l is a constant: its ghosts are what start() extrapolates from it
  double lk[3];
  for (int c = 0; c < 3; ++c) lk[c] = extrapolate(l_, l_, static_cast<double>(c + 1));
  if (r_.sub || q_.sub) {
    // a tube of some axes: the face's rows walked with the face multi-index,
    // each tube read through its own strides (no copy, no division per row)
    const std::size_t d = n_.size();
    if (d < 2) {  // a 1-D grid's face is one node
      const double re = tube_at(r_, ie), rn = tube_at(r_, ix), qe = tube_at(q_, ie), qn = tube_at(q_, ix);
      ceiling_row<0, 0>(&re, &rn, 0, &qe, &qn, 0, l_, lk, count, out, out + count, out + 2 * count, out + 3 * count);
      return;
    }
    const std::size_t last = d - 2;  // the face grid's axes
    std::array<std::size_t, kMaxDims> ext{}, i{};
    for (std::size_t a = 0, j = 0; a < d; ++a)
      if (a != ku) ext[j++] = n_[a];
    std::size_t rest = face;  // the range's first face multi-index (once per call; the rows carry it on)
    for (std::size_t j = d - 1; j-- > 0;) {
      i[j] = rest % ext[j];
      rest /= ext[j];
    }
    if ((r_.sub && r_.sub->parts() > 1) || (q_.sub && q_.sub->parts() > 1)) {
      folded_ceilings(k, ie, ix, i, ext, count, lk, out);
      return;
    }
    const FaceTube r = face_tube(r_, k, ie, ix, s_), q = face_tube(q_, k, ie, ix, s_);
    // the walk over the range's rows; `row` computes one (a template, so that
    // the common row of one ceiling, both tubes constant along it, inlines)
    auto walk = [&](auto&& row) {
      std::size_t ro = 0, qo = 0, done = 0;  // the tubes' offsets at face multi-index i
      for (std::size_t j = 0; j <= last; ++j) {
        ro += i[j] * r.m[j];
        qo += i[j] * q.m[j];
      }
      while (done < count) {
        const std::size_t m = std::min(ext[last] - i[last], count - done);
        row(r.e + ro, r.x + ro, r.m[last], q.e + qo, q.x + qo, q.m[last], l_, lk, m, out + done, out + count + done,
            out + 2 * count + done, out + 3 * count + done);
        done += m;
        ro -= i[last] * r.m[last];
        qo -= i[last] * q.m[last];
        i[last] = 0;
        for (std::size_t j = last; j-- > 0;) {  // the next row, carrying
          ro += r.m[j];
          qo += q.m[j];
          if (++i[j] < ext[j]) break;
          ro -= ext[j] * r.m[j];
          qo -= ext[j] * q.m[j];
          i[j] = 0;
        }
      }
    };
    if (r.m[last] == 0 && q.m[last] == 0)
      walk([](auto... a) { ceiling_row<0, 0>(a...); });
    else
      walk(ceiling_row_for(r.m[last], q.m[last]));
    return;
  }
  auto runs = r_.values ? (q_.values ? &ceiling_runs<true, true> : &ceiling_runs<true, false>)
                        : (q_.values ? &ceiling_runs<false, true> : &ceiling_runs<false, false>);
  runs(r_, q_, l_, lk, n, s, ie, ix, face, count, out);
}

// compute_ceilings where a tube is a fold of sub fields: each tube's values
// at the edge and inner layers of the range, folded part by part into
// buffers (one set per thread, reused; a constant tube stays one value),
// then the same row arithmetic over the range at once.
void EdgeBounds::folded_ceilings(int k, std::size_t ie, std::size_t ix, const std::array<std::size_t, kMaxDims>& i,
                                 const std::array<std::size_t, kMaxDims>& ext, std::size_t count, const double lk[3],
                                 double* out) const {
  const std::size_t last = n_.size() - 2;
  thread_local std::vector<double> tubes;
  if (tubes.size() < 4 * count) tubes.resize(4 * count);
  // a tube's edge and inner values over the range, and the step they are read at
  auto values = [&](const TubeView& t, double* e, double* x) {
    if (!t.values && !t.sub) return std::tuple<const double*, const double*, std::size_t>{&t.value, &t.value, 0};
    fold_face(t, k, ie, ix, s_, i, ext, last, count, e, x);
    return std::tuple<const double*, const double*, std::size_t>{e, x, 1};
  };
  const auto [re, rn, rs] = values(r_, tubes.data(), tubes.data() + count);
  const auto [qe, qn, qs] = values(q_, tubes.data() + 2 * count, tubes.data() + 3 * count);
  ceiling_row_for(rs, qs)(re, rn, rs, qe, qn, qs, l_, lk, count, out, out + count, out + 2 * count, out + 3 * count);
}

// The ceilings under a terminal with traced ghosts, in one pass: the
// traced stage's ceilings (its tubes, its constant terminal), l's ghosts
// from them and from l's face layers (EdgeGhosts::ghosts), then this
// stage's ceilings with l per node; each step with the arithmetic of
// ceiling_row and extrapolated_ghost, so that the values are theirs bit for
// bit. The tubes are read along the face (fold_face, any kind of tube) into
// runs first; a tube both stages read is read once.
void EdgeBounds::traced_ceilings(int k, std::size_t ie, std::size_t ix, std::size_t face, std::size_t count,
                                 double* out) const {
  const auto ku = static_cast<std::size_t>(k);
  const int end = ie == 0 ? 0 : 1;
  const EdgeBounds& down = *trace_->bounds;
  thread_local std::vector<double> buf;
  if (buf.size() < 8 * count) buf.resize(8 * count);
  const auto& layers = (end == 0 ? trace_->lo_layers : trace_->hi_layers)[ku];
  const double* le = layers[0].data() + face;
  const double* lx = layers[1].data() + face;
  const std::size_t d = n_.size();
  std::array<std::size_t, kMaxDims> ext{}, i{};
  if (d >= 2) {
    for (std::size_t a = 0, j = 0; a < d; ++a)
      if (a != ku) ext[j++] = n_[a];
    std::size_t rest = face;
    for (std::size_t j = d - 1; j-- > 0;) {
      i[j] = rest % ext[j];
      rest /= ext[j];
    }
  }
  // a tube's values at the edge and inner layers of the range (a constant: filled)
  auto values = [&](const TubeView& t, double* e, double* x) {
    if (!t.values && !t.sub) {
      std::fill_n(e, count, t.value);
      std::fill_n(x, count, t.value);
    } else if (d < 2) {  // a 1-D grid's face is one node
      e[0] = tube_at(t, ie);
      x[0] = tube_at(t, ix);
    } else {
      fold_face(t, k, ie, ix, s_, i, ext, d - 2, count, e, x);
    }
  };
  auto same = [](const TubeView& a, const TubeView& b) {
    return a.values == b.values && a.sub == b.sub && (a.values || a.sub || std::bit_cast<std::uint64_t>(a.value) ==
                                                                              std::bit_cast<std::uint64_t>(b.value));
  };
  double* t = buf.data();
  values(r_, t, t + count);
  values(q_, t + 2 * count, t + 3 * count);
  const double* r1 = t;
  const double* q1 = t + 2 * count;
  if (!same(down.r_, r_)) {
    values(down.r_, t + 4 * count, t + 5 * count);
    r1 = t + 4 * count;
  }
  if (!same(down.q_, q_)) {
    values(down.q_, t + 6 * count, t + 7 * count);
    q1 = t + 6 * count;
  }
  double l1k[3];
  for (int c = 0; c < 3; ++c) l1k[c] = extrapolate(down.l_, down.l_, static_cast<double>(c + 1));
  traced_run(t, t + count, t + 2 * count, t + 3 * count, r1, r1 + count, q1, q1 + count, down.l_, l1k, le, lx, count,
             out);
}

void EdgeBounds::ceilings_into(int k, int end, std::size_t face, std::size_t count, double* out) const {
  const auto ku = static_cast<std::size_t>(k);
  if (lazy_ && !stored(k)) {
    compute_ceilings(k, end, face, count, out);
    return;
  }
  const Face& f = end == 0 ? lo_[ku] : hi_[ku];
  for (int c = 0; c < 3; ++c) std::copy_n(f.cap[c].data() + face, count, out + static_cast<std::size_t>(c) * count);
  std::copy_n(f.base.data() + face, count, out + 3 * count);
}

template <class T>
EdgeGhosts EdgeBounds::traced_ghosts_of(const Grid& g, const T* v,
                                        std::vector<std::shared_ptr<const std::vector<double>>> fields,
                                        std::vector<std::shared_ptr<const void>> keep) const {
  if (!lazy_ || trace_) throw std::logic_error("EdgeBounds: traced ghosts need lazy ceilings of a constant terminal");
  EdgeGhosts out;
  auto copy = std::make_shared<EdgeBounds>(*this);
  copy->keep_ = std::move(keep);
  for (const auto& f : fields) copy->keep_.push_back(f);
  out.bounds = std::move(copy);
  out.fields = std::move(fields);
  out.lo_layers.resize(static_cast<std::size_t>(g.dims()));
  out.hi_layers.resize(static_cast<std::size_t>(g.dims()));
  for (int k = 0; k < g.dims(); ++k) {
    if (!edge(k)) continue;
    for (int end = 0; end < 2; ++end) {
      auto& layers = (end == 0 ? out.lo_layers : out.hi_layers)[static_cast<std::size_t>(k)];
      for (auto& a : layers) a.assign(face_size(g, k), 0.0);
      for_face_runs(g, k, end, [&](std::size_t at, std::size_t e, std::size_t x, std::size_t run) {
        for (std::size_t j = 0; j < run; ++j) {
          layers[0][at + j] = static_cast<double>(v[e + j]);
          layers[1][at + j] = static_cast<double>(v[x + j]);
        }
      });
    }
  }
  return out;
}

void EdgeGhosts::ghosts(int axis, int end, std::size_t face, std::size_t count, double* out, double* scratch) const {
  const auto ku = static_cast<std::size_t>(axis);
  if (!traced()) {
    const auto& g = (end == 0 ? lo : hi)[ku];
    for (std::size_t c = 0; c < 3; ++c) std::copy_n(g[c].data() + face, count, out + c * count);
    return;
  }
  const auto& layers = (end == 0 ? lo_layers : hi_layers)[ku];
  const double* __restrict e = layers[0].data() + face;
  const double* __restrict x = layers[1].data() + face;
  bounds->ceilings_into(axis, end, face, count, scratch);
  const double* c0 = scratch + 3 * count;
  for (std::size_t c = 0; c < 3; ++c) {
    const double* ck = scratch + c * count;
    double* o = out + c * count;
    const double kk = static_cast<double>(c + 1);
    for (std::size_t j = 0; j < count; ++j) o[j] = extrapolated_ghost(e[j], x[j], ck[j], ceiling_rise(ck[j], c0[j]), kk);
  }
}

EdgeGhosts stored_ghosts(const Grid& g, const EdgeGhosts& traced) {
  if (!traced.traced()) return traced;
  EdgeGhosts out;
  out.lo.resize(traced.lo_layers.size());
  out.hi.resize(traced.hi_layers.size());
  std::vector<double> ghosts, scratch;
  for (int k = 0; k < g.dims(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (g.boundary(k) == AxisBoundary::periodic) continue;
    const std::size_t m = face_size(g, k);
    for (int end = 0; end < 2; ++end) {
      auto& dst = (end == 0 ? out.lo : out.hi)[ku];
      for (auto& a : dst) a.assign(m, 0.0);
      for (std::size_t at = 0; at < m; at += kLazyPiece) {
        const std::size_t count = std::min(kLazyPiece, m - at);
        ghosts.resize(3 * count);
        scratch.resize(4 * count);
        traced.ghosts(k, end, at, count, ghosts.data(), scratch.data());
        for (std::size_t c = 0; c < 3; ++c) std::copy_n(ghosts.data() + c * count, count, dst[c].data() + at);
      }
    }
  }
  return out;
}

EdgeCeiling EdgeBounds::ceiling_at(int k, int end, std::size_t face, std::size_t count, std::vector<double>& scratch,
                                   std::size_t slot) const {
  const auto ku = static_cast<std::size_t>(k);
  if (!lazy_ || stored(k)) return ceiling(end == 0 ? lo_[ku] : hi_[ku], face);
  if (scratch.size() < 4 * count * (slot + 1)) scratch.resize(4 * count * (slot + 1));
  double* p = scratch.data() + 4 * count * slot;
  compute_ceilings(k, end, face, count, p);
  return EdgeCeiling{{p, p + count, p + 2 * count}, p + 3 * count};
}

EdgeRise EdgeBounds::rise(int k, std::size_t face, std::size_t count, std::vector<double>& scratch, bool lo,
                          bool hi) const {
  if (!edge(k)) return {};
  if (lazy_ && scratch.size() < 8 * count) scratch.resize(8 * count);  // both ends at once: no pointer moves
  EdgeRise out;
  if (lo) out.lo = ceiling_at(k, 0, face, count, scratch, 0);
  if (hi) out.hi = ceiling_at(k, 1, face, count, scratch, 1);
  return out;
}

template EdgeGhosts EdgeBounds::traced_ghosts_of<double>(const Grid&, const double*,
                                                          std::vector<std::shared_ptr<const std::vector<double>>>,
                                                          std::vector<std::shared_ptr<const void>>) const;
template EdgeGhosts EdgeBounds::traced_ghosts_of<float>(const Grid&, const float*,
                                                         std::vector<std::shared_ptr<const std::vector<double>>>,
                                                         std::vector<std::shared_ptr<const void>>) const;
template EdgeGhosts EdgeBounds::ghosts_of<double>(const Grid&, const double*) const;
template EdgeGhosts EdgeBounds::ghosts_of<float>(const Grid&, const float*) const;
template void EdgeBounds::ghost_range<double>(const Grid&, const double*, std::size_t, std::size_t, double&,
                                              double&, std::vector<double>&) const;
template void EdgeBounds::ghost_range<float>(const Grid&, const float*, std::size_t, std::size_t, double&,
                                             double&, std::vector<double>&) const;

}  // namespace hjc::rt
