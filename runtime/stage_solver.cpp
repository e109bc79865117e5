// The driver: owns the loops over rows, the slabs and threads, the time grid,
// the evaluation of sources, the projection and the error checks. The
// numerics are the pure row kernels of derivatives/, hamiltonian,
// lax_friedrichs and tvd_rk.

#include "runtime/stage_solver.hpp"

#include "runtime/blocks.hpp"
#include "runtime/boundary.hpp"
#include "runtime/derivatives/eno2.hpp"
#include "runtime/derivatives/eno3.hpp"
#include "runtime/derivatives/upwind1.hpp"
#include "runtime/derivatives/weno5.hpp"
#include "runtime/edge_bounds.hpp"
#include "runtime/hamiltonian.hpp"
#include "runtime/interpolate.hpp"
#include "runtime/local_bounds.hpp"
#include "runtime/lax_friedrichs.hpp"
#include "runtime/memory.hpp"
#include "runtime/parallel.hpp"
#include "runtime/projection.hpp"
#include "runtime/sources.hpp"
#include "runtime/tvd_rk.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <thread>

namespace hjc::rt {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInfinity = std::numeric_limits<double>::infinity();

DerivativeRowKernel kernel_for(Scheme s) {
  switch (s) {
    case Scheme::upwind1: return &upwind1_row;
    case Scheme::eno2: return &eno2_row;
    case Scheme::eno3: return &eno3_row;
    case Scheme::weno5: return &weno5_row;
  }
  return &weno5_row;
}




struct StageState {
  std::size_t index = 0;
  const Stage* stage = nullptr;
  const Dynamics* dyn = nullptr;
  std::vector<Compiled> f0, G, D;
  Compiled r, q;
  bool coef_time_dependent = false;
  RowHamiltonian ham;
  std::vector<double> v, w1, w2;
  EdgeBounds edges;  // what the stage can claim beyond the grid's ends (ghost rule, bounds)
  double bound_lo = kNaN, bound_hi = kNaN;  // the step bounds so far (see step())
  bool tubes_static = false;                 // r and q constants or fixed fields: claims folded once
  double alpha_max[kMaxDims]{};  // global alpha per axis at alpha_time
  double rate = 0.0;             // CFL rate at alpha_time
  double local_rate = 0.0;       // max_x sum_i alpha_i(x) / dx_i
  double alpha_time = kNaN;
  std::vector<double> output_times;  // decreasing
  std::vector<Snapshot> outputs;
  // Local bounds (step()): the nodes the projection's bounds hold after the
  // last step and the nodes near them
  std::vector<std::uint8_t> binding, near;
  bool near_any = false;  // some node is near a binding node this step
};

class GroupSolver {
 public:
  GroupSolver(const Grid& grid, std::span<const Stage> group, const SolverSettings& settings)
      : grid_(grid), group_(group), settings_(settings) {}

  GroupResult solve();

 private:
  void compile_stage(StageState& s, std::size_t index);
  void evaluate_coefficients(StageState& s, double t);
  void build_hamiltonian(StageState& s);
  void update_alpha(StageState& s, double t, bool merge = false);
  const double* tube_values(Compiled& c, double t, std::size_t stage);
  void terminal(StageState& s);
  struct Projection {
    TubeView r, q;
    double lo = -kInfinity, hi = kInfinity;  // the step's bounds (see "Bounds" below)
    std::vector<std::size_t> first_nan;  // per slab: first NaN node before projecting, or npos
    std::vector<double> min, max;        // per slab: what this step's r, q bring into the bounds
  };
  /// Ghost ranges per slab (EdgeBounds::ghost_range of the stage's input).
  struct GhostRanges {
    std::vector<double> lo, hi;
  };
  void rk_stage(StageState& s, const double* in, double* out, double a, double b, double dt, double t,
                Projection* proj = nullptr, GhostRanges* ghosts = nullptr);
  void step(StageState& s, double t, double dt, double t_new);
  template <class F>
  void for_slabs(F&& f);

  const Grid& grid_;
  std::span<const Stage> group_;
  const SolverSettings& settings_;
  std::vector<StageState> states_;
  std::optional<ThreadPool> pool_;
  std::vector<Slab> slabs_;
  std::vector<BlockScratch> scratch_;
  BlockPlan blocks_;
  std::size_t layers_ = 0;
  DerivativeRowKernel kernel_ = nullptr;
};

// The largest stage index a source reads (stage_value leaves), if any.

template <class F>
void GroupSolver::for_slabs(F&& f) {
  const std::function<void(std::size_t, std::size_t)> job = [&](std::size_t k, std::size_t w) { f(slabs_[k], w); };
  pool_->run(slabs_.size(), job);
}




void GroupSolver::evaluate_coefficients(StageState& s, double t) {
  if (!s.coef_time_dependent) return;
  for (auto& c : s.f0) evaluate_source(c, grid_, t, s.index);
  for (auto& c : s.G) evaluate_source(c, grid_, t, s.index);
  for (auto& c : s.D) evaluate_source(c, grid_, t, s.index);
}

void GroupSolver::compile_stage(StageState& s, std::size_t index) {
  const Stage& st = group_[index];
  const Dynamics& d = *st.dynamics;
  s.index = index;
  s.stage = &st;
  s.dyn = &d;
  for (std::size_t i = 0; i < d.n; ++i) s.f0.push_back(compile_source(d.f0[i], grid_, index, fmt::format("f0[{}]", i), true));
  for (std::size_t i = 0; i < d.n; ++i)
    for (std::size_t j = 0; j < d.nu; ++j)
      s.G.push_back(compile_source(d.G[i * d.nu + j], grid_, index, fmt::format("G[{}][{}]", i, j), true));
  for (std::size_t i = 0; i < d.n; ++i)
    for (std::size_t j = 0; j < d.nd; ++j)
      s.D.push_back(compile_source(d.D[i * d.nd + j], grid_, index, fmt::format("D[{}][{}]", i, j), true));
  s.r = compile_source(st.target, grid_, index, "target r", false);
  s.q = compile_source(st.constraint, grid_, index, "constraint q", false);
  auto fixed = [](const Compiled& c) { return c.kind == Source::Kind::constant || c.kind == Source::Kind::field; };
  s.tubes_static = fixed(s.r) && fixed(s.q);
  for (const auto* v : {&s.f0, &s.G, &s.D})
    for (const auto& c : *v) s.coef_time_dependent |= c.kind == Source::Kind::time_field;
  build_hamiltonian(s);

  const std::size_t n = grid_.size();
  s.v.assign(n, 0.0);
  s.w1.assign(n, 0.0);
  if (settings_.rk_order >= 2) s.w2.assign(n, 0.0);
  s.edges = EdgeBounds(grid_, !s.tubes_static);

  s.output_times = st.output_times;
  std::sort(s.output_times.begin(), s.output_times.end(), std::greater<>());
  s.output_times.erase(std::unique(s.output_times.begin(), s.output_times.end()), s.output_times.end());
}

void GroupSolver::build_hamiltonian(StageState& s) {
  const Dynamics& d = *s.dyn;
  RowHamiltonian& h = s.ham;
  h.dims = grid_.dims();
  auto view = [](const Compiled& c) {
    CoefView v;
    v.data = c.constant() ? nullptr : c.data;
    v.value = c.value;
    return v;
  };
  auto nonzero = [](const Compiled& c) { return !(c.constant() && c.value == 0.0); };
  for (std::size_t i = 0; i < d.n; ++i)
    if (nonzero(s.f0[i])) h.drift.push_back({static_cast<int>(i), view(s.f0[i])});
  auto factors = [&](const InputSet& set, const std::vector<Compiled>& coef, std::size_t m,
                     std::vector<FactorTerms>& out) {
    for (const SetFactor& f : set.factors) {
      FactorTerms ft;
      ft.set = f;
      ft.columns.resize(f.dim());
      for (std::size_t c = 0; c < f.dim(); ++c)
        for (std::size_t i = 0; i < d.n; ++i) {
          const Compiled& g = coef[i * m + f.offset + c];
          if (nonzero(g)) ft.columns[c].push_back({static_cast<int>(i), view(g)});
        }
      out.push_back(std::move(ft));
    }
  };
  factors(d.U, s.G, d.nu, h.control);
  factors(d.Dset, s.D, d.nd, h.disturbance);
  // the dissipation bound gathers at most kMaxBoundTerms entries per state and set
  for (const auto* set : {&h.control, &h.disturbance})
    for (int i = 0; i < h.dims; ++i) {
      std::size_t m = 0;
      for (const FactorTerms& f : *set)
        for (const auto& col : f.columns)
          for (const CoefTerm& t : col) m += t.dim == i ? 1 : 0;
      if (m > kMaxBoundTerms)
        throw SolveError(s.index, fmt::format("stage {}: state {} has {} nonzero input coefficients in one set; at "
                                              "most {} are supported",
                                              s.index, i, m, kMaxBoundTerms));
    }
}

// Global alpha per axis and the CFL rate max_x sum_i alpha_i(x) / dx_i, from
// the coefficients at time t (once per stage when they do not depend on t).
// merge: take the maximum with what is there (probes of a step's interval
// for time-dependent coefficients).
void GroupSolver::update_alpha(StageState& s, double t, bool merge) {
  if (!merge && !s.coef_time_dependent && !std::isnan(s.alpha_time)) return;
  if (!merge && s.coef_time_dependent && s.alpha_time == t) return;
  evaluate_coefficients(s, t);
  const int d = grid_.dims();
  struct Partial {
    double amax[kMaxDims]{};
    double rate = 0.0;
  };
  std::vector<Partial> part(slabs_.size());
  for_slabs([&](const Slab& slab, std::size_t w) {
    BlockScratch& sc = scratch_[w];
    Partial& pt = part[static_cast<std::size_t>(&slab - slabs_.data())];
    double* sum = sc.hhat;
    const std::size_t len = blocks_.len;
    for (std::size_t blk = slab.begin * blocks_.per_layer; blk < slab.end * blocks_.per_layer; ++blk) {
      const std::size_t off = blk * len;
      std::fill(sum, sum + len, 0.0);
      for (int k = 0; k < d; ++k) {
        alpha_row(s.ham, k, off, len, sc.alpha, sc.ham);
        const double inv = 1.0 / grid_.spacing(k);
        double m = pt.amax[k];
        for (std::size_t j = 0; j < len; ++j) {
          m = std::max(m, sc.alpha[j]);
          sum[j] += sc.alpha[j] * inv;
        }
        pt.amax[k] = m;
      }
      double r = pt.rate;
      for (std::size_t j = 0; j < len; ++j) r = std::max(r, sum[j]);
      pt.rate = r;
    }
  });
  if (!merge) {
    for (int k = 0; k < d; ++k) s.alpha_max[k] = 0.0;
    s.local_rate = 0.0;
    s.alpha_time = t;
  }
  for (const Partial& pt : part) {
    for (int k = 0; k < d; ++k) s.alpha_max[k] = std::max(s.alpha_max[k], pt.amax[k]);
    s.local_rate = std::max(s.local_rate, pt.rate);
  }
  if (settings_.dissipation == Dissipation::global_lf) {
    double rate = 0.0;
    for (int k = 0; k < d; ++k) rate += s.alpha_max[k] / grid_.spacing(k);
    s.rate = rate;
  } else {
    s.rate = s.local_rate;
  }
}

// The values of a tube (or terminal) source at time t over the grid;
// nullptr for a constant (its value is c.value).
const double* GroupSolver::tube_values(Compiled& c, double t, std::size_t stage) {
  switch (c.kind) {
    case Source::Kind::constant: return nullptr;
    case Source::Kind::field: return c.data;
    case Source::Kind::time_field: evaluate_source(c, grid_, t, stage); return c.data;
    case Source::Kind::stage_value: return states_[c.stage].v.data();
    case Source::Kind::min_of:
    case Source::Kind::max_of: {
      const bool is_min = c.kind == Source::Kind::min_of;
      const std::size_t n = c.buffer.size();
      double* __restrict out = c.buffer.data();
      for (std::size_t k = 0; k < c.args.size(); ++k) {
        const double* __restrict a = tube_values(c.args[k], t, stage);
        const double v = c.args[k].value;
        if (k == 0) {
          if (a) std::copy(a, a + n, out);
          else std::fill(out, out + n, v);
        } else if (is_min) {
          if (a) for (std::size_t i = 0; i < n; ++i) out[i] = std::min(out[i], a[i]);
          else for (std::size_t i = 0; i < n; ++i) out[i] = std::min(out[i], v);
        } else {
          if (a) for (std::size_t i = 0; i < n; ++i) out[i] = std::max(out[i], a[i]);
          else for (std::size_t i = 0; i < n; ++i) out[i] = std::max(out[i], v);
        }
      }
      return out;
    }
    case Source::Kind::stage_field: {
      std::vector<std::span<const double>> vals;
      for (std::size_t r : c.reads) vals.emplace_back(states_[r].v);
      c.stage_callback(t, vals, c.buffer);
      for (std::size_t i = 0; i < c.buffer.size(); ++i)
        if (std::isnan(c.buffer[i]))
          throw SolveError(stage, fmt::format("stage {}: {} is NaN at t={} at node {} {}", stage, c.name, t, i,
                                              where(grid_, i)));
      return c.data;
    }
  }
  return nullptr;
}

void GroupSolver::terminal(StageState& s) {
  const Stage& st = *s.stage;
  const double t1 = st.t1;
  const std::size_t n = grid_.size();
  const double* r = tube_values(s.r, t1, s.index);
  const double* q = tube_values(s.q, t1, s.index);
  Compiled l = compile_source(st.terminal, grid_, s.index, "terminal l", false);
  const double* lv = tube_values(l, t1, s.index);
  for (std::size_t i = 0; i < n; ++i) {
    const double li = lv ? lv[i] : l.value;
    const double ri = r ? r[i] : s.r.value;
    const double qi = q ? q[i] : s.q.value;
    s.v[i] = std::min(qi, std::max(ri, li));
  }
  const TubeView rv{r, s.r.value}, qv{q, s.q.value};
  s.edges.start(grid_, TubeView{lv, l.value}, st.terminal_ghosts.get(), rv, qv);
  s.bound_lo = kInfinity;
  s.bound_hi = -kInfinity;
  extend_range(s.v.data(), n, s.bound_lo, s.bound_hi);
  if (s.tubes_static) fold_claims(rv, qv, n, s.bound_lo, s.bound_hi);  // every step would claim the same
  if (st.terminal_bounds) {  // the step bounds of the stage whose value l is (Corollary 1: a split changes nothing)
    s.bound_lo = std::min(s.bound_lo, st.terminal_bounds->lo);
    s.bound_hi = std::max(s.bound_hi, st.terminal_bounds->hi);
  }
  if (settings_.local_bounds) {
    s.binding.assign(n, 0);
    s.near.assign(n, 0);
    mark_binding(s.v.data(), n, rv, qv, s.binding.data());
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(s.v[i]))
      throw SolveError(s.index,
                       fmt::format("stage {} ('{}'): the terminal value min(q, max(r, l)) is {} at node {} {}: the "
                                   "value must be finite everywhere (at least one of l, r, q finite there)",
                                   s.index, st.name, s.v[i], i, where(grid_, i)));
}

// out = a v + b (in + dt Hhat(in, t)) over the whole grid.
// With `proj` (the last RK stage of a step), each block is NaN-checked and
// projected right after it is computed, while it is still in cache.
void GroupSolver::rk_stage(StageState& s, const double* in, double* out, double a, double b, double dt, double t,
                           Projection* proj, GhostRanges* ghosts) {
  evaluate_coefficients(s, t);
  const int d = grid_.dims();
  const bool local = settings_.dissipation == Dissipation::local_lf;
  const double* v0 = s.v.data();
  double inv_dx[kMaxDims];
  for (int k = 0; k < d; ++k) inv_dx[k] = 1.0 / grid_.spacing(k);
  const bool weno = settings_.scheme == Scheme::weno5;
  for_slabs([&](const Slab& slab, std::size_t w) {
    BlockScratch& sc = scratch_[w];
    sc.beta_for = static_cast<std::size_t>(-1);  // kept weights never cross a slab or an RK stage
    if (ghosts) {
      const auto si = static_cast<std::size_t>(&slab - slabs_.data());
      s.edges.ghost_range(grid_, in, slab.begin, slab.end, ghosts->lo[si], ghosts->hi[si]);
    }
    const std::size_t len = blocks_.len;
    for (std::size_t blk = slab.begin * blocks_.per_layer; blk < slab.end * blocks_.per_layer; ++blk) {
      const std::size_t off = blk * len;
      const MultiIndex m = grid_.multi(off);
      const double* vin = in + off;
      // axes k <= m: whole blocks at offsets +-r stride(k)
      for (int k = 0; k <= blocks_.m; ++k) {
        const std::size_t ik = m[static_cast<std::size_t>(k)];
        const StencilRows rows =
            stencil_rows_along(vin, ik, grid_.extent(k), grid_.stride(k), len, grid_.boundary(k), sc.ghosts,
                               s.edges.rise(k, face_index(grid_, k, off)));
        if (k == blocks_.m && weno) {
          // consecutive blocks are consecutive rows of axis m: D+ here and D-
          // in the next block share the left weights of the next row
          if (sc.beta_for == blk) {
            for (int c = 0; c < 3; ++c) std::swap(sc.beta_cur[c], sc.beta_next[c]);
          } else {
            weno5_left_betas(rows, 0, len, inv_dx[k], sc.beta_cur[0], sc.beta_cur[1], sc.beta_cur[2]);
          }
          weno5_left_betas(rows, 1, len, inv_dx[k], sc.beta_next[0], sc.beta_next[1], sc.beta_next[2]);
          weno5_from_betas(rows, len, inv_dx[k], sc.beta_cur, sc.beta_next, sc.left[k], sc.right[k]);
          sc.beta_for = ik + 1 < grid_.extent(k) ? blk + 1 : static_cast<std::size_t>(-1);
          continue;
        }
        kernel_(rows, len, inv_dx[k], sc.left[k], sc.right[k]);
      }
      // axes k > m: a padded copy of the block, one kernel call, compaction
      for (int k = blocks_.m + 1; k < d; ++k) {
        const std::size_t outer = blocks_.outer[k], nk = grid_.extent(k), inner = grid_.stride(k);
        const std::size_t chunk = nk * inner, pchunk = (nk + 2 * kGhostWidth) * inner;
        fill_padded_axis(vin, outer, nk, inner, grid_.boundary(k), sc.pad_in, s.edges.rise(k, face_index(grid_, k, off)));
        if (settings_.scheme == Scheme::weno5) {  // writes the compact layout itself
          weno5_strided(sc.pad_in + kGhostWidth * inner, outer, chunk, pchunk, inner, inv_dx[k], sc.left[k],
                        sc.right[k], sc.weno);
          continue;
        }
        const std::size_t n = outer * pchunk - 2 * kGhostWidth * inner;
        StencilRows rows{};
        for (int r = 0; r < 7; ++r) rows.row[r] = sc.pad_in + static_cast<std::size_t>(r) * inner;
        kernel_(rows, n, inv_dx[k], sc.pad_left, sc.pad_right);
        for (std::size_t o = 0; o < outer; ++o) {
          std::copy(sc.pad_left + o * pchunk, sc.pad_left + o * pchunk + chunk, sc.left[k] + o * chunk);
          std::copy(sc.pad_right + o * pchunk, sc.pad_right + o * pchunk + chunk, sc.right[k] + o * chunk);
        }
      }
      for (int k = 0; k < d; ++k) central_costate(sc.p[k], sc.left[k], sc.right[k], len);
      hamiltonian_row(s.ham, off, len, sc.p, sc.hhat, sc.ham);
      for (int k = 0; k < d; ++k) {
        if (local) {
          alpha_row(s.ham, k, off, len, sc.alpha, sc.ham);
          lax_friedrichs_add_local(sc.hhat, sc.alpha, sc.left[k], sc.right[k], len);
        } else if (s.alpha_max[k] != 0.0) {
          lax_friedrichs_add_global(sc.hhat, s.alpha_max[k], sc.left[k], sc.right[k], len);
        }
      }
      rk_combine(out + off, a, v0 + off, b, vin, dt, sc.hhat, len);
      if (proj != nullptr) {
        double* o = out + off;
        std::size_t& first = proj->first_nan[static_cast<std::size_t>(&slab - slabs_.data())];
        if (any_nan(o, len) && first == static_cast<std::size_t>(-1))
          for (std::size_t j = 0; j < len; ++j)
            if (std::isnan(o[j])) {
              first = off + j;
              break;
            }
        TubeView r = proj->r, q = proj->q;
        if (r.values) r.values += off;
        if (q.values) q.values += off;
        clip_to_range(o, len, proj->lo, proj->hi);
        if (s.near_any) {
          const std::uint8_t* near = s.near.data() + off;
          if (std::any_of(near, near + len, [](std::uint8_t x) { return x != 0; })) {
            // scratch free by now: hhat (combined), p (H evaluated)
            double c[kMaxDims];
            for (int k = 0; k < d; ++k) c[k] = s.alpha_max[k] * dt * inv_dx[k];
            clip_to_reach(grid_, blocks_.m, v0, off, len, c, near, o, sc.hhat, sc.p[0]);
          }
        }
        if (!s.tubes_static) {
          const auto si = static_cast<std::size_t>(&slab - slabs_.data());
          fold_claims(r, q, len, proj->min[si], proj->max[si]);
        }
        gra_project(o, len, r, q);
        if (!s.binding.empty()) mark_binding(o, len, r, q, s.binding.data() + off);
      }
    }
  });
}

// One time step t -> t_new = t - dt of stage s: the RK stages, the last one
// fused with the NaN check and the projection with r, q at t_new (tubes that
// read earlier stages of the group see them already at t_new).
void GroupSolver::step(StageState& s, double t, double dt, double t_new) {
  const RkScheme rk = tvd_rk(settings_.rk_order);
  // buffers: stage 1 v -> w1, stage 2 w1 -> w2, stage 3 w2 -> w1; the result
  // is swapped into v.
  double* bufs[2] = {s.w1.data(), s.w2.empty() ? nullptr : s.w2.data()};
  const double* in = s.v.data();
  int outbuf = 0;
  Projection proj;
  // Bounds (the maximum principle). H(x, 0) = 0, so constants solve the
  // equation and, by comparison, a step cannot take V above the supremum of
  // its values nor below their infimum; the projection then moves V only to
  // min(q, r) from above and to q from below. So V stays within
  //   [min(v(t1), q so far, falling ghosts), max(v(t1), min(r, q) so far, rising ghosts)],
  // the ghosts (boundary.hpp) standing for the values beyond the edges;
  // a ghost counts only where it leaves its edge value, so the bounds come
  // from the data and the edges, never from a node's own overshoot.
  // WENO5 and ENO overshoot them near the projection's kinks; clipping to
  // them can only bring a value closer to the exact one. A monotone scheme
  // (upwind1 under the CFL condition) never leaves them.
  // The ghosts of v are found by the slabs during the first RK stage (no
  // pass of their own), or here when that stage is also the last.
  GhostRanges ghosts{std::vector<double>(slabs_.size(), kInfinity), std::vector<double>(slabs_.size(), -kInfinity)};
  auto fold_ghost_ranges = [&] {
    s.bound_lo = std::min(s.bound_lo, *std::min_element(ghosts.lo.begin(), ghosts.lo.end()));
    s.bound_hi = std::max(s.bound_hi, *std::max_element(ghosts.hi.begin(), ghosts.hi.end()));
  };
  if (rk.stages == 1) {
    s.edges.ghost_range(grid_, s.v.data(), 0, layers_, ghosts.lo[0], ghosts.hi[0]);
    fold_ghost_ranges();
  }
  proj.min.assign(slabs_.size(), kInfinity);
  proj.max.assign(slabs_.size(), -kInfinity);
  // Local bounds (local_bounds.hpp). The step bounds are global: they do not
  // see a new local maximum that a reconstruction across a kink of the
  // projection creates below the global maximum (in a lane narrower than a
  // stencil, V grew above every neighbour step after step). So within
  // kLocalRadius nodes of a node that the target or the constraint set
  // after the last step (v == r or v == q), the step moves V no further
  // than it can reach: sum_k alpha_k dt / dx_k times the rise (fall) to the
  // neighbours along axis k (clip_to_reach, in the last RK stage). Both
  // masks depend only on the state.
  if (!s.binding.empty()) {
    std::vector<std::size_t> count(slabs_.size(), 0);
    for_slabs([&](const Slab& slab, std::size_t w) {
      count[static_cast<std::size_t>(&slab - slabs_.data())] = near_binding(
          grid_, s.binding.data(), s.near.data(), kLocalRadius, slab.begin, slab.end, scratch_[w].layer_mask);
    });
    s.near_any = std::any_of(count.begin(), count.end(), [](std::size_t c) { return c != 0; });
  }
  for (int k = 0; k < rk.stages; ++k) {
    const RkStage& st = rk.stage[k];
    double* out = bufs[outbuf];
    const bool last = k + 1 == rk.stages;
    if (last) {
      proj.lo = s.bound_lo;
      proj.hi = s.bound_hi;
      proj.r = TubeView{tube_values(s.r, t_new, s.index), s.r.value};
      proj.q = TubeView{tube_values(s.q, t_new, s.index), s.q.value};
      proj.first_nan.assign(slabs_.size(), static_cast<std::size_t>(-1));
    }
    const bool find_ghosts = k == 0 && !last;
    rk_stage(s, in, out, st.a, st.b, dt, t - st.c * dt, last ? &proj : nullptr, find_ghosts ? &ghosts : nullptr);
    if (find_ghosts) fold_ghost_ranges();
    in = out;
    outbuf ^= 1;
  }
  // `in` holds the result
  if (in == s.w1.data()) {
    s.v.swap(s.w1);
  } else {
    s.v.swap(s.w2);
  }
  if (!s.tubes_static) {
    s.edges.absorb(grid_, proj.r, proj.q);
    s.bound_lo = std::min(s.bound_lo, *std::min_element(proj.min.begin(), proj.min.end()));
    s.bound_hi = std::max(s.bound_hi, *std::max_element(proj.max.begin(), proj.max.end()));
  }
  for (std::size_t at : proj.first_nan)
    if (at != static_cast<std::size_t>(-1))
      throw SolveError(s.index, fmt::format("stage {} ('{}'): the value became NaN at t={} (first at node {} {}); "
                                            "check the coefficients and the CFL number",
                                            s.index, s.stage->name, t_new, at, where(grid_, at)));
}

GroupResult GroupSolver::solve() {
  const auto start = std::chrono::steady_clock::now();
  validate_group(grid_, group_, settings_);
  const std::uint64_t need = estimate_memory_bytes(grid_, group_, settings_);
  const std::uint64_t limit = memory_limit(settings_.max_memory_bytes);
  if (limit != 0 && need > limit) throw SolveError(0, memory_refusal(need, limit, grid_.size()));

  const int d = grid_.dims();
  blocks_ = BlockPlan(grid_);
  layers_ = d == 1 ? 1 : grid_.extent(0);
  kernel_ = kernel_for(settings_.scheme);
  const auto threads = settings_.threads > 0 ? static_cast<std::size_t>(settings_.threads)
                                             : std::max<std::size_t>(1, std::thread::hardware_concurrency());
  pool_.emplace(threads);
  slabs_ = make_slabs(layers_, threads, kGhostWidth);
  scratch_.reserve(pool_->size());
  for (std::size_t w = 0; w < pool_->size(); ++w) scratch_.emplace_back(d, blocks_);

  states_.resize(group_.size());
  for (std::size_t k = 0; k < group_.size(); ++k) compile_stage(states_[k], k);

  const double t0 = group_[0].t0, t1 = group_[0].t1;
  // landmarks: every output time below t1, and t0; decreasing
  std::vector<double> marks{t0};
  for (const auto& s : states_)
    for (double to : s.output_times)
      if (to < t1) marks.push_back(to);
  std::sort(marks.begin(), marks.end(), std::greater<>());
  marks.erase(std::unique(marks.begin(), marks.end()), marks.end());

  auto snapshot = [&](StageState& s, double t) {
    if (std::find(s.output_times.begin(), s.output_times.end(), t) != s.output_times.end())
      s.outputs.push_back(Snapshot{t, s.v});
  };

  for (auto& s : states_) {
    terminal(s);
    snapshot(s, t1);
  }

  double t = t1;
  std::size_t steps = 0;
  std::size_t mark = 0;
  while (t > t0) {
    while (marks[mark] >= t) ++mark;
    const double next = marks[mark];
    double dt_cfl = std::numeric_limits<double>::infinity();
    for (auto& s : states_) {
      update_alpha(s, t);
      dt_cfl = std::min(dt_cfl, cfl_step(settings_.cfl, s.rate));
    }
    // Time-dependent coefficients: the bounds must hold over the whole step,
    // so probe its middle and end too and take the maxima (the step can only
    // shrink, so the probed interval covers it).
    bool probed = false;
    for (auto& s : states_)
      if (s.coef_time_dependent) {
        const double probe = std::min(dt_cfl, t - marks[mark]);
        update_alpha(s, t - 0.5 * probe, true);
        update_alpha(s, t - probe, true);
        probed = true;
      }
    if (probed) {
      dt_cfl = std::numeric_limits<double>::infinity();
      for (auto& s : states_) dt_cfl = std::min(dt_cfl, cfl_step(settings_.cfl, s.rate));
    }
    const double remaining = t - next;
    double dt, t_new;
    if (remaining <= dt_cfl * (1.0 + 1e-9)) {
      dt = remaining;
      t_new = next;
    } else {
      dt = dt_cfl;
      t_new = t - dt;
    }
    for (auto& s : states_) {
      step(s, t, dt, t_new);
    }
    t = t_new;
    ++steps;
    for (auto& s : states_) {
      snapshot(s, t);
      if (settings_.progress) settings_.progress(s.index, t, steps);
    }
  }

  GroupResult res;
  res.steps = steps;
  res.rk_stages = static_cast<std::size_t>(settings_.rk_order);
  res.memory_bytes = need;
  for (auto& s : states_) {
    StageResult sr;
    sr.steps = steps;
    sr.outputs = std::move(s.outputs);
    sr.edge_ghosts = s.edges.ghosts_of(grid_, s.v.data());
    sr.step_bounds = StepBounds{s.bound_lo, s.bound_hi};
    sr.value_t0 = std::move(s.v);
    res.stages.push_back(std::move(sr));
  }
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}


}  // namespace


GroupResult solve_group(const Grid& grid, std::span<const Stage> group, const SolverSettings& settings) {
  GroupSolver solver(grid, group, settings);
  return solver.solve();
}

GroupResult solve_stage(const Grid& grid, const Stage& stage, const SolverSettings& settings) {
  return solve_group(grid, std::span<const Stage>(&stage, 1), settings);
}


}  // namespace hjc::rt
