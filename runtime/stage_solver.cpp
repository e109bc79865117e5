// The driver: owns the loops over rows, the slabs and threads, the time grid,
// the evaluation of sources, the projection and the error checks. The
// numerics are the pure row kernels of derivatives/, hamiltonian,
// lax_friedrichs and tvd_rk.

#include "runtime/stage_solver.hpp"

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

std::string where(const Grid& grid, std::size_t node) {
  std::vector<double> x(static_cast<std::size_t>(grid.dims()));
  grid.point(node, x);
  std::string s = "(";
  for (int k = 0; k < grid.dims(); ++k) {
    if (k > 0) s += ", ";
    s += fmt::format("{}={:.6g}", grid.axis(k).name.empty() ? fmt::format("x{}", k) : grid.axis(k).name,
                     x[static_cast<std::size_t>(k)]);
  }
  return s + ")";
}

/// A source compiled for the solver: where its values are right now.
struct Compiled {
  Source::Kind kind = Source::Kind::constant;
  double value = 0.0;
  const double* data = nullptr;  // field, or the buffer of a time field
  std::vector<double> buffer;    // time field
  FieldCallback callback;
  std::size_t stage = 0;
  double evaluated_at = kNaN;
  std::string name;
  bool coefficient = false;  // coefficients must be finite; tubes may be +-inf
  std::vector<Compiled> args;  // min_of / max_of
  std::vector<std::size_t> reads;  // stage_field
  StageFieldCallback stage_callback;

  bool constant() const { return kind == Source::Kind::constant; }
};

/// How a slab is cut into blocks of contiguous nodes: a block fixes the
/// indices i_0..i_m (len = stride(m) nodes; 1-D: the whole line). Derivatives
/// along axes k <= m read whole blocks at offsets +-r stride(k) (ghost blocks
/// near the ends); along axes k > m the block is copied with ghost runs
/// (fill_padded_axis) so that one kernel call covers it. m is the smallest
/// axis whose stride is at most kBlockTarget nodes (but m <= d - 2): long
/// enough rows for full-width vectors, short enough to stay in L2.
struct BlockPlan {
  static constexpr std::size_t kBlockTarget = 4096;
  int m = -1;
  std::size_t len = 0;        // nodes per block
  std::size_t per_layer = 0;  // blocks per layer of axis 0
  std::size_t pad = 0;        // largest padded copy over the axes k > m
  std::size_t outer[kMaxDims]{};  // per axis k > m: chunks of the padded copy

  BlockPlan() = default;
  explicit BlockPlan(const Grid& g) {
    const int d = g.dims();
    if (d == 1) {
      m = -1;
      len = g.size();
      per_layer = 1;
    } else {
      m = d - 2;
      for (int k = 0; k <= d - 2; ++k)
        if (g.stride(k) <= kBlockTarget) {
          m = k;
          break;
        }
      len = g.stride(m);
      per_layer = g.stride(0) / len;
    }
    for (int k = m + 1; k < d; ++k) {
      std::size_t o = 1;
      for (int a = m + 1; a < k; ++a) o *= g.extent(a);
      outer[k] = o;
      pad = std::max(pad, o * (g.extent(k) + 2 * kGhostWidth) * g.stride(k));
    }
  }
};

/// What one thread needs to process one block.
struct BlockScratch {
  std::vector<double> mem;
  double* left[kMaxDims]{};
  double* right[kMaxDims]{};
  double* p[kMaxDims]{};
  double* hhat = nullptr;
  double* alpha = nullptr;
  double* ghosts = nullptr;
  double* pad_in = nullptr;
  double* pad_left = nullptr;
  double* pad_right = nullptr;
  double* weno = nullptr;  // weno5_strided's work: 3 (n + stride) <= 3 pad
  double* beta_cur[3]{};   // WENO5 along axis m: left weights of the current block's row
  double* beta_next[3]{};  // ... and of the next row, kept for the next block
  std::size_t beta_for = static_cast<std::size_t>(-1);  // block whose row beta_next belongs to
  HamiltonianScratch ham;
  std::vector<std::uint8_t> layer_mask;  // local bounds: one layer of axis 0

  static std::size_t doubles(int d, const BlockPlan& b) {
    return (3 * static_cast<std::size_t>(d) + 7 + 6 + 6) * b.len + 6 * b.pad;
  }

  BlockScratch(int d, const BlockPlan& b) : mem(doubles(d, b), 0.0) {
    double* m = mem.data();
    auto take = [&](std::size_t k) {
      double* r = m;
      m += k;
      return r;
    };
    const std::size_t len = b.len;
    for (int k = 0; k < d; ++k) {
      left[k] = take(len);
      right[k] = take(len);
      p[k] = take(len);
    }
    hhat = take(len);
    alpha = take(len);
    ham.s = take(len);
    ham.dot = take(len);
    ham.nn = take(len);
    ham.sp = take(len);
    ham.sm = take(len);
    ghosts = take(6 * len);
    pad_in = take(b.pad);
    pad_left = take(b.pad);
    pad_right = take(b.pad);
    weno = take(3 * b.pad);
    for (int k = 0; k < 3; ++k) {
      beta_cur[k] = take(len);
      beta_next[k] = take(len);
    }
  }
};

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
  void validate();
  void compile_stage(StageState& s, std::size_t index);
  Compiled compile(const Source& src, std::size_t stage, std::string name, bool coefficient);
  void evaluate(Compiled& c, double t, std::size_t stage);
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
std::optional<std::size_t> latest_stage_read(const Source& s) {
  if (s.kind == Source::Kind::stage_value) return s.stage;
  std::optional<std::size_t> m;
  if (s.kind == Source::Kind::stage_field)
    for (std::size_t r : s.reads)
      if (!m || r > *m) m = r;
  if ((s.kind == Source::Kind::min_of || s.kind == Source::Kind::max_of) && s.args)
    for (const Source& a : *s.args)
      if (const auto r = latest_stage_read(a); r && (!m || *r > *m)) m = r;
  return m;
}

template <class F>
void GroupSolver::for_slabs(F&& f) {
  const std::function<void(std::size_t, std::size_t)> job = [&](std::size_t k, std::size_t w) { f(slabs_[k], w); };
  pool_->run(slabs_.size(), job);
}

void GroupSolver::validate() {
  if (group_.empty()) throw SolveError(0, "empty stage group");
  if (!(settings_.cfl > 0.0 && std::isfinite(settings_.cfl)))
    throw SolveError(0, fmt::format("CFL number must be positive, got {}", settings_.cfl));
  if (settings_.rk_order < 1 || settings_.rk_order > 3)
    throw SolveError(0, fmt::format("Runge-Kutta order must be 1, 2 or 3, got {}", settings_.rk_order));
  if (settings_.threads < 0) throw SolveError(0, fmt::format("threads must be >= 0, got {}", settings_.threads));
  const double t0 = group_[0].t0, t1 = group_[0].t1;
  for (std::size_t k = 0; k < group_.size(); ++k) {
    const Stage& st = group_[k];
    const std::string who = fmt::format("stage {} ('{}')", k, st.name);
    if (!(std::isfinite(st.t0) && std::isfinite(st.t1) && st.t0 < st.t1))
      throw SolveError(k, fmt::format("{}: time slice [{}, {}] needs finite t0 < t1", who, st.t0, st.t1));
    if (st.t0 != t0 || st.t1 != t1)
      throw SolveError(k, fmt::format("{}: lockstep stages share one time slice; [{}, {}] differs from [{}, {}]", who,
                                      st.t0, st.t1, t0, t1));
    if (!st.dynamics) throw SolveError(k, who + ": no dynamics");
    const Dynamics& d = *st.dynamics;
    if (d.n != static_cast<std::size_t>(grid_.dims()))
      throw SolveError(k, fmt::format("{}: dynamics have {} states but the grid has {} axes", who, d.n, grid_.dims()));
    if (d.f0.size() != d.n || d.G.size() != d.n * d.nu || d.D.size() != d.n * d.nd)
      throw SolveError(k, fmt::format("{}: dynamics need {} f0, {} G and {} D sources, got {}, {}, {}", who, d.n,
                                      d.n * d.nu, d.n * d.nd, d.f0.size(), d.G.size(), d.D.size()));
    if (d.U.dim() != d.nu)
      throw SolveError(k, fmt::format("{}: control set has dimension {}, the dynamics {} controls", who, d.U.dim(), d.nu));
    if (d.Dset.dim() != d.nd)
      throw SolveError(k, fmt::format("{}: disturbance set has dimension {}, the dynamics {} disturbances", who,
                                      d.Dset.dim(), d.nd));
    if (auto e = d.U.validate(); !e.empty()) throw SolveError(k, who + ": control set: " + e);
    if (auto e = d.Dset.validate(); !e.empty()) throw SolveError(k, who + ": disturbance set: " + e);
    for (double to : st.output_times)
      if (!(to >= st.t0 && to <= st.t1))
        throw SolveError(k, fmt::format("{}: output time {} is outside [{}, {}]", who, to, st.t0, st.t1));
    for (const Source* s : {&st.target, &st.constraint, &st.terminal})
      if (const auto bad = latest_stage_read(*s); bad && *bad >= k)
        throw SolveError(k, fmt::format("{}: a tube may read only an earlier stage of the group, not stage {}", who,
                                        *bad));
  }
}

Compiled GroupSolver::compile(const Source& src, std::size_t stage, std::string name, bool coefficient) {
  Compiled c;
  c.kind = src.kind;
  c.value = src.value;
  c.stage = src.stage;
  c.name = std::move(name);
  c.coefficient = coefficient;
  const std::size_t n = grid_.size();
  switch (src.kind) {
    case Source::Kind::constant:
      if (std::isnan(src.value) || (coefficient && !std::isfinite(src.value)))
        throw SolveError(stage, fmt::format("stage {}: {} is the constant {}", stage, c.name, src.value));
      break;
    case Source::Kind::field: {
      if (!src.data || src.data->size() != n)
        throw SolveError(stage, fmt::format("stage {}: {} has {} values, the grid {} nodes", stage, c.name,
                                            src.data ? src.data->size() : 0, n));
      c.data = src.data->data();
      for (std::size_t i = 0; i < n; ++i) {
        const double x = c.data[i];
        if (std::isnan(x) || (coefficient && !std::isfinite(x)))
          throw SolveError(stage, fmt::format("stage {}: {} is {} at node {} {}", stage, c.name, x, i, where(grid_, i)));
      }
      break;
    }
    case Source::Kind::time_field:
      if (!src.callback) throw SolveError(stage, fmt::format("stage {}: {} has no callback", stage, c.name));
      c.callback = src.callback;
      c.buffer.assign(n, 0.0);
      c.data = c.buffer.data();
      break;
    case Source::Kind::stage_value:
      if (coefficient) throw SolveError(stage, fmt::format("stage {}: {} cannot be a stage value", stage, c.name));
      break;
    case Source::Kind::min_of:
    case Source::Kind::max_of:
      if (coefficient) throw SolveError(stage, fmt::format("stage {}: {} cannot be a min/max of sources", stage, c.name));
      if (!src.args || src.args->empty())
        throw SolveError(stage, fmt::format("stage {}: {} is a min/max of nothing", stage, c.name));
      for (std::size_t k = 0; k < src.args->size(); ++k)
        c.args.push_back(compile((*src.args)[k], stage, fmt::format("{} operand {}", c.name, k), false));
      c.buffer.assign(n, 0.0);
      c.data = c.buffer.data();
      break;
    case Source::Kind::stage_field:
      if (coefficient) throw SolveError(stage, fmt::format("stage {}: {} cannot read stage values", stage, c.name));
      if (!src.stage_callback) throw SolveError(stage, fmt::format("stage {}: {} has no callback", stage, c.name));
      c.reads = src.reads;
      c.stage_callback = src.stage_callback;
      c.buffer.assign(n, 0.0);
      c.data = c.buffer.data();
      break;
  }
  return c;
}

void GroupSolver::evaluate(Compiled& c, double t, std::size_t stage) {
  if (c.kind != Source::Kind::time_field || c.evaluated_at == t) return;
  c.callback(t, std::span<double>(c.buffer));
  c.evaluated_at = t;
  const std::size_t n = c.buffer.size();
  const double* x = c.buffer.data();
  int bad = 0;
  if (c.coefficient) {
    for (std::size_t i = 0; i < n; ++i) bad |= static_cast<int>(!(std::fabs(x[i]) <= std::numeric_limits<double>::max()));
  } else {
    for (std::size_t i = 0; i < n; ++i) bad |= static_cast<int>(x[i] != x[i]);
  }
  if (bad) {
    for (std::size_t i = 0; i < n; ++i)
      if (std::isnan(x[i]) || (c.coefficient && !std::isfinite(x[i])))
        throw SolveError(stage, fmt::format("stage {}: {} is {} at t={} at node {} {}", stage, c.name, x[i], t, i,
                                            where(grid_, i)));
  }
}

void GroupSolver::evaluate_coefficients(StageState& s, double t) {
  if (!s.coef_time_dependent) return;
  for (auto& c : s.f0) evaluate(c, t, s.index);
  for (auto& c : s.G) evaluate(c, t, s.index);
  for (auto& c : s.D) evaluate(c, t, s.index);
}

void GroupSolver::compile_stage(StageState& s, std::size_t index) {
  const Stage& st = group_[index];
  const Dynamics& d = *st.dynamics;
  s.index = index;
  s.stage = &st;
  s.dyn = &d;
  for (std::size_t i = 0; i < d.n; ++i) s.f0.push_back(compile(d.f0[i], index, fmt::format("f0[{}]", i), true));
  for (std::size_t i = 0; i < d.n; ++i)
    for (std::size_t j = 0; j < d.nu; ++j)
      s.G.push_back(compile(d.G[i * d.nu + j], index, fmt::format("G[{}][{}]", i, j), true));
  for (std::size_t i = 0; i < d.n; ++i)
    for (std::size_t j = 0; j < d.nd; ++j)
      s.D.push_back(compile(d.D[i * d.nd + j], index, fmt::format("D[{}][{}]", i, j), true));
  s.r = compile(st.target, index, "target r", false);
  s.q = compile(st.constraint, index, "constraint q", false);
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
    case Source::Kind::time_field: evaluate(c, t, stage); return c.data;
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
  Compiled l = compile(st.terminal, s.index, "terminal l", false);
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
            // free by now: hhat (combined), p (H evaluated), left/right (dissipation added)
            box_range(grid_, blocks_.m, v0, off, len, sc.hhat, sc.p[0], sc.left[0], sc.right[0]);
            clip_near(o, len, near, sc.hhat, sc.p[0]);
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
  // after the last step (v == r or v == q), the step keeps V within the
  // range of V over the 3^d box of nodes around it (under the CFL condition
  // the exact step reads V only there). Both masks depend only on the state.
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
  validate();
  const std::uint64_t need = estimate_memory_bytes(grid_, group_, settings_);
  std::uint64_t limit = settings_.max_memory_bytes;
  if (limit == 0) limit = physical_memory_bytes();
  if (limit != 0 && need > limit)
    throw SolveError(0, fmt::format("the solve needs about {} ({} bytes) of memory, over the limit of {} ({} bytes) "
                                    "on {} nodes; use a coarser grid or raise the limit",
                                    format_bytes(need), need, format_bytes(limit), limit, grid_.size()));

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

double source_at(const Source& s, const Grid& grid, std::size_t node, double t) {
  switch (s.kind) {
    case Source::Kind::constant: return s.value;
    case Source::Kind::field: return (*s.data)[node];
    case Source::Kind::time_field: {
      std::vector<double> buf(grid.size());
      s.callback(t, buf);
      return buf[node];
    }
    case Source::Kind::stage_value:
    case Source::Kind::min_of:
    case Source::Kind::max_of:
    case Source::Kind::stage_field: break;
  }
  throw std::invalid_argument("a stage value or min/max is not a coefficient");
}

}  // namespace

std::uint64_t estimate_memory_bytes(const Grid& grid, const MemoryCounts& counts, const SolverSettings& settings) {
  const std::uint64_t arr = static_cast<std::uint64_t>(grid.size()) * sizeof(double);
  std::uint64_t total = 0;
  total += arr * counts.stages * (settings.rk_order >= 2 ? 3 : 2);  // v and the Runge-Kutta buffers
  total += arr * counts.fields;
  total += static_cast<std::uint64_t>(counts.stages) * edge_bounds_doubles(grid) * sizeof(double);
  total += arr * counts.snapshots;
  if (settings.local_bounds)  // the binding and near masks
    total += static_cast<std::uint64_t>(counts.stages) * grid.size() * 2;
  if (grid.dims() > 0)
    total += static_cast<std::uint64_t>(settings.threads > 0 ? static_cast<unsigned>(settings.threads)
                                                             : std::max(1u, std::thread::hardware_concurrency())) *
             BlockScratch::doubles(grid.dims(), BlockPlan(grid)) * sizeof(double);
  return total;
}

std::uint64_t estimate_memory_bytes(const Grid& grid, std::span<const Stage> group, const SolverSettings& settings) {
  MemoryCounts c;
  c.stages = group.size();
  std::function<void(const Source&)> source = [&](const Source& s) {
    if (s.kind != Source::Kind::constant && s.kind != Source::Kind::stage_value) ++c.fields;
    if (s.args)
      for (const Source& a : *s.args) source(a);
  };
  for (const Stage& st : group) {
    if (st.dynamics) {
      for (const auto& s : st.dynamics->f0) source(s);
      for (const auto& s : st.dynamics->G) source(s);
      for (const auto& s : st.dynamics->D) source(s);
    }
    source(st.target);
    source(st.constraint);
    source(st.terminal);
    std::vector<double> outs = st.output_times;
    std::sort(outs.begin(), outs.end());
    outs.erase(std::unique(outs.begin(), outs.end()), outs.end());
    c.snapshots += outs.size();
  }
  return estimate_memory_bytes(grid, c, settings);
}

GroupResult solve_group(const Grid& grid, std::span<const Stage> group, const SolverSettings& settings) {
  GroupSolver solver(grid, group, settings);
  return solver.solve();
}

GroupResult solve_stage(const Grid& grid, const Stage& stage, const SolverSettings& settings) {
  return solve_group(grid, std::span<const Stage>(&stage, 1), settings);
}

AffineCoefficients coefficients_at(const Dynamics& dyn, const Grid& grid, std::size_t node, double t) {
  AffineCoefficients c;
  for (const auto& s : dyn.f0) c.f0.push_back(source_at(s, grid, node, t));
  for (const auto& s : dyn.G) c.G.push_back(source_at(s, grid, node, t));
  for (const auto& s : dyn.D) c.D.push_back(source_at(s, grid, node, t));
  return c;
}

namespace {
double source_at_point(const Source& s, const Grid& grid, std::span<const double> x, double t) {
  switch (s.kind) {
    case Source::Kind::constant: return s.value;
    case Source::Kind::field: return interpolate(grid.axes(), *s.data, x);
    case Source::Kind::time_field: {
      std::vector<double> buf(grid.size());
      s.callback(t, buf);
      return interpolate(grid.axes(), buf, x);
    }
    case Source::Kind::stage_value:
    case Source::Kind::min_of:
    case Source::Kind::max_of:
    case Source::Kind::stage_field: break;
  }
  throw std::invalid_argument("a stage value or min/max is not a coefficient");
}
}  // namespace

AffineCoefficients coefficients_at_point(const Dynamics& dyn, const Grid& grid, std::span<const double> x, double t) {
  AffineCoefficients c;
  for (const auto& s : dyn.f0) c.f0.push_back(source_at_point(s, grid, x, t));
  for (const auto& s : dyn.G) c.G.push_back(source_at_point(s, grid, x, t));
  for (const auto& s : dyn.D) c.D.push_back(source_at_point(s, grid, x, t));
  return c;
}

namespace {
std::vector<double> transpose_times(const std::vector<double>& M, std::size_t n, std::size_t m,
                                    std::span<const double> p) {
  std::vector<double> c(m, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < m; ++j) c[j] += M[i * m + j] * p[i];
  return c;
}
}  // namespace

double hamiltonian(const Dynamics& dyn, const AffineCoefficients& c, std::span<const double> p) {
  double h = 0.0;
  for (std::size_t i = 0; i < dyn.n; ++i) h += p[i] * c.f0[i];
  h += support(dyn.U, transpose_times(c.G, dyn.n, dyn.nu, p));
  std::vector<double> dp = transpose_times(c.D, dyn.n, dyn.nd, p);
  for (double& x : dp) x = -x;
  h -= support(dyn.Dset, dp);
  return h;
}

std::vector<double> optimal_control(const Dynamics& dyn, const AffineCoefficients& c, std::span<const double> grad) {
  return argmax(dyn.U, transpose_times(c.G, dyn.n, dyn.nu, grad));
}

std::vector<double> worst_disturbance(const Dynamics& dyn, const AffineCoefficients& c,
                                      std::span<const double> grad) {
  return argmin(dyn.Dset, transpose_times(c.D, dyn.n, dyn.nd, grad));
}

std::vector<double> optimal_control(const Dynamics& dyn, const Grid& grid, std::span<const double> grad,
                                    std::span<const double> x, double t) {
  return optimal_control(dyn, coefficients_at_point(dyn, grid, x, t), grad);
}

std::vector<double> worst_disturbance(const Dynamics& dyn, const Grid& grid, std::span<const double> grad,
                                      std::span<const double> x, double t) {
  return worst_disturbance(dyn, coefficients_at_point(dyn, grid, x, t), grad);
}

}  // namespace hjc::rt
