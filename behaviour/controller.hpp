#pragma once
// PlanController: the optimal feedback of a compiled spec, across its plan.
//
// One GRA stage's controller is u*(x, t) = argmax over U of grad V_k . f and
// the worst disturbance d*(x, t) = argmin over D (Solution::control_for, the
// closed forms of boxes, balls and their products; grad V_k interpolated in
// x and t). A spec's plan chains stages; the closed loop follows them as the
// plan records (docs/simulate.md):
//
//   * start: the answer V(x, 0) is an expression of stage values. At a max
//     (a disjunction solved as separate values) the controller commits to the
//     branch whose value is largest at x0 and says which; at a min every
//     branch with a stage becomes a task.
//   * a task follows stage k in its own clock (tau = t - start: stages solved
//     once, the nested targets, run in relative time from their hand-over).
//   * target reached: when stopping now is worth what V promised and is a
//     success, min(r, q)(x, tau) >= V_k(x, tau) - (half a cell of V's
//     variation) and min(r, q) > 0, the task succeeds, or, when r reads other stages (a nested target, the W
//     of reach-always-avoid), hands over to them (PlanStage::handover).
//   * a memory state's target reached (a conjunction of reach tasks,
//     docs/memory.md): the task whose claim min(p_i, V_{m+i}) is largest is
//     achieved, and the loop switches to the memory state m+i (its stage,
//     the G parts' W, or success when nothing remains).
//   * slice end tau = t1: the task goes on with the downstream stage when
//     l = max(..., V_down(., t1)) takes its value from it there, else it ends
//     (the terminal function decides).
//   * the control acts for the task whose value is smallest (the binding one
//     of a conjunction; with one task, that task).
//   * a recurrence (docs/recurrence.md) follows its own clock c = tau: a
//     visit, min(p, V(x, 0)) >= V(x, tau) less half a cell, or c = T,
//     restarts the clock (start = t).
//   * outside the grid's box (the disturbance may push the state out) V is
//     extended downward with the distance to the box (task_value).
//
// The controller is stateless: the mode (which tasks run) is the caller's.

#include "compiler/plan/plan.hpp"
#include "compiler/solution.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace hjc {

/// One stage the closed loop follows.
struct ControlTask {
  std::size_t stage = 0;  ///< plan stage index (0-based)
  double start = 0.0;     ///< stage time tau = t - start
  bool finished = false;  ///< reached its target (success): followed on, no more hand-overs
};

/// What the closed loop follows at a time.
struct ControlMode {
  std::vector<ControlTask> tasks;  ///< empty: nothing left to do (succeeded, or ended)
};

/// A hand-over, for traces and reports.
struct ControlEvent {
  double t = 0.0;
  std::string text;
};

class PlanController {
 public:
  /// Re-plans the spec the solution was compiled from (the model it holds,
  /// or the spec text of a loaded file) and checks that the plan matches the
  /// stages stored. Throws std::invalid_argument when it does not, or when
  /// the solution has no spec.
  ///
  /// `duration` > 0: follow the plan on [0, duration] only. A spec with an
  /// unbounded window [a, inf) looks at the whole future; without a duration
  /// its horizon is its finite part plus the time its stages took to
  /// converge (t0 + converged_after: a longer game changed V by no more
  /// than the tolerance). Its stages solved to convergence hold their value
  /// at every t >= t0 (their t1 is inf here).
  explicit PlanController(const Solution& solution, double duration = 0.0);

  const Plan& plan() const { return plan_; }
  const Solution& solution() const { return solution_; }
  /// The spec's horizon (where its formula stops looking), or the duration asked for.
  double horizon() const { return horizon_; }
  /// Every absolute time at which a stage starts or ends, in [0, horizon].
  const std::vector<double>& breakpoints() const { return breakpoints_; }

  /// The mode at t = 0 from x0. `choice` (if given) gets a sentence when the
  /// controller committed to one branch of a max.
  ControlMode start(const std::vector<double>& x0, std::string* choice = nullptr) const;
  /// Applies every hand-over due at (x, t); appends what happened to `events`.
  void advance(ControlMode& mode, const std::vector<double>& x, double t, std::vector<ControlEvent>* events) const;
  /// The task the control acts for (smallest value); nullopt when none runs.
  std::optional<ControlTask> acting(const ControlMode& mode, const std::vector<double>& x, double t) const;

  /// u*(x, t) and d*(x, t) of the acting task; with no task, the centres of
  /// U and D (nothing is left to achieve).
  Eigen::VectorXd control(const ControlMode& mode, const std::vector<double>& x, double t) const;
  Eigen::VectorXd disturbance(const ControlMode& mode, const std::vector<double>& x, double t) const;
  /// The worst case for a sampled-data loop that holds u over the next step
  /// of length h: among d*(x, t) and the extreme points of D (each factor's
  /// box vertices, or 2 n + 16 points of its sphere, the other factors at
  /// d*), the one whose Euler step x + h f(x, u, d, t) has the smallest V at
  /// t + h. At a kink where the disturbance chooses between two ways (a
  /// ridge of V's minima, such as a symmetry line), the averaged gradient
  /// points along the ridge; the look-ahead takes a side.
  Eigen::VectorXd worst_disturbance(const ControlMode& mode, const std::vector<double>& x, double t,
                                    const Eigen::VectorXd& u, double h) const;
  /// V of the acting task at (x, t); NaN when none runs.
  double value(const ControlMode& mode, const std::vector<double>& x, double t) const;

  /// V of a task's stage at absolute time t (its clock clamped to the slice)
  /// and its gradient. Outside the grid's box, where V is not known, V at
  /// the nearest point of the box minus L times the distance to it, L = 1 +
  /// |grad V|_1 there: the controller steers back, the disturbance out.
  double task_value(const ControlTask& task, const std::vector<double>& x, double t) const;
  Eigen::VectorXd task_gradient(const ControlTask& task, const std::vector<double>& x, double t) const;

 private:
  double stage_time(const ControlTask& task, double t) const;
  /// A recurrence's clock is due to restart at (x, clock tau): a visit now,
  /// min(p, V(x, 0)), is worth what V(x, tau) promises (within half a cell
  /// of V's variation), or the clock has run out.
  bool recurrence_visit(const ControlTask& task, const std::vector<double>& x, double tau) const;
  std::vector<double> inside(const std::vector<double>& x) const;
  /// An expression of the plan (a tube or terminal) at x and stage time tau:
  /// lockstep stage references are read at tau, fixed ones at their time;
  /// `drop` replaces references to these stages by -inf.
  double evaluate_in(const Expr& e, const std::vector<double>& x, double tau,
                     const std::vector<std::size_t>& drop = {}) const;
  /// A memory state's target reached (docs/memory.md): which task was
  /// claimed, the stage of the memory state it leads to (none: the spec is
  /// done), and the claim's value.
  struct Claim {
    std::optional<std::size_t> to;
    double value = 0.0;
  };
  Claim claimed(const PlanStage& st, const std::vector<double>& x, double tau) const;
  /// The clock offset a hand-over from `from` (at absolute time t) to stage
  /// `to` gives, from how the from-stage's target reads it.
  double handover_start(const ControlTask& from, std::size_t to, double t) const;
  /// `task` at the end of its slice: it goes on with its downstream stage
  /// (into `next`) when the terminal's value comes from there; false when
  /// the terminal value decides and the task ends.
  bool to_downstream(const ControlTask& task, const std::vector<double>& x, std::vector<ControlTask>& next,
                     std::string& said) const;

  const Solution& solution_;
  Plan plan_;
  double horizon_ = 0.0;
  std::vector<double> breakpoints_;
};

}  // namespace hjc
