// The lockstep group solver, its setup: compiling the stages' sources and
// Hamiltonians, the CFL bounds (alpha), the tubes at a time, the terminal
// value, and the checks and allocation before the first step.

#include "runtime/group_solver.hpp"

#include "runtime/derivatives/eno2.hpp"
#include "runtime/derivatives/eno3.hpp"
#include "runtime/derivatives/upwind1.hpp"
#include "runtime/derivatives/weno5.hpp"
#include "runtime/local_bounds.hpp"
#include "runtime/memory.hpp"
#include "runtime/tvd_rk.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <type_traits>

namespace hjc::rt::detail {
namespace {

template <class T>
DerivativeRowKernelT<T> kernel_for(Scheme s) {
  switch (s) {
    case Scheme::upwind1: return &upwind1_row<T>;
    case Scheme::eno2: return &eno2_row<T>;
    case Scheme::eno3: return &eno3_row<T>;
    case Scheme::weno5: return &weno5_row<T>;
  }
  return &weno5_row<T>;
}

}  // namespace

template <class T>
void GroupSolver<T>::evaluate_coefficients(StageState& s, double t) {
  if (!s.coef_time_dependent) return;
  for (auto& c : s.f0) evaluate_source(c, grid_, t, s.index);
  for (auto& c : s.G) evaluate_source(c, grid_, t, s.index);
  for (auto& c : s.D) evaluate_source(c, grid_, t, s.index);
  narrow_coefficients(s);
}

// The float copies the float Hamiltonian reads (its views point into them,
// so they are refilled in place, never reallocated).
template <class T>
void GroupSolver<T>::narrow_coefficients(StageState& s) {
  if constexpr (std::is_same_v<T, float>) {
    std::size_t k = 0;
    for (const auto* cs : {&s.f0, &s.G, &s.D})
      for (const Compiled& c : *cs) {
        std::vector<float>& out = s.narrow[k++];
        if (!out.empty() && c.data != nullptr) std::copy(c.data, c.data + out.size(), out.begin());
      }
  }
}

template <class T>
void GroupSolver<T>::compile_stage(StageState& s, std::size_t index) {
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
  auto fixed = [](const Compiled& c) {
    return c.kind == Source::Kind::constant || c.kind == Source::Kind::field || c.kind == Source::Kind::sub_field;
  };
  s.tubes_static = fixed(s.r) && fixed(s.q);
  for (const auto* v : {&s.f0, &s.G, &s.D})
    for (const auto& c : *v) s.coef_time_dependent |= c.kind == Source::Kind::time_field;
  build_hamiltonian(s);

  const std::size_t n = grid_.size();
  s.v.assign(n, T(0));  // the RK buffers come after the terminal (allocate_rk_buffers)
  // fixed tubes and a constant terminal, or one with traced ghosts: the
  // ceilings are recomputed per block, no face arrays kept
  const bool traced = st.terminal_ghosts && st.terminal_ghosts->traced() && traced_ceilings_pay(grid_);
  s.edges = EdgeBounds(grid_, !s.tubes_static, s.tubes_static && (st.terminal.kind == Source::Kind::constant || traced));
  if (traced) s.edges.store_axes(traced_stored_axes(grid_));

  s.output_times = st.output_times;
  std::sort(s.output_times.begin(), s.output_times.end(), std::greater<>());
  s.output_times.erase(std::unique(s.output_times.begin(), s.output_times.end()), s.output_times.end());
}

template <class T>
void GroupSolver<T>::build_hamiltonian(StageState& s) {
  auto views = [](const std::vector<Compiled>& cs) {
    std::vector<CoefView> out;
    for (const Compiled& c : cs) out.push_back(CoefView{c.constant() ? nullptr : c.data, c.value});
    return out;
  };
  try {
    s.ham_exact = build_row_hamiltonian(*s.dyn, grid_.dims(), views(s.f0), views(s.G), views(s.D));
    if constexpr (std::is_same_v<T, double>) {
      s.ham = s.ham_exact;
    } else {
      // float views of float copies of the fields (constants rounded once)
      const std::size_t n = grid_.size();
      std::vector<CoefViewT<float>> narrow_views[3];
      s.narrow.reserve(s.f0.size() + s.G.size() + s.D.size());  // the views point into its elements
      int which = 0;
      for (const auto* cs : {&s.f0, &s.G, &s.D}) {
        for (const Compiled& c : *cs) {
          s.narrow.emplace_back(c.constant() ? 0 : c.kind == Source::Kind::axis_field ? grid_.extent(c.axis) : n);
          narrow_views[which].push_back(
              CoefViewT<float>{c.constant() ? nullptr : s.narrow.back().data(), static_cast<float>(c.value)});
        }
        ++which;
      }
      narrow_coefficients(s);
      s.ham = build_row_hamiltonian(*s.dyn, grid_.dims(), narrow_views[0], narrow_views[1], narrow_views[2]);
    }
  } catch (const std::invalid_argument& e) {
    throw SolveError(s.index, fmt::format("stage {}: {}", s.index, e.what()));
  }
  // axis fields: each worker's Hamiltonian over a block
  std::vector<AxisValues<double>> exact_axes;
  std::vector<AxisValues<T>> axes;
  std::size_t k = 0;
  for (const auto* cs : {&s.f0, &s.G, &s.D})
    for (const Compiled& c : *cs) {
      if (c.kind == Source::Kind::axis_field) {
        exact_axes.push_back({c.data, c.axis});
        if constexpr (std::is_same_v<T, double>)
          axes.push_back({c.data, c.axis});
        else
          axes.push_back({s.narrow[k].data(), c.axis});
      }
      ++k;
    }
  if (axes.empty() || !reads_axis_fields<T>(s.ham, axes)) return;
  for (std::size_t w = 0; w < pool_->size(); ++w) {
    s.blocks.emplace_back(s.ham, axes, grid_, blocks_);
    if constexpr (!std::is_same_v<T, double>) s.blocks_exact.emplace_back(s.ham_exact, exact_axes, grid_, blocks_);
  }
}

// Global alpha per axis and the CFL rate max_x sum_i alpha_i(x) / dx_i, from
// the coefficients at time t (once per stage when they do not depend on t).
// merge: take the maximum with what is there (probes of a step's interval
// for time-dependent coefficients).
template <class T>
void GroupSolver<T>::update_alpha(StageState& s, double t, bool merge) {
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
    // in double whatever the precision: the step size must bound the dynamics
    double *sum = nullptr, *alpha = nullptr;
    const HamiltonianScratch* hs = nullptr;
    if constexpr (std::is_same_v<T, double>) {
      BlockScratch& sc = scratch_[w];
      sum = sc.hhat;
      alpha = sc.alpha;
      hs = &sc.ham;
    } else {
      WideScratch& sc = wide_[w];
      sum = sc.sum;
      alpha = sc.alpha;
      hs = &sc.ham;
    }
    Partial& pt = part[static_cast<std::size_t>(&slab - slabs_.data())];
    const std::size_t len = blocks_.len;
    for (std::size_t blk = slab.begin * blocks_.per_layer; blk < slab.end * blocks_.per_layer; ++blk) {
      const std::size_t off = blk * len;
      std::fill(sum, sum + len, 0.0);
      const RowHamiltonian* h = &s.ham_exact;
      std::size_t at = off;
      if constexpr (std::is_same_v<T, double>) {
        if (!s.blocks.empty()) h = &s.blocks[w].at(off), at = 0;
      } else {
        if (!s.blocks_exact.empty()) h = &s.blocks_exact[w].at(off), at = 0;
      }
      for (int k = 0; k < d; ++k) {
        alpha_row(*h, k, at, len, alpha, *hs);
        const double inv = 1.0 / grid_.spacing(k);
        double m = pt.amax[k];
        for (std::size_t j = 0; j < len; ++j) {
          m = std::max(m, alpha[j]);
          sum[j] += alpha[j] * inv;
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
  if (domain_) {  // the maxima over every rank's part
    double m[kMaxDims + 1];
    for (int k = 0; k < d; ++k) m[k] = s.alpha_max[k];
    m[d] = s.local_rate;
    domain_->comm->max(std::span<double>(m, static_cast<std::size_t>(d) + 1));
    for (int k = 0; k < d; ++k) s.alpha_max[k] = m[k];
    s.local_rate = m[d];
  }
  if (settings_.dissipation == Dissipation::global_lf) {
    double rate = 0.0;
    for (int k = 0; k < d; ++k) rate += s.alpha_max[k] / grid_.spacing(k);
    s.rate = rate;
  } else {
    s.rate = s.local_rate;
  }
}

// A tube (or terminal) source at time t: its values over the grid, its
// constant, or (a sub field) its layout.
template <class T>
TubeView GroupSolver<T>::tube_view(Compiled& c, double t, std::size_t stage) {
  if (c.kind == Source::Kind::sub_field) return TubeView{nullptr, c.value, c.sub.get()};
  return TubeView{tube_values(c, t, stage), c.value};
}

// The values of a tube (or terminal) source at time t over the grid;
// nullptr for a constant (its value is c.value). Not for a sub field (tube_view).
template <class T>
const double* GroupSolver<T>::tube_values(Compiled& c, double t, std::size_t stage) {
  switch (c.kind) {
    case Source::Kind::constant: return nullptr;
    case Source::Kind::field: return c.data;
    case Source::Kind::sub_field: throw std::logic_error("tube_values: a sub field is read through tube_view");
    case Source::Kind::axis_field: break;  // compile_source refuses it for a tube
    case Source::Kind::time_field: evaluate_source(c, grid_, t, stage); return c.data;
    case Source::Kind::stage_value:
      if constexpr (std::is_same_v<T, double>) {
        return states_[c.stage].v.data();
      } else {  // tubes are double: the earlier stage's float values, widened
        const auto& v = states_[c.stage].v;
        c.buffer.assign(v.begin(), v.end());
        return c.buffer.data();
      }
    case Source::Kind::min_of:
    case Source::Kind::max_of: {
      const bool is_min = c.kind == Source::Kind::min_of;
      const std::size_t n = c.buffer.size();
      double* __restrict out = c.buffer.data();
      // operand k's m values at o: the first copied, the others folded in
      auto fold = [is_min](std::size_t k, double* __restrict o, const double* __restrict a, std::size_t m) {
        if (k == 0) std::copy_n(a, m, o);
        else if (is_min) for (std::size_t i = 0; i < m; ++i) o[i] = std::min(o[i], a[i]);
        else for (std::size_t i = 0; i < m; ++i) o[i] = std::max(o[i], a[i]);
      };
      for (std::size_t k = 0; k < c.args.size(); ++k) {
        if (c.args[k].kind == Source::Kind::sub_field) {  // spread a piece at a time
          constexpr std::size_t kPiece = 4096;
          double piece[kPiece];
          for (std::size_t at = 0; at < n; at += kPiece) {
            const std::size_t m = std::min(kPiece, n - at);
            c.args[k].sub->spread(at, m, piece);
            fold(k, out + at, piece, m);
          }
          continue;
        }
        const double* __restrict a = tube_values(c.args[k], t, stage);
        const double v = c.args[k].value;
        if (a) fold(k, out, a, n);
        else if (k == 0) std::fill(out, out + n, v);
        else if (is_min) for (std::size_t i = 0; i < n; ++i) out[i] = std::min(out[i], v);
        else for (std::size_t i = 0; i < n; ++i) out[i] = std::max(out[i], v);
      }
      return out;
    }
    case Source::Kind::stage_field: {
      std::vector<std::span<const double>> vals;
      std::vector<std::vector<double>> wide;  // T = float: the stages' values in double
      if constexpr (!std::is_same_v<T, double>) wide.reserve(c.reads.size());
      for (std::size_t r : c.reads) {
        if constexpr (std::is_same_v<T, double>) {
          vals.emplace_back(states_[r].v.data(), states_[r].v.size());
        } else {
          wide.emplace_back(states_[r].v.begin(), states_[r].v.end());
          vals.emplace_back(wide.back());
        }
      }
      c.stage_callback(t, vals, c.buffer);
      for (std::size_t i = 0; i < c.buffer.size(); ++i)
        if (std::isnan(c.buffer[i]))
          throw SolveError(stage, fmt::format("stage {}: {} is NaN at t={} at node {} {}", stage, c.name, t,
                                              grid_.whole_flat(i), where(grid_, i)));
      return c.data;
    }
  }
  return nullptr;
}

template <class T>
void GroupSolver<T>::release_terminals() {
  if (owned_.empty()) return;
  for (Stage& st : owned_) {
    st.terminal = Source::constant(0.0);
    st.terminal_ghosts.reset();
  }
  release_free_memory();
}

template <class T>
void GroupSolver<T>::allocate_rk_buffers(StageState& s) {
  const std::size_t n = grid_.size();
  s.w1.assign(n, T(0));
  if (settings_.rk_order >= 2) s.w2.assign(n, T(0));
}

template <class T>
void GroupSolver<T>::terminal(StageState& s) {
  const Stage& st = *s.stage;
  const double t1 = st.t1;
  const std::size_t n = grid_.size();
  const TubeView rv = tube_view(s.r, t1, s.index), qv = tube_view(s.q, t1, s.index);
  Compiled l = compile_source(st.terminal, grid_, s.index, "terminal l", false);
  if (l.sub) l.buffer = spread_whole(*l.sub, n);  // read once, at every node: spread whole (freed with l)
  const double* lv = l.sub ? l.buffer.data() : tube_values(l, t1, s.index);
  // the grid a piece at a time where a tube is a sub field, spread over
  // each piece; otherwise in one piece
  const bool sub = rv.sub || qv.sub;
  const std::size_t piece = sub ? std::size_t{4096} : std::max<std::size_t>(n, 1);
  std::vector<double> spread(sub ? 2 * piece : 0);
  auto pieces = [&](auto&& f) {
    for (std::size_t at = 0; at < n; at += piece) {
      const std::size_t m = std::min(piece, n - at);
      f(at, m, tube_block(rv, at, m, spread.data()), tube_block(qv, at, m, spread.data() + spread.size() / 2));
    }
  };
  pieces([&](std::size_t at, std::size_t m, TubeView r, TubeView q) {
    const double* __restrict lp = lv ? lv + at : nullptr;
    const double* __restrict rp = r.values;
    const double* __restrict qp = q.values;
    const double lc = l.value, rc = r.value, qc = q.value;
    T* __restrict v = s.v.data() + at;
    // each of l, r, q an array or a constant, chosen outside the loop (a test
    // per node made it a chain of masked loads through a spilled register)
    auto loop = [&]<bool L, bool R, bool Q>() {
      for (std::size_t j = 0; j < m; ++j) {
        const double li = L ? lp[j] : lc, ri = R ? rp[j] : rc, qi = Q ? qp[j] : qc;
        v[j] = static_cast<T>(std::min(qi, std::max(ri, li)));
      }
    };
    auto with_q = [&]<bool L, bool R>() {
      if (qp) loop.template operator()<L, R, true>();
      else loop.template operator()<L, R, false>();
    };
    auto with_r = [&]<bool L>() {
      if (rp) with_q.template operator()<L, true>();
      else with_q.template operator()<L, false>();
    };
    if (lp) with_r.template operator()<true>();
    else with_r.template operator()<false>();
  });
  s.edges.start(grid_, TubeView{lv, l.value}, st.terminal_ghosts, rv, qv);
  s.bound_lo = kInfinity;
  s.bound_hi = -kInfinity;
  extend_range(s.v.data(), n, s.bound_lo, s.bound_hi);
  if (s.tubes_static)  // every step would claim the same
    pieces([&](std::size_t, std::size_t m, TubeView r, TubeView q) { fold_claims(r, q, m, s.bound_lo, s.bound_hi); });
  agree_on_bounds(s);  // every rank's part
  if (st.terminal_bounds) {  // the step bounds of the stage whose value l is (Corollary 1: a split changes nothing)
    s.bound_lo = std::min(s.bound_lo, st.terminal_bounds->lo);
    s.bound_hi = std::max(s.bound_hi, st.terminal_bounds->hi);
  }
  if (settings_.local_bounds) {
    s.binding.assign(n, 0);
    s.near.assign(n, 0);
    pieces([&](std::size_t at, std::size_t m, TubeView r, TubeView q) {
      mark_binding(s.v.data() + at, m, r, q, s.binding.data() + at);
    });
    s.binding_changed.assign(slabs_.size(), 1);
  }
  if (domain_) {  // the first owned node over every rank, so that all ranks stop alike
    double bad = kInfinity;
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(s.v[i]))
        if (const std::size_t g = domain_->owned_global_index(i); g != static_cast<std::size_t>(-1))
          bad = std::min(bad, static_cast<double>(g));
    double neg = -bad;
    domain_->comm->max(std::span<double>(&neg, 1));
    if (neg != -kInfinity)
      throw SolveError(s.index,
                       fmt::format("stage {} ('{}'): the terminal value min(q, max(r, l)) is not finite at node {}: "
                                   "the value must be finite everywhere (at least one of l, r, q finite there{})",
                                   s.index, st.name, node_name(static_cast<std::size_t>(-neg)),
                                   std::is_same_v<T, float> ? ", and within single precision's range" : ""));
    return;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(s.v[i])) {
      const double li = lv ? lv[i] : l.value, ri = tube_at(rv, i), qi = tube_at(qv, i);
      const double exact = std::min(qi, std::max(ri, li));
      if (std::isfinite(exact))  // finite in double, beyond float's range
        throw SolveError(s.index, fmt::format("stage {} ('{}'): the terminal value min(q, max(r, l)) is {} at node {} "
                                              "{}, beyond single precision's range (+-3.4e38); solve in double",
                                              s.index, st.name, exact, i, where(grid_, i)));
      throw SolveError(s.index,
                       fmt::format("stage {} ('{}'): the terminal value min(q, max(r, l)) is {} at node {} {}: the "
                                   "value must be finite everywhere (at least one of l, r, q finite there)",
                                   s.index, st.name, exact, i, where(grid_, i)));
    }
}

// Checks the group and the memory, plans blocks and slabs, starts the
// threads and compiles every stage. Returns the memory estimate.
template <class T>
std::uint64_t GroupSolver<T>::setup() {
  validate_group(grid_, group_, settings_);
  memory_ = memory_breakdown(grid_, group_, settings_, /*terminals_released=*/!owned_.empty());
  std::uint64_t need = memory_.total();
  if (domain_) {  // the largest part decides, so that every rank refuses alike
    double most = static_cast<double>(need);
    domain_->comm->max(std::span<double>(&most, 1));
    need = static_cast<std::uint64_t>(most);
  }
  const std::uint64_t limit = memory_limit(settings_.max_memory_bytes);
  if (limit != 0 && need > limit) throw SolveError(0, memory_refusal(need, limit, grid_.size()));
  const int d = grid_.dims();
  blocks_ = BlockPlan(grid_);
  layers_ = d == 1 ? 1 : grid_.extent(0);
  kernel_ = kernel_for<T>(settings_.scheme);
  const auto threads = settings_.threads > 0 ? static_cast<std::size_t>(settings_.threads)
                                             : std::max<std::size_t>(1, std::thread::hardware_concurrency());
  pool_.emplace(threads);
  // A rank's part: its halo layers of axis 0 hold the neighbours' nodes,
  // which the exchange fills after every RK stage; only the owned layers are
  // computed (the halos along other axes lie within every block and are
  // computed with it, their values replaced by the exchange).
  if (domain_)
    for (int k = 0; k < d; ++k)
      if (domain_->layout.ranks[static_cast<std::size_t>(k)] > 1) split_axes_.push_back(k);
  std::size_t first = 0, computed = layers_;
  if (domain_ && d > 1) {
    first = domain_->layout.halo_lo[0];
    computed = domain_->layout.count[0];
  }
  slabs_ = make_slabs(computed, threads, kGhostWidth);
  for (Slab& sl : slabs_) {
    sl.begin += first;
    sl.end += first;
  }
  slab_seconds_.assign(slabs_.size(), 0.0);
  scratch_.reserve(pool_->size());
  for (std::size_t w = 0; w < pool_->size(); ++w) scratch_.emplace_back(d, blocks_);
  if constexpr (!std::is_same_v<T, double>)
    for (std::size_t w = 0; w < pool_->size(); ++w) wide_.emplace_back(blocks_);
  states_.resize(group_.size());
  for (std::size_t k = 0; k < group_.size(); ++k) compile_stage(states_[k], k);
  // per worker, a block of each tube that is a sub field, spread for the projection (finish_block)
  if (std::any_of(states_.begin(), states_.end(), [](const StageState& s) { return s.r.sub || s.q.sub; }))
    tube_scratch_.assign(pool_->size(), std::vector<double>(2 * blocks_.len));
  return need;
}

// This file's members of both precisions (the class itself is instantiated
// in stage_solver.cpp, with the members defined there).
#define HJC_GROUP_SETUP(T)                                                                        \
  template void GroupSolver<T>::evaluate_coefficients(StageState&, double);                       \
  template void GroupSolver<T>::narrow_coefficients(StageState&);                                 \
  template void GroupSolver<T>::compile_stage(StageState&, std::size_t);                          \
  template void GroupSolver<T>::build_hamiltonian(StageState&);                                   \
  template void GroupSolver<T>::update_alpha(StageState&, double, bool);                          \
  template const double* GroupSolver<T>::tube_values(Compiled&, double, std::size_t);             \
  template TubeView GroupSolver<T>::tube_view(Compiled&, double, std::size_t);                   \
  template void GroupSolver<T>::terminal(StageState&);                                            \
  template void GroupSolver<T>::release_terminals();                                              \
  template void GroupSolver<T>::allocate_rk_buffers(StageState&);                                 \
  template std::uint64_t GroupSolver<T>::setup();
HJC_GROUP_SETUP(double)
HJC_GROUP_SETUP(float)
#undef HJC_GROUP_SETUP

}  // namespace hjc::rt::detail
