// The memory construction (plan_builder.hpp, docs/memory.md): a conjunction
// of k reach tasks (or a disjunction of such conjunctions) as 2^k GRA values
// V_m, one per set m of tasks achieved, solved backward slice by slice, all
// the memory states of a slice in one lockstep group.
//
// On a slice [t0, t1] (split at every window end and jump time):
//   r_m(x, t) = max over i not in m, a window of i holding [t0, t1], of
//               min(p_i(x), V_{m+i}(x, t))          (V_{m+i} in lockstep)
//   q_m(x, t) = min of the pending tasks' until constraints and the G parts
//   l_m(x)    = max(V_m(x, t1) of the next slice, the windows ending at t1
//               that no stage of this slice claims (point windows):
//               min(p_i, l_{m+i}))
// and V_m of a finished m is W (the G parts' value, in lockstep) or +inf.
// A memory state is solved on a slice only where it is needed: every task
// in m has a window opened by t0 (it can have been achieved), and some
// clause's pending tasks all have windows that end at t1 or later (it can
// still be completed).
#include "compiler/plan/plan_builder.hpp"
#include "compiler/plan/reasons.hpp"
#include "grammar/messages.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <functional>
#include <map>
#include <stdexcept>

namespace hjc::planning {

namespace {

/// The memory construction of one MemoryChain, slice by slice from the latest.
class MemoryPlanner {
 public:
  MemoryPlanner(Builder& b, MemoryChain c, Frame fr)
      : b_(b), c_(std::move(c)), fr_(fr), k_(c_.tasks.size()), n_states_(1u << k_), text_(to_string(c_.src)) {
    ends_ = {0};
    std::vector<Branch*> branches;
    for (auto& t : c_.tasks)
      for (auto& br : t.reach.branches) {
        ends_.push_back(br.a);
        ends_.push_back(br.b);
        B_ = std::max(B_, br.b);
        branches.push_back(&br);
      }
    for (auto& g : c_.avoid) {
      ends_.push_back(g.a);
      ends_.push_back(g.b);
      E_ = std::max(E_, g.b);
    }
    bps_ = chain_breakpoints(b_, ends_, branches, c_.avoid, B_, E_, fr_);
    register_memory();
    // solve order inside a group: the fuller memory states first (V_m reads V_{m+i})
    for (std::uint32_t m = 0; m < n_states_; ++m)
      if (!done(m)) order_.push_back(m);
    std::stable_sort(order_.begin(), order_.end(),
                     [](std::uint32_t x, std::uint32_t y) { return std::popcount(x) > std::popcount(y); });
  }

  Value run() {
    next_.assign(n_states_, std::nullopt);
    for (std::size_t s_i = bps_.size() - 1; s_i-- > 0;) {
      const double t0 = bps_[s_i], t1 = bps_[s_i + 1];
      const bool jump = b_.is_jump(t1, ends_);
      std::vector<std::size_t> group;
      w_here_.reset();
      if (!c_.avoid.empty() && t1 <= E_) group.push_back(w_slice(t0, t1, jump));
      here_.assign(n_states_, std::nullopt);
      if (t1 <= B_) {
        memo_.assign(n_states_, std::nullopt);
        for (std::uint32_t m : order_)
          if (needed(m, t0, t1)) group.push_back(state_stage(m, t0, t1, jump));
      }
      if (group.size() >= 2) {
        std::sort(group.begin(), group.end());
        b_.plan.groups.push_back({group, t0, t1});
        for (auto id : group) b_.plan.stages[id].group = b_.plan.groups.size() - 1;
      }
      next_ = here_;
      w_next_ = w_here_;
    }
    if (!next_[0]) throw std::logic_error(say<msg::internal_memory_no_start>());
    return {Expr::stage_value(*next_[0], 0.0)};
  }

 private:
  void register_memory() {
    for (auto& t : c_.tasks) {
      info_.tasks.push_back(t.label);
      info_.formulas.push_back(to_string(t.member));
    }
    info_.clauses = c_.clauses;
    info_.formula = text_;
    mem_id_ = b_.plan.memories.size();
    b_.plan.memories.push_back(info_);
  }

  bool done(std::uint32_t m) const {
    return std::any_of(c_.clauses.begin(), c_.clauses.end(), [m](std::uint32_t cl) { return (cl & m) == cl; });
  }
  double first_open(std::size_t i) const {
    double a = kInfinity;
    for (auto& br : c_.tasks[i].reach.branches) a = std::min(a, br.a);
    return a;
  }
  double last_close(std::size_t i) const {
    double e = -kInfinity;
    for (auto& br : c_.tasks[i].reach.branches) e = std::max(e, br.b);
    return e;
  }

  /// Every task in m can have been achieved by t0, and some clause can still
  /// be completed: its pending tasks' windows end at t1 or later.
  bool needed(std::uint32_t m, double t0, double t1) const {
    for (std::size_t i = 0; i < k_; ++i)
      if ((m & (1u << i)) && !(first_open(i) <= t0)) return false;
    return std::any_of(c_.clauses.begin(), c_.clauses.end(), [&](std::uint32_t cl) {
      for (std::size_t i = 0; i < k_; ++i)
        if ((cl & ~m & (1u << i)) && last_close(i) < t1) return false;
      return true;
    });
  }

  /// The W slice of the finished memory states (the G parts alone).
  std::size_t w_slice(double t0, double t1, bool jump) {
    PlanStage s = avoid_stage(c_.avoid, t0, t1, w_next_);
    s.rule = std::string(rules::always) +
             (s.constraint.is_constant(kInfinity) ? " (terminal-only slice)" : " (avoid slice)") +
             "; the W of the memory states where the reach tasks are done";
    s.formula = text_;
    s.span = c_.src->span;
    s.memory_of = mem_id_;
    s.memory = n_states_ - 1;  // every task achieved
    w_here_ = b_.add_stage(std::move(s), Citation{"", jump, exact_because::avoid}, fr_);
    w_at_[t0] = *w_here_;
    return *w_here_;
  }

  /// The value at t1 from the right of memory state m, point windows at t1 included.
  Expr at_t1(std::uint32_t m, double t1) {
    if (done(m)) return (!c_.avoid.empty() && t1 < E_) ? Expr::stage_value(w_at_.at(t1), t1) : Expr::inf();
    if (memo_[m]) return *memo_[m];
    std::vector<Expr> parts;
    if (next_[m]) parts.push_back(Expr::stage_value(*next_[m], t1));
    for (std::size_t i = 0; i < k_; ++i) {
      if (m & (1u << i)) continue;
      const auto& task = c_.tasks[i];
      const std::uint32_t mi = m | (1u << i);
      // a window ending at t1: claimed at t1 here when no stage of m+i on
      // this slice claims it (a point window, or m+i not yet possible)
      for (std::size_t j = 0; j < task.reach.branches.size(); ++j) {
        const auto& br = task.reach.branches[j];
        if (br.b == t1 && (br.a == br.b || !(here_[mi] || done(mi)))) parts.push_back(min(task.targets[j], at_t1(mi, t1)));
      }
    }
    memo_[m] = max(parts);
    return *memo_[m];
  }

  /// V_m now (in lockstep): W for a finished m, this slice's stage of m if any.
  std::optional<Expr> now(std::uint32_t m) const {
    if (done(m)) return w_here_ ? Expr::stage_value(*w_here_, std::nullopt) : Expr::inf();
    if (here_[m]) return Expr::stage_value(*here_[m], std::nullopt);
    return std::nullopt;
  }

  /// V_m on [t0, t1]: its targets min(p_i, V_{m+i}) for the open windows of
  /// the tasks not in m, their constraints and the G parts, its terminal.
  std::size_t state_stage(std::uint32_t m, double t0, double t1, bool jump) {
    PlanStage s;
    s.t0 = t0;
    s.t1 = t1;
    std::vector<Expr> rs, qs;
    std::set<std::size_t> hand;
    for (std::size_t i = 0; i < k_; ++i) {
      if (m & (1u << i)) continue;
      const auto& task = c_.tasks[i];
      qs.push_back(task.reach.q);
      const auto v = now(m | (1u << i));
      if (!v) continue;
      for (std::size_t j = 0; j < task.reach.branches.size(); ++j) {
        if (!covers(task.reach.branches[j].a, task.reach.branches[j].b, t0, t1)) continue;
        rs.push_back(min(task.targets[j], *v));
        for (auto id : deps(*v).stages) hand.insert(id);
      }
    }
    s.target = max(rs);
    qs.push_back(avoid_active(c_.avoid, t0, t1));
    s.constraint = min(qs);
    s.terminal = at_t1(m, t1);
    s.downstream = next_[m];
    s.handover.assign(hand.begin(), hand.end());
    s.rule = std::string(rules::memory) + ", m = " + memory_label(info_, m);
    if (s.target.is_constant(-kInfinity)) s.rule += " (no window open on this slice)";
    s.formula = text_;
    s.span = c_.src->span;
    s.memory_of = mem_id_;
    s.memory = m;
    Citation cite{"memory of the achieved tasks: dynamic programming at each claim, V_{m+i} in lockstep", jump,
                  exact_because::memory};
    here_[m] = b_.add_stage(std::move(s), std::move(cite), fr_);
    return *here_[m];
  }

  Builder& b_;
  MemoryChain c_;
  Frame fr_;
  std::size_t k_;
  std::uint32_t n_states_;
  std::string text_;
  std::vector<double> ends_, bps_;
  double B_ = 0, E_ = 0;
  MemoryInfo info_;
  std::size_t mem_id_ = 0;
  std::vector<std::uint32_t> order_;
  std::vector<std::optional<std::size_t>> next_, here_;  // V_m on the slice after this one, on this one
  std::optional<std::size_t> w_next_, w_here_;
  std::map<double, std::size_t> w_at_;
  std::vector<std::optional<Expr>> memo_;  // at_t1 on the current slice
};

}  // namespace

Value memory_chain(Builder& b, MemoryChain c, Frame fr) { return MemoryPlanner(b, std::move(c), fr).run(); }

}  // namespace hjc::planning
