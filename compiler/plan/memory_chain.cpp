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

bool in(double a, double b, double t0, double t1) { return a <= t0 && t1 <= b && a < b; }

}  // namespace

Value memory_chain(Builder& b, MemoryChain c, Frame fr) {
  const std::size_t k = c.tasks.size();
  const std::uint32_t n_states = 1u << k;
  const std::string text = to_string(c.src);
  std::vector<double> ends{0};
  double B = 0, E = 0;
  for (auto& t : c.tasks)
    for (auto& br : t.reach.branches) {
      ends.push_back(br.a);
      ends.push_back(br.b);
      B = std::max(B, br.b);
    }
  for (auto& g : c.avoid) {
    ends.push_back(g.a);
    ends.push_back(g.b);
    E = std::max(E, g.b);
  }
  const auto bps = b.breakpoints(ends, std::max(B, E), fr);
  for (auto& t : c.tasks)
    for (auto& br : t.reach.branches) {
      br.a = snap(br.a, bps);
      br.b = snap(br.b, bps);
    }
  for (auto& g : c.avoid) {
    g.a = snap(g.a, bps);
    g.b = snap(g.b, bps);
  }
  B = snap(B, bps);
  E = snap(E, bps);

  MemoryInfo info;
  for (auto& t : c.tasks) {
    info.tasks.push_back(t.label);
    info.formulas.push_back(to_string(t.member));
  }
  info.clauses = c.clauses;
  info.formula = text;
  const std::size_t mem_id = b.plan.memories.size();
  b.plan.memories.push_back(info);

  auto done = [&](std::uint32_t m) {
    return std::any_of(c.clauses.begin(), c.clauses.end(), [m](std::uint32_t cl) { return (cl & m) == cl; });
  };
  auto first_open = [&](std::size_t i) {
    double a = kInfinity;
    for (auto& br : c.tasks[i].reach.branches) a = std::min(a, br.a);
    return a;
  };
  auto last_close = [&](std::size_t i) {
    double e = -kInfinity;
    for (auto& br : c.tasks[i].reach.branches) e = std::max(e, br.b);
    return e;
  };
  // solve order inside a group: the fuller memory states first (V_m reads V_{m+i})
  std::vector<std::uint32_t> order;
  for (std::uint32_t m = 0; m < n_states; ++m)
    if (!done(m)) order.push_back(m);
  std::stable_sort(order.begin(), order.end(),
                   [](std::uint32_t x, std::uint32_t y) { return std::popcount(x) > std::popcount(y); });
  const std::uint32_t finished_mark = n_states - 1;  // the W stages' memory: every task achieved

  auto avoid_active = [&](double t0, double t1) {
    std::vector<Expr> qs;
    for (auto& g : c.avoid)
      if (in(g.a, g.b, t0, t1)) qs.push_back(g.s);
    return min(qs);
  };

  std::vector<std::optional<std::size_t>> next(n_states);  // V_m on the slice after this one
  std::optional<std::size_t> w_next;
  std::map<double, std::size_t> w_at;
  for (std::size_t s_i = bps.size() - 1; s_i-- > 0;) {
    const double t0 = bps[s_i], t1 = bps[s_i + 1];
    const bool jump = b.is_jump(t1, ends);
    std::vector<std::size_t> group;
    std::optional<std::size_t> w_here;
    if (!c.avoid.empty() && t1 <= E) {
      PlanStage s;
      s.t0 = t0;
      s.t1 = t1;
      s.constraint = avoid_active(t0, t1);
      s.terminal = w_next ? Expr::stage_value(*w_next, t1) : Expr::inf();
      s.downstream = w_next;
      s.rule = std::string(rules::always) + (s.constraint.is_constant(kInfinity) ? " (terminal-only slice)" : " (avoid slice)") +
               "; the W of the memory states where the reach tasks are done";
      s.formula = text;
      s.span = c.src->span;
      s.memory_of = mem_id;
      s.memory = finished_mark;
      w_here = b.add_stage(std::move(s), Citation{"", jump, exact_because::avoid}, fr);
      w_at[t0] = *w_here;
      group.push_back(*w_here);
    }
    std::vector<std::optional<std::size_t>> here(n_states);
    if (t1 <= B) {
      // the value at t1 from the right of memory state m, point windows at t1 included
      std::vector<std::optional<Expr>> memo(n_states);
      std::function<Expr(std::uint32_t)> at_t1 = [&](std::uint32_t m) -> Expr {
        if (done(m)) return (!c.avoid.empty() && t1 < E) ? Expr::stage_value(w_at.at(t1), t1) : Expr::inf();
        if (memo[m]) return *memo[m];
        std::vector<Expr> parts;
        if (next[m]) parts.push_back(Expr::stage_value(*next[m], t1));
        for (std::size_t i = 0; i < k; ++i) {
          if (m & (1u << i)) continue;
          const auto& task = c.tasks[i];
          // a window ending at t1: claimed at t1 here when no stage of m+i on
          // this slice claims it (a point window, or m+i not yet possible)
          for (std::size_t j = 0; j < task.reach.branches.size(); ++j) {
            const auto& br = task.reach.branches[j];
            const std::uint32_t mi = m | (1u << i);
            if (br.b == t1 && (br.a == br.b || !(here[mi] || done(mi))))
              parts.push_back(min(task.targets[j], at_t1(m | (1u << i))));
          }
        }
        memo[m] = max(parts);
        return *memo[m];
      };
      auto now = [&](std::uint32_t m) -> std::optional<Expr> {
        if (done(m)) return w_here ? Expr::stage_value(*w_here, std::nullopt) : Expr::inf();
        if (here[m]) return Expr::stage_value(*here[m], std::nullopt);
        return std::nullopt;
      };
      for (std::uint32_t m : order) {
        // every task in m can have been achieved by t0, and some clause can
        // still be completed: its pending tasks' windows end at t1 or later
        bool needed = true;
        for (std::size_t i = 0; i < k && needed; ++i)
          if (m & (1u << i)) needed = first_open(i) <= t0;
        needed = needed && std::any_of(c.clauses.begin(), c.clauses.end(), [&](std::uint32_t cl) {
          for (std::size_t i = 0; i < k; ++i)
            if ((cl & ~m & (1u << i)) && last_close(i) < t1) return false;
          return true;
        });
        if (!needed) continue;
        PlanStage s;
        s.t0 = t0;
        s.t1 = t1;
        std::vector<Expr> rs, qs;
        std::set<std::size_t> hand;
        for (std::size_t i = 0; i < k; ++i) {
          if (m & (1u << i)) continue;
          const auto& task = c.tasks[i];
          qs.push_back(task.reach.q);
          const auto v = now(m | (1u << i));
          if (!v) continue;
          for (std::size_t j = 0; j < task.reach.branches.size(); ++j) {
            const auto& br = task.reach.branches[j];
            if (!in(br.a, br.b, t0, t1)) continue;
            rs.push_back(min(task.targets[j], *v));
            for (auto id : deps(*v).stages) hand.insert(id);
          }
        }
        s.target = max(rs);
        qs.push_back(avoid_active(t0, t1));
        s.constraint = min(qs);
        s.terminal = at_t1(m);
        s.downstream = next[m];
        s.handover.assign(hand.begin(), hand.end());
        s.rule = std::string(rules::memory) + ", m = " + memory_label(info, m);
        if (s.target.is_constant(-kInfinity)) s.rule += " (no window open on this slice)";
        s.formula = text;
        s.span = c.src->span;
        s.memory_of = mem_id;
        s.memory = m;
        Citation cite{"memory of the achieved tasks: dynamic programming at each claim, V_{m+i} in lockstep", jump,
                      exact_because::memory};
        here[m] = b.add_stage(std::move(s), std::move(cite), fr);
        group.push_back(*here[m]);
      }
    }
    if (group.size() >= 2) {
      std::sort(group.begin(), group.end());
      b.plan.groups.push_back({group, t0, t1});
      for (auto id : group) b.plan.stages[id].group = b.plan.groups.size() - 1;
    }
    next = here;
    w_next = w_here;
  }
  if (!next[0]) throw std::logic_error(say<msg::internal_memory_no_start>());
  return {Expr::stage_value(*next[0], 0.0)};
}

}  // namespace hjc::planning
