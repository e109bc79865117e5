#pragma once
// The runtime's input: one GRA stage (or a lockstep group of stages) as the
// compiler lowers it. Everything here is data over a Grid; the runtime never
// sees expressions.
//
// Sign conventions (the whole runtime):
//   * V(x, t) > 0 is good: from x at time t the controller can guarantee the
//     task; V < 0: the disturbance can make it fail.
//   * The control u maximizes, the disturbance d minimizes:
//       H(x, t, p) = max_{u in U} min_{d in D} p . f(x, u, d, t)
//                  = p . f0 + sigma_U(G^T p) - sigma_D(-D^T p).
//   * Time runs BACKWARD: a stage is solved from its terminal time t1 down to
//     t0. The PDE is  v_t + H(x, t, grad v) = 0  (projected, see Stage).
//   * Arrays over the grid are flat, row-major, axis 0 outermost, the last
//     axis unit-stride (Grid::flat), one double per node.

#include "runtime/grid.hpp"
#include "runtime/input_set.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hjc::rt {

struct EdgeGhosts;  // edge_bounds.hpp
struct Subdomain;   // communicator.hpp

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Fills `out` (Grid::size() values, flat layout) with a field at time t.
/// Called by the runtime once per evaluation time, over the whole grid; it
/// must be deterministic and may be called from the solver's thread only.
using FieldCallback = std::function<void(double t, std::span<double> out)>;

/// Like FieldCallback, for a tube that also reads other stages of its
/// lockstep group: stage_values[i] is V_{reads[i]}(., t) (Grid::size()
/// values each) at the same t.
using StageFieldCallback = std::function<void(double t, std::span<const std::span<const double>> stage_values,
                                              std::span<double> out)>;

/// A coefficient of the dynamics or a tube of a stage: where its values come
/// from. The compiler constant-folds and classifies; the runtime exploits it:
///   constant     one number (may be +-inf for tubes; 0 coefficients are
///                skipped entirely in the Hamiltonian)
///   field        one array for the whole stage (independent of t)
///   axis_field   a field that depends on one axis only (independent of t):
///                that axis's extent(axis) values, one per node along it
///                (coefficients only; the Hamiltonian's kernels spread it
///                over each block, so it costs no array of the grid's size)
///   sub_field    tubes only: a field that depends on some axes only
///                (independent of t), `axes` (increasing): its values on the
///                grid those axes span, row-major over them in axis order
///                (sub_field.hpp); the solver spreads them over each block it
///                projects, so it costs no array of the grid's size
///   time_field   a callback evaluated over the whole grid at each time the
///                solver needs (coefficients: every Runge-Kutta stage time,
///                and t - dt/2, t - dt for the CFL bound over the step: up to
///                6 calls per step; tubes: every step's new time and t1)
///   stage_value  tubes and terminal only: the value V_k(., t) of stage k of
///                the same lockstep group at the same t (k must come earlier
///                in the group; the two advance together on one time grid)
///   min_of, max_of  tubes and terminal only: the node-wise min / max of
///                other sources at the same t (e.g. the reach-always-avoid
///                target r = min(S2(x, t), W(x, t)) with W a stage value);
///                evaluated once per step over the whole grid, except a min
///                or max of sub fields only (is_sub_fold): that one is kept
///                as its operands and folded over each block the solver
///                reads, as a sub field is spread (the warehouse's target
///                max(rA, rB): two fields of two axes, no array of the grid)
///   stage_field  tubes and terminal only: a callback that reads the values of
///                earlier stages of the group at the same t (any expression of
///                them, e.g. a composite lockstep target), once per step
struct Source {
  enum class Kind { constant, field, axis_field, time_field, stage_value, min_of, max_of, stage_field, sub_field };
  Kind kind = Kind::constant;
  double value = 0.0;                              ///< constant
  std::shared_ptr<const std::vector<double>> data; ///< field (Grid::size() values); axis_field (extent(axis))
  int axis = -1;                                   ///< axis_field: the axis it varies along
  std::vector<int> axes;                           ///< sub_field: the axes it varies along (increasing)
  FieldCallback callback;                          ///< time_field
  std::size_t stage = 0;                           ///< stage_value: index in the group
  std::shared_ptr<const std::vector<Source>> args; ///< min_of / max_of: the operands
  std::vector<std::size_t> reads;                  ///< stage_field: the stages it reads (group indices)
  StageFieldCallback stage_callback;               ///< stage_field

  static Source constant(double v);
  static Source field(std::vector<double> values);
  static Source field(std::shared_ptr<const std::vector<double>> values);
  /// A coefficient that varies along `axis` only: values[i] at node i of that axis.
  static Source axis_field(int axis, std::vector<double> values);
  /// A tube that varies along `axes` only (increasing): values row-major
  /// over them, one per combination of their indices (sub_field.hpp).
  static Source sub_field(std::vector<int> axes, std::vector<double> values);
  static Source time_field(FieldCallback f);
  static Source stage_value(std::size_t stage_index_in_group);
  /// Node-wise min / max; constant operands are folded (all constant: a constant).
  static Source min_of(std::vector<Source> operands);
  static Source max_of(std::vector<Source> operands);
  static Source stage_field(std::vector<std::size_t> reads, StageFieldCallback f);

  bool is_constant() const { return kind == Kind::constant; }
  bool is_zero() const { return kind == Kind::constant && value == 0.0; }
};

/// A min_of / max_of whose operands are all sub fields, at most
/// SubField::kMaxParts of them (sub_field.hpp's fold): fixed in time, and
/// costing their values only.
bool is_sub_fold(const Source& s);

/// Control- and disturbance-affine dynamics  x' = f0(x,t) + G(x,t) u + D(x,t) d,
/// u in U (maximizer), d in D (minimizer). Sizes: f0 has n sources, G has
/// n * nu (row-major: G[i * nu + j] multiplies u_j in x_i'), D has n * nd.
/// n must equal the grid's dims(); U.dim() == nu, Dset.dim() == nd.
struct Dynamics {
  std::size_t n = 0, nu = 0, nd = 0;
  std::vector<Source> f0;  ///< n
  std::vector<Source> G;   ///< n * nu, row-major
  std::vector<Source> D;   ///< n * nd, row-major
  InputSet U;              ///< control set (dimension nu)
  InputSet Dset;           ///< disturbance set (dimension nd)

  /// n zero drifts, zero G (n x nu) and D (n x nd); fill in what is nonzero.
  static Dynamics zeros(std::size_t n, std::size_t nu, std::size_t nd);
  Source& g(std::size_t i, std::size_t j) { return G[i * nu + j]; }
  Source& dcoef(std::size_t i, std::size_t k) { return D[i * nd + k]; }
};

/// One GRA instance (r, q, l; t1) on the time slice [t0, t1]:
///   J(x, t) = max{ max_{s in [t,t1]} min{ r(x(s),s), min_{tau in [t,s]} q(x(tau),tau) },
///                  min{ l(x(t1)), min_{tau in [t,t1]} q(x(tau),tau) } }
/// solved backward from  v(., t1) = min(q(., t1), max(r(., t1), l))  by
/// explicit steps of v_t + H = 0 from t to t - dt, each followed by the
/// projection  v <- min(q(., t - dt), max(r(., t - dt), v)).
/// Infinite tubes are fine (r = -inf: no target, q = +inf: no constraint);
/// The step bounds a stage's solve ended with (stage_solver.cpp, "Bounds"):
/// V stayed within [lo, hi] at every step.
struct StepBounds {
  double lo = 0.0, hi = 0.0;
};

/// the terminal value min(q, max(r, l)) must be finite at every node.
struct Stage {
  std::string name;                        ///< for messages and progress
  double t0 = 0.0, t1 = 0.0;               ///< slice, t0 < t1
  std::shared_ptr<const Dynamics> dynamics;
  Source target = Source::constant(-kInf);     ///< r(x, t)
  Source constraint = Source::constant(kInf);  ///< q(x, t)
  Source terminal = Source::constant(-kInf);   ///< l(x): any source, evaluated at t1
  /// Times in [t0, t1] at which to keep a snapshot of V (any order,
  /// duplicates ignored); the time steps land on each exactly. t0 is always
  /// returned (StageResult::value_t0) and need not be listed.
  std::vector<double> output_times;
  /// When l is a downstream stage's value: that stage's ghosts of it
  /// (StageResult::edge_ghosts), so the edges extend it as it was extended.
  std::shared_ptr<const EdgeGhosts> terminal_ghosts{};
  /// Whether StageResult::edge_ghosts are made: some later stage reads this
  /// stage's value as its terminal l. (They are 3 doubles per node of every
  /// end face, made after the last step: 21 MiB on the quadrotor's gallery
  /// grid, which nothing reads when no stage does.)
  bool keep_edge_ghosts = true;
  /// ... and its step bounds (StageResult::step_bounds), which this stage's
  /// bounds then include: a stage split in time solves as the whole did.
  std::optional<StepBounds> terminal_bounds{};
  /// Solved to convergence (an unbounded window of a time-invariant
  /// problem; convergence.hpp): set, the solve stops at the first time
  /// t1 - k window (k = 1, 2, ...) where V changed by at most `tolerance`
  /// at every node over the last window, and V there is the stage's value
  /// at t0; t1 - t0 is then the longest it may take. Every stage of a
  /// lockstep group has the same (or none); the coefficients and tubes may
  /// not depend on t; no snapshots but at t1.
  struct Convergence {
    double tolerance = 1e-4;
    double window = 1.0;
    /// The tolerance holds at the nodes where |V| <= band (inf: every node).
    double band = kInf;
  };
  std::optional<Convergence> converge{};
};

enum class Scheme { upwind1, eno2, eno3, weno5 };
enum class Dissipation {
  global_lf,  ///< alpha_i = max over the grid of the bound on |f_i| (once per coefficient time)
  local_lf,   ///< alpha_i = the bound on |f_i| at the node
};

/// The floating-point type the solver computes and holds V in. float32:
/// value arrays, Runge-Kutta buffers, scratch and the hot kernels in float
/// (half the bytes per node, twice the vector lanes); the time step, the
/// CFL bound, the step bounds and the sources stay double. Never with
/// -ffast-math: +-inf tubes and NaN detection behave as in double.
enum class Precision { float64, float32 };

/// Numerical settings; the defaults are the established solvers' defaults.
struct SolverSettings {
  Scheme scheme = Scheme::weno5;
  Dissipation dissipation = Dissipation::global_lf;
  int rk_order = 3;          ///< TVD Runge-Kutta order: 1, 2 or 3 (Shu-Osher)
  Precision precision = Precision::float64;  ///< what V is computed in
  double cfl = 0.75;         ///< dt * sum_i alpha_i / dx_i <= cfl
  int threads = 1;           ///< worker threads, 0: one per hardware thread (results are bitwise identical for any count)
  std::uint64_t max_memory_bytes = 0;  ///< 0: the machine's physical memory
  /// Near the nodes the target or the constraint sets, a step moves V no
  /// further than the dynamics reach in one step (local_bounds.hpp). Off:
  /// for comparisons only (hjc-bench measures its cost).
  bool local_bounds = true;
  /// Called after every time step of the group: (stage index in the group,
  /// new time t, steps taken so far). Cheap; called from the solver's thread.
  std::function<void(std::size_t stage, double t, std::size_t steps)> progress;
  /// A distributed solve (communicator.hpp): this rank's part of the grid and
  /// its neighbours. The grid given to solve_group is then domain->part, and
  /// every array (fields, V, results) covers the part, halos included. The
  /// values are bitwise those of the one-process solve at the same nodes.
  /// Null: one process.
  std::shared_ptr<const Subdomain> domain;
  /// Where the stages' snapshots go (stage index in the group, time, V over
  /// the grid in double). Set: each snapshot is handed over when it is
  /// computed, from the solver's thread, and not kept (StageResult::outputs
  /// stays empty; the memory estimate counts none). Unset: they are kept.
  /// In a distributed solve every rank calls it at the same steps.
  std::function<void(std::size_t stage, double t, std::span<const double> values)> snapshot_sink;
};

/// A scheme and its name.
struct SchemeName {
  std::string_view name;
  Scheme scheme;
};
/// Every scheme by name, lowest order first: upwind1, eno2, eno3, weno5. The
/// one vocabulary of schemes: parse_scheme and to_string here, the spec
/// language's `scheme` (compiler/model/solve_block.hpp) and the CLI's
/// --scheme choices are read from it.
std::span<const SchemeName> scheme_names();
/// The scheme of that name in scheme_names(), if any.
std::optional<Scheme> find_scheme(std::string_view name);
/// The names for a message: "upwind1, eno2, eno3 or weno5".
std::string scheme_list();
/// Parses a name of scheme_names(); throws std::invalid_argument "unknown
/// scheme 'NAME' (expected upwind1, eno2, eno3 or weno5)".
Scheme parse_scheme(const std::string& name);
const char* to_string(Scheme s);
/// The nodes the scheme reads on each side of a node for its derivative
/// (upwind1 1, eno2 2, eno3 and weno5 3): an axis needs 2 * that + 1 nodes
/// for a derivative that reads no value extrapolated beyond both ends.
std::size_t stencil_reach(Scheme s);

/// Parses "double" | "single"; throws std::invalid_argument.
Precision parse_precision(const std::string& name);
/// "double" or "single".
const char* to_string(Precision p);

}  // namespace hjc::rt
