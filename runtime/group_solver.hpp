#pragma once
// The lockstep group solver's state and its class, shared by the two files
// that implement it: group_setup.cpp (checks, compiling the stages, the
// Hamiltonian, the CFL bounds, tubes, the terminal value) and
// stage_solver.cpp (the time loop: steps, RK stages, blocks). Internal to
// the runtime: the API is solve_group() in stage_solver.hpp.

#include "runtime/aligned.hpp"
#include "runtime/block_coefficients.hpp"
#include "runtime/blocks.hpp"
#include "runtime/communicator.hpp"
#include "runtime/derivatives/stencil.hpp"
#include "runtime/edge_bounds.hpp"
#include "runtime/hamiltonian.hpp"
#include "runtime/parallel.hpp"
#include "runtime/projection.hpp"
#include "runtime/sources.hpp"
#include "runtime/stage_solver.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace hjc::rt::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// One stage of the group as the solver holds it; T (double or float) is
/// the precision of V, its Runge-Kutta buffers and the hot kernels.
template <class T>
struct StageState {
  std::size_t index = 0;
  const Stage* stage = nullptr;
  const Dynamics* dyn = nullptr;
  std::vector<Compiled> f0, G, D;
  Compiled r, q;
  bool coef_time_dependent = false;
  RowHamiltonianT<T> ham;       // the hot kernels' Hamiltonian, in T
  RowHamiltonian ham_exact;     // the same in double, for the CFL bound (update_alpha)
  std::vector<std::vector<T>> narrow;  // T = float: float copies of the coefficient fields (f0, G, D in order)
  // When a coefficient is an axis field: per worker, the Hamiltonian over a
  // block (block_coefficients.hpp); `exact` for ham_exact when T = float.
  // Empty: ham and ham_exact serve every block at its offset.
  std::vector<BlockCoefficients<T>> blocks;
  std::vector<BlockCoefficients<double>> blocks_exact;
  AlignedVector<T> v, w1, w2;  // 64-byte aligned (aligned.hpp)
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
  // per slab: the binding mask changed in the last step (near is then
  // recomputed; otherwise it is still the function of binding it was)
  std::vector<std::uint8_t> binding_changed;
  // Stage::converge: V at the last checkpoint, and how the windows went
  std::vector<double> checkpoint;
  double zero_set_time = 0.0;
};

template <class T>
class GroupSolver {
 public:
  using StageState = detail::StageState<T>;
  using BlockScratch = BlockScratchT<T>;

  GroupSolver(const Grid& grid, std::span<const Stage> group, const SolverSettings& settings)
      : grid_(grid), group_(group), settings_(settings), domain_(settings.domain.get()) {}
  /// Stages it owns: each terminal is released once V(., t1) is made.
  GroupSolver(const Grid& grid, std::vector<Stage>&& group, const SolverSettings& settings)
      : grid_(grid), owned_(std::move(group)), group_(owned_), settings_(settings), domain_(settings.domain.get()) {}

  GroupResult solve();

 private:
  std::uint64_t setup();
  std::vector<double> landmarks() const;
  std::pair<double, double> next_step(double t, double next);
  /// Stage::converge, at a checkpoint t: whether every stage has converged
  /// (the change of each over the last window, against the checkpoint,
  /// which then becomes V at t).
  bool converged(double t);
  /// Stage::converge: the solve reached t0 without converging.
  [[noreturn]] void not_converged(double t) const;
  double window_residual_ = 0.0;   // the largest change over the last window, all stages (the band's nodes)
  double window_largest_ = 0.0;    // ... at every node
  std::size_t window_at_ = 0;      // ... at this node (this rank's grid)
  GroupResult results(std::size_t steps, std::uint64_t need);
  void prepare_local_bounds(StageState& s);
  /// Whether this step must remake the near mask (the binding mask changed).
  static bool near_is_stale(const StageState& s);
  /// The near mask of one slab's layers; counts what it set in near_count_.
  void near_of_slab(StageState& s, const Slab& slab, std::size_t si, std::size_t w);
  /// After every slab ran near_of_slab: near_any, and the masks marked fresh.
  void near_done(StageState& s);
  void compile_stage(StageState& s, std::size_t index);
  void evaluate_coefficients(StageState& s, double t);
  void build_hamiltonian(StageState& s);
  void update_alpha(StageState& s, double t, bool merge = false);
  const double* tube_values(Compiled& c, double t, std::size_t stage);
  TubeView tube_view(Compiled& c, double t, std::size_t stage);
  void terminal(StageState& s);
  /// StageResult::edge_ghosts of a solved stage (traced where it can).
  EdgeGhosts edge_ghosts_of(const StageState& s) const;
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
  /// One RK stage over the grid. `near`: the slabs also remake the near mask
  /// (a first stage that is not the last: the binding mask is not written
  /// until the last stage, so the slabs may read each other's).
  void rk_stage(StageState& s, const T* in, T* out, double a, double b, double dt, double t,
                Projection* proj = nullptr, GhostRanges* ghosts = nullptr, bool near = false);
  void block_derivatives(StageState& s, BlockScratch& sc, const T* in, std::size_t blk, std::size_t off,
                         const T* inv_dx);
  /// O: T, or double for a float solver (the block's values before they are stored).
  template <class O>
  void finish_block(StageState& s, BlockScratch& sc, Projection& proj, std::size_t si, std::size_t w,
                    std::size_t off, O* o, double dt, const double* inv_dx);
  /// T = float: the coefficient fields' float copies, anew (after they were evaluated).
  void narrow_coefficients(StageState& s);
  void step(StageState& s, double t, double dt, double t_new);
  /// Moves the slab boundaries toward equal measured cost (every kBalanceSteps steps).
  void balance();
  static constexpr std::size_t kBalanceSteps = 8;
  template <class F>
  void for_slabs(F&& f);
  /// V (or any node array) as double, in fresh memory faulted in by the slabs.
  std::vector<double> copy_out(const AlignedVector<T>& v);
  // A distributed solve (domain_ set): the halo layers of a node array from
  // the neighbouring ranks, and the figures every rank must agree on.
  void exchange(T* values) const;
  void exchange(std::uint8_t* values) const;
  /// The step bounds [bound_lo, bound_hi] over every rank.
  void agree_on_bounds(StageState& s) const;
  /// The smallest whole-grid index of an owned node at which `bad(i)` holds
  /// (i: a node of this rank's grid), over every rank; npos if none.
  template <class Bad>
  std::size_t first_owned(std::size_t begin, std::size_t end, Bad bad) const;
  /// Where node `at` is for a message: the whole grid's node and coordinates.
  std::string node_name(std::size_t at) const;

  /// After terminal(): the owned stages' terminals and their ghosts
  /// released, then the Runge-Kutta buffers allocated.
  void release_terminals();
  void allocate_rk_buffers(StageState& s);

  const Grid& grid_;
  std::vector<Stage> owned_;  // the stages, when the solver was given them to consume
  std::span<const Stage> group_;
  MemoryBreakdown memory_;    // the estimate's parts, at setup (before any source is released)
  const SolverSettings& settings_;
  const Subdomain* domain_ = nullptr;  // a distributed solve: this rank's part; null: one process
  std::vector<int> split_axes_;        // ... its split axes, in the order the halo exchange takes them
  std::vector<StageState> states_;
  std::vector<std::size_t> near_count_;  // per slab: nodes near_of_slab set
  std::optional<ThreadPool> pool_;
  std::vector<Slab> slabs_;
  std::vector<double> slab_seconds_;  // per slab: time in rk_stage since the last balance()
  std::vector<BlockScratch> scratch_;
  std::vector<WideScratch> wide_;  // T = float: per thread, double scratch (update_alpha, finish_block)
  std::vector<std::vector<double>> tube_scratch_;  // per thread: r and q of a block, when one is a sub field
  BlockPlan blocks_;
  std::size_t layers_ = 0;
  DerivativeRowKernelT<T> kernel_ = nullptr;
};

template <class T>
template <class F>
void GroupSolver<T>::for_slabs(F&& f) {
  const std::function<void(std::size_t, std::size_t)> job = [&](std::size_t k, std::size_t w) { f(slabs_[k], w); };
  pool_->run(slabs_.size(), job);
}

}  // namespace hjc::rt::detail
