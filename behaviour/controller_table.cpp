#include "behaviour/controller_table.hpp"

#include "compiler/model/model.hpp"
#include "runtime/grid.hpp"
#include "runtime/interpolate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace hjc {

namespace {

std::string label(std::size_t k) { return fmt::format("stage {}", k + 1); }

/// The stages `e` reads (each once, in the order met) and the time each is read at.
void read_stages(const Expr& e, std::vector<std::pair<std::size_t, std::optional<double>>>& out) {
  if (e->op == Op::stage_value &&
      std::none_of(out.begin(), out.end(), [&](const auto& r) { return r.first == e->index; }))
    out.emplace_back(e->index, e->at);
  for (const auto& a : e->args) read_stages(a, out);
  for (const auto& p : e->pieces) read_stages(p.value, out);
}

const Expr& unnamed(const Expr& e) { return e->op == Op::named ? unnamed(e->args[0]) : e; }

std::string advice() {
  return "a table of (x, t) cannot say which stage acts; export one stage with --stage K (hjc plan lists them) and "
         "switch between them on the robot as docs/simulate.md describes, or run the closed loop with hjc's "
         "PlanController (hjc simulate)";
}

/// Refuses the whole-plan table of a plan whose acting stage depends on the path.
[[noreturn]] void refuse(const std::string& why) {
  throw TableRefused(fmt::format("the controller cannot be exported as one table: {}; {}", why, advice()));
}

/// Refuses a stage whose snapshots do not cover its slice (the controller
/// interpolates V in t between them; so would the robot).
void check_history(const Solution& sol, std::size_t k) {
  const auto& st = sol.data().stages[k];
  const auto& sn = st.snapshots;
  const double tol = 1e-9 * std::max(1.0, std::abs(st.t1));
  if (!sn.empty() && sn.front().time <= st.t0 + tol && sn.back().time >= st.t1 - tol) return;
  std::vector<std::string> at;
  for (const auto& s : sn) at.push_back(fmt::format("{:g}", s.time));
  throw TableRefused(fmt::format(
      "{} ({}, t in [{:g}, {:g}]) stores V only at t = {}, which does not cover its slice; compile with `--every DT` "
      "(or `output \"FILE\" every DT` in the solve block) to store its time history",
      label(k), st.name, st.t0, st.t1, at.empty() ? std::string("no time") : fmt::format("{}", fmt::join(at, ", "))));
}

TableStage table_stage(const Solution& sol, std::size_t k, double start) {
  const auto& st = sol.data().stages[k];
  TableStage s{k, start, st.t0, st.t1, {}};
  for (const auto& sn : st.snapshots) s.times.push_back(sn.time);
  return s;
}

std::vector<std::string> input_names(const std::vector<InputIR>& inputs) {
  std::vector<const InputIR*> in;
  for (const auto& i : inputs) in.push_back(&i);
  std::sort(in.begin(), in.end(), [](const InputIR* a, const InputIR* b) { return a->offset < b->offset; });
  std::vector<std::string> names;
  for (const InputIR* i : in) {
    if (i->scalar) names.push_back(i->name);
    else
      for (std::size_t j = 0; j < i->size; ++j) names.push_back(fmt::format("{}[{}]", i->name, j));
  }
  return names;
}

}  // namespace

std::size_t ControllerTable::times() const {
  std::size_t n = 0;
  for (const auto& s : stages) n += s.times.size();
  return n;
}

ControllerTable controller_table(const PlanController& controller, std::optional<std::size_t> only) {
  const Plan& plan = controller.plan();
  const Solution& sol = controller.solution();
  ControllerTable table;
  if (only) {
    if (*only >= plan.stages.size())
      throw TableRefused(fmt::format("--stage {}: the plan has {} stage{} (hjc plan lists them)", *only + 1,
                                     plan.stages.size(), plan.stages.size() == 1 ? "" : "s"));
    const PlanStage& st = plan.stages[*only];
    check_history(sol, *only);
    table.whole_plan = false;
    table.stages.push_back(table_stage(sol, *only, 0.0));
    table.what = fmt::format("{} alone, t in [{:g}, {:g}]{}; which stage acts when is the robot's to follow",
                             label(*only), st.t0, st.t1,
                             st.solve_once ? " (its own clock: the time since the hand-over into it)" : "");
    return table;
  }
  std::vector<std::pair<std::size_t, std::optional<double>>> reads;
  read_stages(plan.answer, reads);
  if (reads.empty())
    throw TableRefused(fmt::format("the spec `{}` is a state formula: its value is its predicates' at t = 0 and no "
                                   "control acts (there is nothing to export)",
                                   plan.spec));
  if (reads.size() > 1) {
    std::vector<std::string> numbers;
    for (const auto& r : reads) numbers.push_back(std::to_string(r.first + 1));
    const std::string last = numbers.back();
    numbers.pop_back();
    const Op top = unnamed(plan.answer)->op;
    refuse(fmt::format("its answer V(x, 0) = {} reads stages {} and {}, and the controller {}", to_string(plan.answer),
                       fmt::join(numbers, ", "), last,
                       top == Op::max ? "commits at t = 0 to the one with the largest value at the start"
                       : top == Op::min ? "follows them together, acting for the one with the smallest value at the state"
                                        : "follows them together"));
  }
  std::size_t k = reads[0].first;
  const double start = 0.0 - reads[0].second.value_or(plan.stages[k].t0);
  std::vector<std::string> chain;
  for (;;) {
    const PlanStage& st = plan.stages[k];
    if (st.memory_of)
      refuse(fmt::format("{} is the memory state {} of a conjunction of reach tasks, and the controller switches "
                         "to another memory state's stage when it achieves a task (docs/memory.md)",
                         label(k), memory_label(plan.memories[*st.memory_of], st.memory)));
    if (!st.handover.empty()) {
      std::vector<std::string> to;
      for (std::size_t j : st.handover) to.push_back(label(j));
      refuse(fmt::format("{} hands over to {} when the state reaches its target, at a time that depends on the path",
                         label(k), fmt::join(to, ", ")));
    }
    check_history(sol, k);
    table.stages.push_back(table_stage(sol, k, start));
    chain.push_back(fmt::format("{} on [{:g}, {:g}]", label(k), st.t0 + start, st.t1 + start));
    if (!st.downstream) break;
    const PlanStage& next = plan.stages[*st.downstream];
    if (std::abs(next.t0 - st.t1) > 1e-9 * std::max(1.0, std::abs(st.t1)) || next.solve_once != st.solve_once)
      refuse(fmt::format("{} goes on with {} at its slice's end, which does not start there", label(k),
                         label(*st.downstream)));
    k = *st.downstream;
  }
  table.what = chain.size() == 1 ? fmt::format("the whole plan: {}", chain[0])
                                 : fmt::format("the whole plan: {} (each slice's end hands on to the next)",
                                               fmt::join(chain, ", then "));
  return table;
}

void table_at_nodes(const PlanController& controller, const TableStage& s, double tau, std::vector<double>& u,
                    std::vector<double>& d, rt::ThreadPool& pool) {
  const Solution& sol = controller.solution();
  const auto& axes = sol.axes();
  const rt::Dynamics& dyn = sol.dynamics();  // built before the threads share it
  const std::size_t n = rt::node_count(axes), nu = dyn.nu, nd = dyn.nd;
  u.assign(n * nu, 0.0);
  d.assign(n * nd, 0.0);
  std::vector<std::size_t> shape;
  for (const auto& a : axes) shape.push_back(a.nodes);
  const rt::IndexBox box(shape);
  std::vector<std::vector<double>> points;
  for (const auto& a : axes) points.push_back(a.points());
  const ControlMode mode{{ControlTask{s.stage, s.start, false}}};
  const double t = tau + s.start;
  const std::size_t parts = std::min<std::size_t>(n, 64 * pool.size());
  pool.run(parts, [&](std::size_t part, std::size_t) {
    std::vector<double> x(axes.size());
    for (std::size_t i = n * part / parts; i < n * (part + 1) / parts; ++i) {
      const rt::MultiIndex idx = box.multi(i);
      for (std::size_t k = 0; k < axes.size(); ++k) x[k] = points[k][idx[k]];
      const Eigen::VectorXd ui = controller.control(mode, x, t), di = controller.disturbance(mode, x, t);
      for (std::size_t j = 0; j < nu; ++j) u[i * nu + j] = ui[static_cast<Eigen::Index>(j)];
      for (std::size_t j = 0; j < nd; ++j) d[i * nd + j] = di[static_cast<Eigen::Index>(j)];
    }
  });
}

std::vector<std::string> control_names(const Solution& solution) { return input_names(solution.model().system.controls); }

std::vector<std::string> disturbance_names(const Solution& solution) {
  return input_names(solution.model().system.disturbances);
}

}  // namespace hjc
