#pragma once
// The controller as a table (`hjc export --controller`, docs/export.md):
// which stages of a plan a robot without hjc follows at which times, and
// u*(x, t), d*(x, t) at every grid node for each stored time of them.
//
// The values are PlanController's (controller.hpp) for the task of that
// stage, at the node itself: u* = argmax over U of grad V_k . G u, d* =
// argmin over D of grad V_k . D d, grad V_k at the node (its central
// differences) and at the stored time. Nothing is interpolated.
//
// A table is a function of (x, t); the controller is one only where which
// stage acts depends on the time alone. That is the case when the answer
// reads one stage and the chain from it follows its downstream stages at
// each slice's end (one stage, Algorithm 1's slices): the whole plan is
// exported, each stage for the times it acts. Where the stage that acts
// depends on the path (a commitment at a max between several values, a
// min of several followed at once, a hand-over when a target is reached,
// a memory state's switch), controller_table refuses the plan and says
// why; one stage alone (`only`) is then exported on request, its hand-overs
// left to the robot.

#include "behaviour/controller.hpp"
#include "runtime/parallel.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hjc {

/// One stage of a table.
struct TableStage {
  std::size_t stage = 0;            ///< the plan's stage, 0-based (printed 1-based)
  double start = 0.0;               ///< its clock: stage time tau = t - start
  double from = 0.0, until = 0.0;   ///< the times it acts (stage time): [from, until), the last [from, until]
  std::vector<double> times;        ///< its stored snapshot times (stage time), ascending
};

/// What a table holds.
struct ControllerTable {
  std::vector<TableStage> stages;  ///< in the order they act
  bool whole_plan = true;          ///< false: one stage asked for (its hand-overs are the robot's)
  std::string what;                ///< in words: which stages, and when each acts

  /// Snapshot times over every stage (a time two stages share counts twice).
  std::size_t times() const;
};

/// The plan cannot be exported as a table of (x, t) (what() says why and
/// what to do instead), or the file lacks the time history it needs.
class TableRefused : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The stages a table holds: the whole plan, or stage `only` (0-based)
/// alone. Throws TableRefused.
ControllerTable controller_table(const PlanController& controller, std::optional<std::size_t> only = std::nullopt);

/// u* and d* of stage `s` at its stage time `tau`, at every node of the grid
/// (row-major): `u` gets node_count x nu values (a node's components
/// together), `d` node_count x nd. The nodes are shared out over `pool`.
void table_at_nodes(const PlanController& controller, const TableStage& s, double tau, std::vector<double>& u,
                    std::vector<double>& d, rt::ThreadPool& pool);

/// The components of the control and of the disturbance as the spec names
/// them: `a` for a scalar, `w[0]`, `w[1]` for a vector, in their order.
std::vector<std::string> control_names(const Solution& solution);
std::vector<std::string> disturbance_names(const Solution& solution);

}  // namespace hjc
