// The driver's time loop: landmarks, the CFL step, each step's RK stages
// over the blocks of every slab (threads), and the end of a step (NaN check,
// bounds, projection). The setup is in group_setup.cpp; the numerics are the
// pure kernels of derivatives/, hamiltonian, lax_friedrichs, tvd_rk,
// projection and local_bounds.

#include "runtime/stage_solver.hpp"

#include "runtime/boundary.hpp"
#include "runtime/derivatives/weno5.hpp"
#include "runtime/group_solver.hpp"

#include "runtime/convergence.hpp"
#include "runtime/lax_friedrichs.hpp"
#include "runtime/local_bounds.hpp"
#include "runtime/tvd_rk.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <type_traits>

namespace hjc::rt {
namespace detail {

// The two one-sided derivatives of `in` along every axis for the block at
// `off` (block number blk), in the form the block loop reads them: the
// central costate into sc.p, the jump right - left into sc.right
// (sides_to_central), each axis right after its kernel, while its sides
// are still in the L1 cache.
template <class T>
void GroupSolver<T>::block_derivatives(StageState& s, BlockScratch& sc, const T* in, std::size_t blk,
                                       std::size_t off, const T* inv_dx) {
  const int d = grid_.dims();
  const std::size_t len = blocks_.len;
  const MultiIndex m = grid_.multi(off);
  const T* vin = in + off;
  // axes k <= m: whole blocks at offsets +-r stride(k)
  for (int k = 0; k <= blocks_.m; ++k) {
    const std::size_t ik = m[static_cast<std::size_t>(k)], nk = grid_.extent(k);
    StencilRowsT<T> rows;
    // the ceilings beyond an end that the block's stencil reaches past
    // (none on axis m where the ghost rows are kept from the block before)
    const bool kept_m = k == blocks_.m && grid_.boundary(k) != AxisBoundary::periodic && nk > 2 * kGhostWidth;
    const std::size_t lo_for = blk - ik, hi_for = blk + (nk - 1 - ik);  // axis m: the blocks at i_m = 0, n - 1
    const bool need_lo = ik < kGhostWidth && !(kept_m && sc.m_ghosts_lo_for == lo_for);
    const bool need_hi = ik + kGhostWidth >= nk && !(kept_m && sc.m_ghosts_hi_for == hi_for);
    const EdgeRise rise = need_lo || need_hi
                              ? s.edges.rise(k, face_index(grid_, k, off), len, sc.edge_caps, need_lo, need_hi)
                              : EdgeRise{};
    if (kept_m) {
      // consecutive blocks are consecutive rows of axis m: the ghost rows
      // beyond an end are the same for the three blocks next to it
      const bool lo_kept = ik < kGhostWidth && sc.m_ghosts_lo_for == lo_for;
      const bool hi_kept = ik + kGhostWidth >= nk && sc.m_ghosts_hi_for == hi_for;
      rows = stencil_rows_along_kept(vin, ik, nk, grid_.stride(k), len, grid_.boundary(k), sc.m_ghosts, rise,
                                     lo_kept, hi_kept);
      if (ik < kGhostWidth) sc.m_ghosts_lo_for = lo_for;
      if (ik + kGhostWidth >= nk) sc.m_ghosts_hi_for = hi_for;
    } else {
      rows = stencil_rows_along(vin, ik, nk, grid_.stride(k), len, grid_.boundary(k), sc.ghosts, rise);
    }
    if (k == blocks_.m && settings_.scheme == Scheme::weno5) {
      // consecutive blocks are consecutive rows of axis m: D+ here and D-
      // in the next block share the left weights of the next row
      if (sc.beta_for == blk) {
        for (int c = 0; c < 3; ++c) std::swap(sc.beta_cur[c], sc.beta_next[c]);
      } else {
        weno5_left_betas(rows, 0, len, inv_dx[k], sc.beta_cur[0], sc.beta_cur[1], sc.beta_cur[2]);
      }
      weno5_left_betas(rows, 1, len, inv_dx[k], sc.beta_next[0], sc.beta_next[1], sc.beta_next[2]);
      weno5_from_betas(rows, len, inv_dx[k], sc.beta_cur, sc.beta_next, sc.left[k], sc.right[k]);
      sides_to_central(sc.p[k], sc.left[k], sc.right[k], len);
      sc.beta_for = ik + 1 < grid_.extent(k) ? blk + 1 : static_cast<std::size_t>(-1);
      continue;
    }
    kernel_(rows, len, inv_dx[k], sc.left[k], sc.right[k]);
    sides_to_central(sc.p[k], sc.left[k], sc.right[k], len);
  }
  // axes k > m: a padded copy of the block, one kernel call, compaction
  for (int k = blocks_.m + 1; k < d; ++k) {
    const std::size_t outer = blocks_.outer[k], nk = grid_.extent(k), inner = grid_.stride(k);
    const std::size_t chunk = nk * inner, pchunk = (nk + 2 * kGhostWidth) * inner;
    fill_padded_axis(vin, outer, nk, inner, grid_.boundary(k), sc.pad_in,
                     s.edges.rise(k, face_index(grid_, k, off), outer * inner, sc.edge_caps));
    if (settings_.scheme == Scheme::weno5) {  // writes the compact layout itself
      weno5_strided<T, true>(sc.pad_in + kGhostWidth * inner, outer, chunk, pchunk, inner, inv_dx[k], sc.p[k],
                             sc.right[k], sc.weno, sc.pad_left, sc.pad_right);
      continue;
    }
    const std::size_t n = outer * pchunk - 2 * kGhostWidth * inner;
    StencilRowsT<T> rows{};
    for (int r = 0; r < 7; ++r) rows.row[r] = sc.pad_in + static_cast<std::size_t>(r) * inner;
    kernel_(rows, n, inv_dx[k], sc.pad_left, sc.pad_right);
    for (std::size_t o = 0; o < outer; ++o) {
      std::copy(sc.pad_left + o * pchunk, sc.pad_left + o * pchunk + chunk, sc.left[k] + o * chunk);
      std::copy(sc.pad_right + o * pchunk, sc.pad_right + o * pchunk + chunk, sc.right[k] + o * chunk);
    }
    sides_to_central(sc.p[k], sc.left[k], sc.right[k], len);
  }
}

// The end of a step for the block at `off` of slab si, o = its new values:
// the NaN check, the step bounds, the local bounds, the projection with r, q
// at the new time, and the binding mark. A float solver combines its last
// RK stage and finishes it in double (O = double), with the tubes rounded
// to float, and stores the result in float afterwards: whether the
// projection holds a node (v == q, where the local bounds act) then
// depends on what the step did, not on the rounding of a step smaller
// than V's float resolution (which left V at q, marked, where in double it
// drifted below). Against double: drone max |dV| 7.2e-3 -> 4.7e-3, RMS
// 1.2e-4 -> 7.8e-5; Counter-Example 1 RMS 1.7e-5 -> 9.7e-6; no slower.
template <class T>
template <class O>
void GroupSolver<T>::finish_block(StageState& s, BlockScratch& sc, Projection& proj, std::size_t si,
                                  std::size_t w, std::size_t off, O* o, double dt, const double* inv_dx) {
  const std::size_t len = blocks_.len;
  std::size_t& first = proj.first_nan[si];  // the smallest: blocks may come in any order
  if (off < first && any_nan(o, len))
    for (std::size_t j = 0; j < len; ++j)
      if (std::isnan(o[j])) {
        first = off + j;
        break;
      }
  double* spread = tube_scratch_.empty() ? nullptr : tube_scratch_[w].data();  // a sub field's block
  const TubeView r = tube_block(proj.r, off, len, spread);
  const TubeView q = tube_block(proj.q, off, len, spread ? spread + len : nullptr);
  // the step bounds' clip, then the local bounds where some node is near a
  // binding one; the step bounds, the projection and the mark are one pass
  // (finish_values) unless the local bounds come between them
  bool clipped = false;
  if (s.near_any) {
    const std::uint8_t* near = s.near.data() + off;
    if (std::any_of(near, near + len, [](std::uint8_t x) { return x != 0; })) {
      clip_to_range(o, len, proj.lo, proj.hi);
      clipped = true;
      // scratch free by now: hhat (combined), p (H evaluated)
      double c[kMaxDims];
      for (int k = 0; k < grid_.dims(); ++k) c[k] = s.alpha_max[k] * dt * inv_dx[k];
      clip_to_reach(grid_, blocks_.m, s.v.data(), off, len, c, near, o, sc.hhat, sc.p[0]);
    }
  }
  if (!s.tubes_static) fold_claims(r, q, len, proj.min[si], proj.max[si]);  // reads the tubes only
  std::uint8_t* binding = s.binding.empty() ? nullptr : s.binding.data() + off;
  if (finish_values<O, T>(o, len, !clipped, proj.lo, proj.hi, r, q, binding)) s.binding_changed[si] = 1;
}

// out = a v + b (in + dt Hhat(in, t)) over the whole grid.
// With `proj` (the last RK stage of a step), each block is finished
// (finish_block) right after it is computed, while it is still in cache.
template <class T>
void GroupSolver<T>::rk_stage(StageState& s, const T* in, T* out, double a, double b, double dt, double t,
                              Projection* proj, GhostRanges* ghosts, bool near) {
  evaluate_coefficients(s, t);
  const int d = grid_.dims();
  const bool local = settings_.dissipation == Dissipation::local_lf;
  const T* v0 = s.v.data();
  double inv_dx[kMaxDims];
  T inv_dx_t[kMaxDims];  // the kernels' (inv_dx itself for the local bounds' reach)
  for (int k = 0; k < d; ++k) {
    inv_dx[k] = 1.0 / grid_.spacing(k);
    inv_dx_t[k] = static_cast<T>(inv_dx[k]);
  }
  // Before a slab's first block: its ghost ranges and near mask
  auto prework = [&](const Slab& slab, std::size_t si, std::size_t w) {
    if (ghosts)
      s.edges.ghost_range(grid_, in, slab.begin, slab.end, ghosts->lo[si], ghosts->hi[si], scratch_[w].edge_caps);
    if (near) near_of_slab(s, slab, si, w);
  };
  // The blocks of layers [begin, end) of slab si on worker w for which
  // `take(off)` holds; `poll`: worker 0 (the thread that talks to MPI) lets
  // a pending exchange progress between blocks
  auto layers = [&](std::size_t begin, std::size_t end, std::size_t si, std::size_t w, bool poll, auto&& take) {
    if (begin >= end) return;
    const auto started = std::chrono::steady_clock::now();
    BlockScratch& sc = scratch_[w];
    // global LF: the axes with alpha_k != 0, their alpha_k / 2 in T and jumps
    T lf_half[kMaxDims];
    const T* lf_jump[kMaxDims];
    int lf_axes = 0;
    for (int k = 0; k < d; ++k)
      if (s.alpha_max[k] != 0.0) {
        lf_half[lf_axes] = static_cast<T>(0.5 * s.alpha_max[k]);
        lf_jump[lf_axes] = sc.right[k];
        ++lf_axes;
      }
    sc.beta_for = static_cast<std::size_t>(-1);  // kept weights and ghost rows never cross a slab or an RK stage
    sc.m_ghosts_lo_for = sc.m_ghosts_hi_for = static_cast<std::size_t>(-1);
    const std::size_t len = blocks_.len;
    for (std::size_t blk = begin * blocks_.per_layer; blk < end * blocks_.per_layer; ++blk) {
      const std::size_t off = blk * len;
      if (poll && blk % 16 == 0) domain_->halos->poll();
      if (!take(off)) continue;
      block_derivatives(s, sc, in, blk, off, inv_dx_t);
      const RowHamiltonianT<T>& h = s.blocks.empty() ? s.ham : s.blocks[w].at(off);
      const std::size_t at = s.blocks.empty() ? off : 0;  // the block's own views start at it
      hamiltonian_row(h, at, len, sc.p, sc.hhat, sc.ham);
      if (local) {
        for (int k = 0; k < d; ++k) {
          alpha_row(h, k, at, len, sc.alpha, sc.ham);
          lax_friedrichs_add_local(sc.hhat, sc.alpha, sc.right[k], len);
        }
      } else {
        lax_friedrichs_add_global(sc.hhat, lf_half, lf_jump, lf_axes, len);
      }
      if constexpr (std::is_same_v<T, double>) {
        rk_combine(out + off, a, v0 + off, b, in + off, dt, sc.hhat, len);
        if (proj != nullptr) finish_block(s, sc, *proj, si, w, off, out + off, dt, inv_dx);
      } else if (proj != nullptr) {  // the last RK stage: combined and finished in double
        double* wide = wide_[w].values;
        rk_combine_wide(wide, a, v0 + off, b, in + off, dt, sc.hhat, len);
        finish_block(s, sc, *proj, si, w, off, wide, dt, inv_dx);
        T* o = out + off;
        for (std::size_t j = 0; j < len; ++j) o[j] = static_cast<T>(wide[j]);
      } else {
        rk_combine(out + off, a, v0 + off, b, in + off, dt, sc.hhat, len);
      }
    }
    slab_seconds_[si] += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  auto index = [&](const Slab& slab) { return static_cast<std::size_t>(&slab - slabs_.data()); };
  auto every = [](std::size_t) { return true; };
  if (!domain_ || split_axes_.empty()) {
    for_slabs([&](const Slab& slab, std::size_t w) {
      prework(slab, index(slab), w);
      layers(slab.begin, slab.end, index(slab), w, false, every);
    });
    return;
  }
  // A distributed solve: the exchange of split axis p reads its send layers
  // and writes its halo layers, and its messages span the halos of the axes
  // before it. So the blocks within either of axis p's are computed before
  // its messages are posted, and axis p + 1's while axis p's travel; the
  // blocks no exchange touches while the last axis's travel. An axis inside
  // the blocks (k > m) has its layers in every block: its exchange then
  // overlaps nothing. The values do not depend on the order (each block's
  // arithmetic is its own).
  const std::size_t P = split_axes_.size();
  const Decomposition& lay = domain_->layout;
  auto phase_of = [&](std::size_t off) {
    for (std::size_t p = 0; p < P; ++p) {
      const int k = split_axes_[p];
      if (k > blocks_.m) return p;
      const auto ku = static_cast<std::size_t>(k);
      const std::size_t i = (off / grid_.stride(k)) % grid_.extent(k), lo = lay.halo_lo[ku];
      if ((lo != 0 && i < lo + kGhostWidth) || (lay.halo_hi[ku] != 0 && i + kGhostWidth >= lo + lay.count[ku]))
        return p;
    }
    return P;
  };
  for (std::size_t p = 0; p <= P; ++p) {
    for_slabs([&](const Slab& slab, std::size_t w) {
      if (p == 0) prework(slab, index(slab), w);
      layers(slab.begin, slab.end, index(slab), w, p > 0 && w == 0,
             [&](std::size_t off) { return phase_of(off) == p; });
    });
    if (p == 0)
      domain_->halos->start(out, sizeof(T));
    else if (p < P)
      domain_->halos->advance();
  }
  domain_->halos->finish();
}

// Local bounds (local_bounds.hpp). The step bounds are global: they do not
// see a new local maximum that a reconstruction across a kink of the
// projection creates below the global maximum (in a lane narrower than a
// stencil, V grew above every neighbour step after step). So within
// kLocalRadius nodes of a node that the target or the constraint set
// after the last step (v == r or v == q), the step moves V no further
// than it can reach: sum_k alpha_k dt / dx_k times the rise (fall) to the
// neighbours along axis k (clip_to_reach, in the last RK stage). Both
// masks depend only on the state.
template <class T>
bool GroupSolver<T>::near_is_stale(const StageState& s) {
  // Unchanged binding: near is still what it was made from.
  return !s.binding.empty() &&
         std::any_of(s.binding_changed.begin(), s.binding_changed.end(), [](std::uint8_t c) { return c != 0; });
}

template <class T>
void GroupSolver<T>::near_of_slab(StageState& s, const Slab& slab, std::size_t si, std::size_t w) {
  near_count_[si] +=
      near_binding(grid_, s.binding.data(), s.near.data(), kLocalRadius, slab.begin, slab.end, scratch_[w].layer_mask);
}

template <class T>
void GroupSolver<T>::near_done(StageState& s) {
  s.near_any = std::any_of(near_count_.begin(), near_count_.end(), [](std::size_t c) { return c != 0; });
  std::fill(s.binding_changed.begin(), s.binding_changed.end(), std::uint8_t{0});
}

// A pass of its own, for a one-stage RK (whose only stage writes the binding
// mask while the slabs would read it); otherwise the first RK stage's slabs
// remake the near mask on their way (rk_stage's `near`).
template <class T>
void GroupSolver<T>::prepare_local_bounds(StageState& s) {
  for_slabs([&](const Slab& slab, std::size_t w) {
    near_of_slab(s, slab, static_cast<std::size_t>(&slab - slabs_.data()), w);
  });
  near_done(s);
}

// One time step t -> t_new = t - dt of stage s: the RK stages, the last one
// fused with the NaN check and the projection with r, q at t_new (tubes that
// read earlier stages of the group see them already at t_new).
template <class T>
void GroupSolver<T>::step(StageState& s, double t, double dt, double t_new) {
  const RkScheme rk = tvd_rk(settings_.rk_order);
  // buffers: stage 1 v -> w1, stage 2 w1 -> w2, stage 3 w2 -> w1; the result
  // is swapped into v.
  T* bufs[2] = {s.w1.data(), s.w2.empty() ? nullptr : s.w2.data()};
  const T* in = s.v.data();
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
    agree_on_bounds(s);  // the edges of every rank
  };
  if (rk.stages == 1) {
    s.edges.ghost_range(grid_, s.v.data(), 0, layers_, ghosts.lo[0], ghosts.hi[0], scratch_[0].edge_caps);
    fold_ghost_ranges();
  }
  proj.min.assign(slabs_.size(), kInfinity);
  proj.max.assign(slabs_.size(), -kInfinity);
  near_count_.assign(slabs_.size(), 0);
  const bool remake_near = near_is_stale(s);
  if (remake_near && rk.stages == 1) prepare_local_bounds(s);
  for (int k = 0; k < rk.stages; ++k) {
    const RkStage& st = rk.stage[k];
    T* out = bufs[outbuf];
    const bool last = k + 1 == rk.stages;
    if (last) {
      proj.lo = s.bound_lo;
      proj.hi = s.bound_hi;
      proj.r = tube_view(s.r, t_new, s.index);
      proj.q = tube_view(s.q, t_new, s.index);
      proj.first_nan.assign(slabs_.size(), static_cast<std::size_t>(-1));
    }
    const bool find_ghosts = k == 0 && !last;
    const bool near = find_ghosts && remake_near;  // near is first read in the last stage
    rk_stage(s, in, out, st.a, st.b, dt, t - st.c * dt, last ? &proj : nullptr, find_ghosts ? &ghosts : nullptr,
             near);
    if (find_ghosts) fold_ghost_ranges();
    if (near) near_done(s);
    in = out;
    outbuf ^= 1;
  }
  // the near mask of a node reads the binding marks of nodes two away
  if (!s.binding.empty()) exchange(s.binding.data());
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
  if (domain_) {
    // every rank ends the step with the same bounds, the same verdict on
    // NaN and the same staleness of the near mask (a neighbour's marks
    // changed in this rank's halo)
    const bool nan_here = std::any_of(proj.first_nan.begin(), proj.first_nan.end(),
                                      [](std::size_t at) { return at != static_cast<std::size_t>(-1); });
    double nan_at = kInfinity;
    if (nan_here) {
      const T* v = s.v.data();
      for (std::size_t i = 0; i < s.v.size(); ++i)
        if (std::isnan(v[i]))
          if (const std::size_t g = domain_->owned_global_index(i); g != static_cast<std::size_t>(-1))
            nan_at = std::min(nan_at, static_cast<double>(g));
    }
    const bool changed = std::any_of(s.binding_changed.begin(), s.binding_changed.end(),
                                     [](std::uint8_t c) { return c != 0; });
    double agree[4] = {-s.bound_lo, s.bound_hi, changed ? 1.0 : 0.0, -nan_at};
    domain_->comm->max(agree);
    s.bound_lo = -agree[0];
    s.bound_hi = agree[1];
    if (agree[2] != 0.0 && !s.binding_changed.empty()) s.binding_changed[0] = 1;
    if (agree[3] != -kInfinity)
      throw SolveError(s.index, fmt::format("stage {} ('{}'): the value became NaN at t={} (first at node {}); "
                                            "check the coefficients and the CFL number",
                                            s.index, s.stage->name, t_new,
                                            node_name(static_cast<std::size_t>(-agree[3]))));
    return;
  }
  for (std::size_t at : proj.first_nan)
    if (at != static_cast<std::size_t>(-1))
      throw SolveError(s.index, fmt::format("stage {} ('{}'): the value became NaN at t={} (first at node {} {}); "
                                            "check the coefficients and the CFL number",
                                            s.index, s.stage->name, t_new, at, where(grid_, at)));
}

// What a stage hands on to one that reads its value as the terminal l:
// traced ghosts where its ceilings are lazy under a constant terminal (V's
// face layers; the ceilings' tubes stay alive with them), stored ones
// otherwise (edge_bounds.hpp).
template <class T>
EdgeGhosts GroupSolver<T>::edge_ghosts_of(const StageState& s) const {
  if (!s.edges.lazy() || s.edges.traced_terminal()) return s.edges.ghosts_of(grid_, s.v.data());
  std::vector<std::shared_ptr<const std::vector<double>>> fields;
  std::vector<std::shared_ptr<const void>> keep;
  for (const Source* src : {&s.stage->target, &s.stage->constraint}) {
    if (src->kind == Source::Kind::field) fields.push_back(src->data);
    else if (src->kind != Source::Kind::constant) keep.push_back(std::make_shared<const Source>(*src));
  }
  for (const Compiled* c : {&s.r, &s.q})
    if (c->sub) keep.push_back(c->sub);
  return s.edges.traced_ghosts_of(grid_, s.v.data(), std::move(fields), std::move(keep));
}

// Work split by measured cost: the slabs' boundaries move toward equal time
// (a slab with more nodes near binding ones, or with a grid end, costs
// more), so that no thread waits for the other at the end of every RK
// stage. Values do not depend on the split (bitwise).
template <class T>
void GroupSolver<T>::balance() {
  if (slabs_.size() > 1) slabs_ = balance_slabs(slabs_, slab_seconds_);
  std::fill(slab_seconds_.begin(), slab_seconds_.end(), 0.0);
}

// The times every step must land on: each output time below t1, and t0;
// decreasing.
template <class T>
std::vector<double> GroupSolver<T>::landmarks() const {
  const double t0 = group_[0].t0, t1 = group_[0].t1;
  std::vector<double> marks{t0};
  for (const auto& s : states_)
    for (double to : s.output_times)
      if (to < t1) marks.push_back(to);
  if (const auto& c = group_[0].converge)  // the checkpoints, one window apart in solve time
    for (std::size_t k = 1;; ++k) {
      const double at = t1 - static_cast<double>(k) * c->window;
      if (!(at > t0)) break;
      marks.push_back(at);
    }
  std::sort(marks.begin(), marks.end(), std::greater<>());
  marks.erase(std::unique(marks.begin(), marks.end()), marks.end());
  return marks;
}

// The step from t: the CFL step over every stage of the group, shortened to
// land on `next` (a step within 1e-9 of it lands on it). Returns {dt, t_new}.
template <class T>
std::pair<double, double> GroupSolver<T>::next_step(double t, double next) {
  double dt_cfl = kInfinity;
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
      const double probe = std::min(dt_cfl, t - next);
      update_alpha(s, t - 0.5 * probe, true);
      update_alpha(s, t - probe, true);
      probed = true;
    }
  if (probed) {
    dt_cfl = kInfinity;
    for (auto& s : states_) dt_cfl = std::min(dt_cfl, cfl_step(settings_.cfl, s.rate));
  }
  const double remaining = t - next;
  if (remaining <= dt_cfl * (1.0 + 1e-9)) return {remaining, next};
  if (!(t - dt_cfl < t))  // below the resolution of t: the loop would never end
    throw SolveError(states_.front().index,
                     fmt::format("stage {}: the time step {:.3g} does not change t = {:.6g} (t - dt == t): "
                                 "the slice [{:g}, {:g}] is too long for its CFL step on this grid",
                                 states_.front().index, dt_cfl, t, group_[0].t0, group_[0].t1));
  return {dt_cfl, t - dt_cfl};
}

template <class T>
GroupResult GroupSolver<T>::results(std::size_t steps, std::uint64_t need) {
  GroupResult res;
  res.steps = steps;
  res.rk_stages = static_cast<std::size_t>(settings_.rk_order);
  res.memory_bytes = need;
  res.memory = memory_;
  for (auto& s : states_) {
    StageResult sr;
    sr.steps = steps;
    sr.outputs = std::move(s.outputs);
    // the ghosts and V copied out of the aligned storage, the RK buffers
    // freed first so that neither raises the peak above the solve's
    AlignedVector<T>().swap(s.w1);
    AlignedVector<T>().swap(s.w2);
    if (s.stage->keep_edge_ghosts) sr.edge_ghosts = std::make_shared<const EdgeGhosts>(edge_ghosts_of(s));
    sr.step_bounds = StepBounds{s.bound_lo, s.bound_hi};
    sr.value_t0 = copy_out(s.v);
    AlignedVector<T>().swap(s.v);
    res.stages.push_back(std::move(sr));
  }
  return res;
}

template <class T>
std::vector<double> GroupSolver<T>::copy_out(const AlignedVector<T>& v) {
  // fresh memory, faulted in before the copy by one call per slab instead
  // of a trap per 4 KiB page (up to 10 us each on a virtual machine:
  // aligned.hpp); Air3D's 41 snapshots took 118 ms of copying, now 68
  std::vector<double> out;
  out.reserve(v.size());
  const std::size_t layer = v.size() / layers_;
  for_slabs([&](const Slab& sl, std::size_t) {
    prepare_for_writing(out.data() + sl.begin * layer, (sl.end - sl.begin) * layer * sizeof(double));
  });
  out.assign(v.begin(), v.end());
  return out;
}

template <class T>
GroupResult GroupSolver<T>::solve() {
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t need = setup();
  const double t0 = group_[0].t0, t1 = group_[0].t1;
  const std::vector<double> marks = landmarks();
  // a snapshot is kept, or handed to the sink: V itself in double, else a
  // double copy in one buffer reused for every snapshot
  std::vector<double> sink_buffer;
  auto snapshot = [&](StageState& s, double t) {
    if (std::find(s.output_times.begin(), s.output_times.end(), t) == s.output_times.end()) return;
    if (!settings_.snapshot_sink) {
      s.outputs.push_back(Snapshot{t, copy_out(s.v)});
      return;
    }
    const LendPool lend(pool_ ? &*pool_ : nullptr);  // the sink's work may run on the waiting workers
    if constexpr (std::is_same_v<T, double>) {
      settings_.snapshot_sink(s.index, t, std::span<const double>(s.v.data(), s.v.size()));
    } else {
      if (sink_buffer.empty()) sink_buffer = copy_out(s.v);
      else std::copy(s.v.begin(), s.v.end(), sink_buffer.begin());
      settings_.snapshot_sink(s.index, t, sink_buffer);
    }
  };
  // V(., t1) from each terminal, which is then released (owned stages);
  // the t1 snapshot and the RK buffers after that, so neither adds to l
  for (auto& s : states_) terminal(s);
  release_terminals();
  for (auto& s : states_) snapshot(s, t1);
  for (auto& s : states_) allocate_rk_buffers(s);
  const auto& converge = group_[0].converge;
  if (converge)
    for (auto& s : states_) s.checkpoint = copy_out(s.v);
  double t = t1;
  std::size_t steps = 0, mark = 0, checkpoints = 0;
  bool done = false;
  while (t > t0 && !done) {
    while (marks[mark] >= t) ++mark;
    const auto [dt, t_new] = next_step(t, marks[mark]);
    for (auto& s : states_) step(s, t, dt, t_new);
    t = t_new;
    ++steps;
    if (steps % kBalanceSteps == 0) balance();
    for (auto& s : states_) {
      snapshot(s, t);
      if (settings_.progress) settings_.progress(s.index, t, steps);
    }
    if (converge && t == t1 - static_cast<double>(checkpoints + 1) * converge->window) {
      ++checkpoints;
      done = converged(t);
    }
  }
  if (converge && !done) not_converged(t);
  GroupResult res = results(steps, need);
  if (converge)
    for (std::size_t k = 0; k < res.stages.size(); ++k) {
      StageResult::Convergence c;
      c.time = t1 - t;
      c.residual = window_residual_;
      c.largest_change = window_largest_;
      c.zero_set_time = states_[k].zero_set_time;
      c.residual_field = std::move(states_[k].checkpoint);  // converged(): |change| over the last window
      res.stages[k].convergence = std::move(c);
    }
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

template <class T>
bool GroupSolver<T>::converged(double t) {
  const double t1 = group_[0].t1, tol = group_[0].converge->tolerance, band = group_[0].converge->band;
  bool all = true;
  window_residual_ = 0.0;
  window_largest_ = 0.0;
  for (auto& s : states_) {
    std::vector<WindowChange> part(slabs_.size());
    const std::size_t layer = grid_.size() / layers_;
    for_slabs([&](const Slab& sl, std::size_t) {
      part[static_cast<std::size_t>(&sl - slabs_.data())] =
          window_change(s.v.data(), s.checkpoint.data(), sl.begin * layer, sl.end * layer, band);
    });
    WindowChange c;
    for (const WindowChange& p : part) c = merge(c, p);
    // a rank's halos hold its neighbours' values: the maximum over all is the owned nodes'
    double figures[3] = {c.banded, c.sign_changes > 0 ? 1.0 : 0.0, c.largest};
    if (domain_) domain_->comm->max(std::span<double>(figures, 3));
    if (figures[1] != 0.0) s.zero_set_time = t1 - t;
    if (figures[0] > window_residual_) {
      window_residual_ = figures[0];
      window_at_ = c.banded_at;
    }
    window_largest_ = std::max(window_largest_, figures[2]);
    all = all && figures[0] <= tol;
  }
  // the checkpoints become V at t, or (converged) the change over the last window
  for (auto& s : states_)
    for (std::size_t i = 0; i < s.checkpoint.size(); ++i)
      s.checkpoint[i] = all ? std::fabs(static_cast<double>(s.v[i]) - s.checkpoint[i]) : static_cast<double>(s.v[i]);
  return all;
}

template <class T>
void GroupSolver<T>::not_converged(double t) const {
  const Stage& st = group_[0];
  const auto& c = *st.converge;
  std::string zero;
  double settled = 0.0;
  for (const auto& s : states_) settled = std::max(settled, s.zero_set_time);
  if (settled < st.t1 - t)
    zero = fmt::format("; the zero set of V has not moved since {:g}", settled);
  else
    zero = "; the zero set of V still moves";
  throw SolveError(0, fmt::format("stage 0: V of {} has not converged within {:g} (the longest it may take): over "
                                  "the last {:g} it still changed by {:.3g}{}{}, above the tolerance {:g}{}",
                                  st.name, st.t1 - t, c.window, window_residual_,
                                  std::isfinite(c.band) ? fmt::format(" where |V| <= {:g}", c.band) : "",
                                  domain_ ? "" : fmt::format(" (at node {})", node_name(window_at_)), c.tolerance,
                                  zero));
}

template <class T>
void GroupSolver<T>::exchange(T* values) const {
  if (domain_) domain_->halos->exchange(values, sizeof(T));
}

template <class T>
void GroupSolver<T>::exchange(std::uint8_t* values) const {
  if (domain_) domain_->halos->exchange(values, 1);
}

template <class T>
void GroupSolver<T>::agree_on_bounds(StageState& s) const {
  if (!domain_) return;
  double b[2] = {-s.bound_lo, s.bound_hi};
  domain_->comm->max(b);
  s.bound_lo = -b[0];
  s.bound_hi = b[1];
}

template <class T>
std::string GroupSolver<T>::node_name(std::size_t at) const {
  return fmt::format("{} {}", at, where(domain_ ? domain_->whole : grid_, at));
}

template class GroupSolver<double>;
template class GroupSolver<float>;

}  // namespace detail

GroupResult solve_group(const Grid& grid, std::span<const Stage> group, const SolverSettings& settings) {
  if (settings.precision == Precision::float32) return detail::GroupSolver<float>(grid, group, settings).solve();
  return detail::GroupSolver<double>(grid, group, settings).solve();
}

GroupResult solve_group(const Grid& grid, std::vector<Stage>&& group, const SolverSettings& settings) {
  if (settings.precision == Precision::float32)
    return detail::GroupSolver<float>(grid, std::move(group), settings).solve();
  return detail::GroupSolver<double>(grid, std::move(group), settings).solve();
}

GroupResult solve_stage(const Grid& grid, const Stage& stage, const SolverSettings& settings) {
  return solve_group(grid, std::span<const Stage>(&stage, 1), settings);
}


}  // namespace hjc::rt
