#pragma once
// Solution: the value function of a compiled spec, in memory or loaded from
// a .h5 file (runtime/io/value_file.hpp), and what a user asks of it: the value and
// its gradient at a point, the verdict, the optimal control.
//
// Points are given in the grid's axis order (the spec's `state { ... }`
// order); value() and gradient() interpolate multilinearly between nodes
// (runtime/interpolate.hpp: periodic axes wrap, a point outside the grid
// throws rt::OutsideGrid). Times: t = 0 is the answer V(., 0); at any other
// t the answer's stage chain is interpolated linearly in t between its
// stored snapshots (times()).

#include "runtime/grid.hpp"
#include "runtime/interpolate.hpp"
#include "runtime/memory.hpp"
#include "runtime/io/value_file.hpp"
#include "runtime/pointwise.hpp"
#include "runtime/problem.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hjc {

struct Model;
struct Plan;

/// What the solve cost (filled by solve(); zeros for a loaded file).
struct SolveStats {
  std::size_t stages = 0;
  std::size_t steps = 0;            // time steps, summed over lockstep groups
  std::uint64_t node_updates = 0;   // nodes x steps x RK stages x stages, summed
  double wall_seconds = 0;          // of the stage solves
  std::uint64_t peak_memory_bytes = 0;  // largest solver memory estimate of one group (per rank)
  // A distributed solve: the ranks, how the grid was split ("2 x 1 x 1"),
  // the bytes of one halo exchange of a double array and the seconds this
  // rank spent exchanging halos.
  rt::MemoryBreakdown memory;       // where peak_memory_bytes go (that group's estimate, per rank)
  std::size_t memory_nodes = 0;     // the nodes it counts (a rank's part with its halos)
  int ranks = 1;
  std::string split;
  std::size_t halo_bytes = 0;
  double halo_seconds = 0;
  // An error estimate: the coarser grid's nodes per axis and the wall
  // seconds of its solve (before the main one; not in wall_seconds).
  std::vector<std::size_t> error_coarse_nodes;
  std::vector<std::size_t> error_coarser_nodes;  // the third grid (the observed order); empty without one
  double error_coarse_seconds = 0;
};

class Solution {
 public:
  Solution() = default;
  explicit Solution(rt::ValueFile data) : data_(std::move(data)) {}

  /// Reads a file written by save() / `hjc compile`; throws rt::ValueFileError.
  /// `with_stages` = false reads V(., 0) only (values at other times are then absent).
  static Solution load(const std::string& path, bool with_stages = true);
  /// Writes the .h5 file atomically (see rt::write_value_file).
  void save(const std::string& path, const std::function<bool()>& stop_requested = {}) const;

  const std::vector<rt::Axis>& axes() const { return data_.axes; }
  /// The axis names, in point order.
  std::vector<std::string> axis_names() const;
  /// The times at which values are stored (0 included).
  std::vector<double> times() const;
  const std::string& spec_name() const { return data_.spec_name; }
  /// True when the value is a sound under-approximation, not exact.
  bool is_bound() const { return data_.any_bound; }

  /// V(x, t) of the answer. t = 0 reads the answer's V(., 0); another t
  /// reads the answer-chain stage whose slice holds t, interpolated linearly
  /// in t between its stored snapshots. Throws rt::OutsideGrid,
  /// std::invalid_argument (wrong number of coordinates, or no stored value
  /// that covers t: the message says how to store more).
  double value(const std::vector<double>& x, double t = 0.0) const;
  /// The answer's value array at t (node_count values, row-major), by the
  /// same time rule: a stored snapshot, or the blend of the two around t.
  std::vector<double> values(double t) const;
  /// grad_x V(x, t), one component per axis (the same time rule).
  Eigen::VectorXd gradient(const std::vector<double>& x, double t = 0.0) const;
  /// V > 0: the controller can guarantee the spec from (x, t).
  bool satisfiable(const std::vector<double>& x, double t = 0.0) const { return value(x, t) > 0.0; }

  /// Whether the file holds an error estimate (compiled with --error-estimate).
  bool has_error_estimate() const { return data_.error.has_value(); }
  /// The order p of e ~ h^p the estimate assumes (refinement_factor()); 1 without an estimate.
  double error_order() const { return data_.error ? data_.error->order : 1.0; }
  /// The error estimate e(x, t) >= 0 of value(x, t): the largest e of the
  /// grid cell that holds x (its 2^d corners; at a node, e there), and
  /// between two snapshots the larger of theirs. Throws as value() does,
  /// and std::invalid_argument when the file has no error estimate.
  double error(const std::vector<double>& x, double t = 0.0) const;
  /// The same for stage k at its own time t (stage_value()).
  double stage_error(std::size_t k, const std::vector<double>& x, double t) const;

  /// V of stage k (0-based, solve order; `data().stages[k]`) at x and the
  /// stage's own time t (relative for stages solved once), interpolated
  /// linearly in t between its snapshots; and its gradient. Throws
  /// std::invalid_argument when the stage stores no snapshots around t.
  double stage_value(std::size_t k, const std::vector<double>& x, double t) const;
  /// Stage k's value array at its time t (the same rule as stage_value).
  std::vector<double> stage_values(std::size_t k, double t) const;
  Eigen::VectorXd stage_gradient(std::size_t k, const std::vector<double>& x, double t) const;
  /// The answer-chain stage that acts at t going forward (t0 <= t < t1, or
  /// t == t1 of the last); none when the answer is not one chain (a max of
  /// separately solved values, or a state formula).
  std::optional<std::size_t> answer_stage_at(double t) const;
  /// The memory construction (docs/memory.md): its task names, in the
  /// order the file labels memory states with (empty when the plan has none).
  std::vector<std::string> memory_tasks() const;
  /// The label "{a, b}" of the achieved set `names` (any order; each a task
  /// of memory_tasks(), else std::invalid_argument naming them).
  std::string memory_label(const std::vector<std::string>& names) const;
  /// Whether achieving the set labelled `label` already satisfies the spec.
  bool memory_done(const std::string& label) const;
  /// The stage of memory state `label` acting at t (t0 <= t < t1, or the
  /// latest t1), if one is stored.
  std::optional<std::size_t> memory_stage_at(const std::string& label, double t) const;

  /// The optimal control u*(x, t) = argmax over U of grad V . G(x, t) u and
  /// the worst disturbance d*(x, t) = argmin over D of grad V . D(x, t) d,
  /// with grad V of the answer-chain stage acting at t (stage_gradient,
  /// interpolated in x and t) and the coefficients at x itself. Box and ball
  /// factors use their closed forms (ties: the centre). Needs the dynamics:
  /// a Solution from solve() has them, a loaded one rebuilds them from the
  /// spec text stored in the file; attach_dynamics() supplies others.
  Eigen::VectorXd control(const std::vector<double>& x, double t = 0.0) const;
  Eigen::VectorXd disturbance(const std::vector<double>& x, double t = 0.0) const;
  /// The same for a given gradient (of any stage, see behaviour/controller.hpp).
  Eigen::VectorXd control_for(const Eigen::VectorXd& grad, const std::vector<double>& x, double t) const;
  Eigen::VectorXd disturbance_for(const Eigen::VectorXd& grad, const std::vector<double>& x, double t) const;
  /// f0, G, D at (x, t): the spec's expressions evaluated at x itself when
  /// the solution has the spec, else the attached dynamics interpolated
  /// between the nodes (rt::coefficients_at_point).
  rt::AffineCoefficients coefficients(const std::vector<double>& x, double t) const;
  /// x' = f0 + G u + D d at (x, t).
  Eigen::VectorXd velocity(const std::vector<double>& x, const Eigen::VectorXd& u, const Eigen::VectorXd& d,
                           double t) const;
  /// The control and disturbance sets (U, D) and sizes of the dynamics.
  const rt::Dynamics& dynamics() const;
  bool has_dynamics() const { return dynamics_ || model_ || !data_.spec_text.empty(); }
  /// Gives the solution dynamics supplied in C++ (for control()); the spec's
  /// expressions, when there are some, are then no longer used.
  void attach_dynamics(std::shared_ptr<const rt::Dynamics> dynamics);
  /// The model the solution was compiled from (solve() sets it; a loaded
  /// file rebuilds it from its spec text on first use). Throws
  /// std::logic_error when there is neither.
  const Model& model() const;
  void set_model(std::shared_ptr<const Model> model);
  /// The plan the values were computed with: solve() sets it; a loaded
  /// file re-plans its model once, on first use, with the options its plan
  /// JSON records (`bound`, `clock_samples`, the memories' task counts for
  /// the memory limit), and checks that the stages'
  /// slices are the stored ones (std::invalid_argument "recompile the spec
  /// with this hjc" otherwise). The one place a file is re-planned.
  const Plan& plan() const;
  void set_plan(std::shared_ptr<const Plan> plan);

  /// A point from "name -> coordinate" (every axis exactly once); throws
  /// std::invalid_argument naming unknown or missing axes.
  std::vector<double> point(const std::map<std::string, double>& coords) const;

  /// A solve that wrote its file as it went (SolveOptions::output_file)
  /// keeps V(., 0) and the stages' layout, not their snapshots: this is
  /// that file ("" otherwise), where Solution::load reads them.
  const std::string& streamed_to() const { return streamed_to_; }
  void set_streamed_to(std::string path) { streamed_to_ = std::move(path); }

  const rt::ValueFile& data() const { return data_; }
  rt::ValueFile& data() { return data_; }
  SolveStats stats;

 private:
  /// Two snapshots around a time and the weight of the second.
  struct Bracket {
    const rt::ValueSnapshot* a = nullptr;
    const rt::ValueSnapshot* b = nullptr;
    double w = 0.0;
  };
  Bracket answer_bracket(double t) const;
  Bracket stage_bracket(std::size_t k, double t) const;
  double value_in(const Bracket& br, const std::vector<double>& x) const;
  Eigen::VectorXd gradient_in(const Bracket& br, const std::vector<double>& x) const;
  double error_in(const Bracket& br, const std::vector<double>& x) const;

  rt::ValueFile data_;
  std::string streamed_to_;
  mutable std::shared_ptr<const Model> model_;
  mutable std::shared_ptr<const Plan> plan_;
  mutable std::shared_ptr<const rt::Dynamics> dynamics_;
  bool attached_ = false;  // dynamics_ came from attach_dynamics()
};

}  // namespace hjc
