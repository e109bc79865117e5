#include "runtime/edge_bounds.hpp"

#include <algorithm>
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

std::size_t edge_bounds_doubles(const Grid& g, bool tubes_change, bool lazy) {
  if (lazy && !tubes_change) return 0;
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

void EdgeBounds::start(const Grid& g, TubeView l, const EdgeGhosts* l_ghosts, TubeView r, TubeView q) {
  if (lazy_) {
    if (l.values || (l_ghosts && !l_ghosts->empty()))
      throw std::logic_error("EdgeBounds: lazy ceilings need a constant terminal");
    r_ = r;
    q_ = q;
    l_ = l.value;
    return;
  }
  auto at = [](const TubeView& t, std::size_t i) { return tube_at(t, i); };
  for (int k = 0; k < g.dims(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (!edge(k)) continue;
    for (int end = 0; end < 2; ++end) {
      Face& f = end == 0 ? lo_[ku] : hi_[ku];
      const auto* given = l_ghosts && !l_ghosts->empty() ? &(end == 0 ? l_ghosts->lo : l_ghosts->hi)[ku] : nullptr;
      if (given && (*given)[0].size() != f.base.size()) given = nullptr;
      for_face_runs(g, k, end, [&](std::size_t fa, std::size_t e, std::size_t x, std::size_t count) {
        for (std::size_t j = 0; j < count; ++j) {
          const double le = at(l, e + j), ln = at(l, x + j);
          double lk[3];
          for (int c = 0; c < 3; ++c)
            lk[c] = given ? (*given)[static_cast<std::size_t>(c)][fa + j] : extrapolate(le, ln, static_cast<double>(c + 1));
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

}  // namespace

void EdgeBounds::compute_ceilings(int k, int end, std::size_t face, std::size_t count, double* out) const {
  const auto ku = static_cast<std::size_t>(k);
  const std::size_t n = n_[ku], s = s_[ku];
  const std::size_t ie = end == 0 ? 0 : n - 1, ix = end == 0 ? 1 : n - 2;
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

EdgeCeiling EdgeBounds::ceiling_at(int k, int end, std::size_t face, std::size_t count, std::vector<double>& scratch,
                                   std::size_t slot) const {
  const auto ku = static_cast<std::size_t>(k);
  if (!lazy_) return ceiling(end == 0 ? lo_[ku] : hi_[ku], face);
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

template EdgeGhosts EdgeBounds::ghosts_of<double>(const Grid&, const double*) const;
template EdgeGhosts EdgeBounds::ghosts_of<float>(const Grid&, const float*) const;
template void EdgeBounds::ghost_range<double>(const Grid&, const double*, std::size_t, std::size_t, double&,
                                              double&, std::vector<double>&) const;
template void EdgeBounds::ghost_range<float>(const Grid&, const float*, std::size_t, std::size_t, double&,
                                             double&, std::vector<double>&) const;

}  // namespace hjc::rt
