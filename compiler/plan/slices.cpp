// The slicing engine of the reach / avoid rules (plan_builder.hpp): Theorem 1
// backward over the slices of a formula's windows, split at jumps.
#include "compiler/plan/plan_builder.hpp"
#include "compiler/plan/reasons.hpp"
#include "compiler/plan/simplify.hpp"
#include "grammar/messages.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

namespace hjc::planning {

namespace {

/// The chain being built, slice by slice from the latest.
struct Slicer {
  Builder& b;
  const Chain& c;
  Frame fr;
  std::string text;                  // to_string(c.src)
  std::vector<double> ends;          // the windows' ends (and 0)
  double B = 0, E = 0;               // the reach horizon, the avoid horizon
  std::map<double, std::size_t> w_at;  // the W stage starting at t0
  std::optional<std::size_t> w_next, next;
  // the branches' targets for a hand-over on the current slice, and in its end t1
  std::vector<Target> on_slice, at_end;
  std::vector<bool> sampled;  // per branch: on_slice carries G over a clock step (from below)
  bool carried = false;       // some target of the slice carries G conjuncts

  /// Branch i's target for a hand-over at a time in [t0, t1]. A state
  /// target is a state function at that time. A nested target Phi is planned
  /// together with what remains at the hand-over of the G conjuncts still
  /// running then: for a hand-over at tau, G[a,b] s leaves G[max(a - tau, 0),
  /// b - tau] s, and the union of those windows over [t0, t1] is carried in.
  /// On a point (t0 == t1) that is exactly the rest of the task; on a clock
  /// step it asks more than the rest for every tau in the step, so the value
  /// is from below (`sampled`), and converges as the step shrinks.
  Target target_for(std::size_t i, double t0, double t1, bool& carries, bool& sampled_out) const {
    const Target& tg = c.targets[i];
    if (!tg.nested || c.clock_samples == 0) return tg;
    std::vector<Formula> parts =
        tg.nested->kind == FormulaKind::and_ ? tg.nested->args : std::vector<Formula>{tg.nested};
    bool any = false, moves = false;
    for (auto& g : c.avoid) {
      if (g.b <= t0) continue;  // over by the hand-over (at t0 itself the outer constraint holds it)
      const double lo = std::max(g.a - t1, 0.0);
      // G[a, inf) leaves G[max(a - tau, 0), inf): the same for every tau of the slice once it has started
      const double hi = g.open ? g.b : g.b - t0;
      parts.push_back(formula::always(formula::pred(g.s, tg.nested->span), Interval{lo, hi, {}, g.open},
                                      tg.nested->span));
      any = true;
      moves = moves || !g.open || g.a > t0;
    }
    if (!any) return tg;
    carries = true;
    sampled_out = sampled_out || (t0 < t1 && moves);
    return c.plan_nested(simplify(formula::conj(std::move(parts), tg.nested->span)));
  }

  /// The targets of the slice [t0, t1] and of the point windows at t1,
  /// planned before the slice's stages (a lockstep group's stages are
  /// consecutive in solve order).
  void prepare_targets(double t0, double t1) {
    const std::size_t n = c.reach->branches.size();
    on_slice.assign(n, {});
    at_end.assign(n, {});
    sampled.assign(n, false);
    carried = false;
    for (std::size_t i = 0; i < n; ++i) {
      auto& br = c.reach->branches[i];
      bool step = false;
      if (covers(br.a, br.b, t0, t1)) on_slice[i] = target_for(i, t0, t1, carried, step);
      sampled[i] = step;
      if (br.a == t1 && br.b == t1) at_end[i] = target_for(i, t1, t1, carried, step);
    }
  }

  /// max of the targets of the point windows [t, t] (prepared by
  /// prepare_targets(., t)), and whom they hand over to.
  std::pair<Expr, std::vector<std::size_t>> point_targets(double t) const {
    std::vector<Expr> ps;
    std::vector<std::size_t> hs;
    for (std::size_t i = 0; i < c.reach->branches.size(); ++i)
      if (c.reach->branches[i].a == t && c.reach->branches[i].b == t) {
        ps.push_back(at_end[i].value);
        hs.insert(hs.end(), at_end[i].handover.begin(), at_end[i].handover.end());
      }
    return {max(ps), hs};
  }

  /// A slice of W, the avoid value of the G conjuncts; +inf at E (the
  /// constraint at E is applied by the projection).
  void avoid_slice(double t0, double t1, bool jump) {
    PlanStage s = avoid_stage(c.avoid, t0, t1, w_next);
    s.rule = s.constraint.is_constant(kInfinity) ? std::string(rules::always) + " (terminal-only slice before the window)"
                                                 : std::string(rules::always) + " (avoid slice)";
    if (c.reach) s.rule += "; the W of reach-always-avoid";
    s.formula = text;
    s.span = c.src->span;
    w_next = b.add_stage(std::move(s), Citation{"", jump, exact_because::avoid}, fr);
    w_at[t0] = *w_next;
  }

  /// Why a reach slice is exact (PlanStage::exactness): what its target
  /// combines, and why that is the value of the rest of the task.
  std::string why_exact(bool nested, bool lockstep, bool step, double t0, double t1) const {
    if (carried && step) return fmt::format(fmt::runtime(exact_because::nested_clock), t0, t1);
    if (carried) return exact_because::nested_carried;
    if (nested) return exact_because::nested;
    return lockstep ? exact_because::reach_always_avoid : exact_because::reach;
  }

  /// A slice of the reach chain: the open windows' targets (with W in
  /// lockstep when G conjuncts cover the slice), the constraint, and the
  /// terminal port to the next slice.
  void reach_slice(double t0, double t1, bool jump) {
    PlanStage s;
    s.t0 = t0;
    s.t1 = t1;
    std::vector<Expr> rs;
    std::set<std::size_t> hand;
    bool nested_target = false;
    bool step = false;
    for (std::size_t i = 0; i < c.reach->branches.size(); ++i) {
      auto& br = c.reach->branches[i];
      if (!covers(br.a, br.b, t0, t1)) continue;
      rs.push_back(on_slice[i].value);
      hand.insert(on_slice[i].handover.begin(), on_slice[i].handover.end());
      nested_target = nested_target || !on_slice[i].handover.empty();
      step = step || sampled[i];
    }
    const Expr R = max(rs);
    std::optional<std::size_t> w_here;
    if (!c.avoid.empty() && t1 <= E) w_here = w_at.at(t0);
    if (w_here && !R.is_constant(-kInfinity)) {
      s.target = min(R, Expr::stage_value(*w_here, std::nullopt));
      hand.insert(*w_here);
    } else {
      s.target = R;
    }
    s.constraint = min(c.reach->q, avoid_active(c.avoid, t0, t1));
    auto [P, ph] = point_targets(t1);
    hand.insert(ph.begin(), ph.end());
    Expr l_own = P;
    if (!P.is_constant(-kInfinity) && !c.avoid.empty() && t1 < E) l_own = min(P, Expr::stage_value(w_at.at(t1), t1));
    s.terminal = next ? max(l_own, Expr::stage_value(*next, t1)) : l_own;
    s.downstream = next;
    s.handover.assign(hand.begin(), hand.end());
    s.rule = c.rule;
    if (s.target.is_constant(-kInfinity)) s.rule += " (constrained terminal slice before the window)";
    s.formula = text;
    s.span = c.src->span;
    s.bound = c.bound;
    const bool lockstep = w_here && deps(s.target).stage_lockstep;
    Citation cite{c.base ? c.base : "", jump, why_exact(nested_target, lockstep, step, t0, t1)};
    if (nested_target) cite.base = "nested reach: dynamic programming at the reach time";
    if (lockstep) cite.base = "reach-always-avoid: dynamic programming at the reach time, W in lockstep";
    if (carried) s.rule += step ? "; G carried into the nested target (hand-over clock)" : "; G carried into the nested target";
    const std::size_t id = b.add_stage(std::move(s), std::move(cite), fr);
    if (lockstep) {
      b.plan.groups.push_back({{*w_here, id}, t0, t1});
      b.plan.stages[*w_here].group = b.plan.groups.size() - 1;
      b.plan.stages[id].group = b.plan.groups.size() - 1;
    }
    next = id;
  }

  /// The spec's value at the chain's start.
  Value value() {
    if (!c.reach) return {Expr::stage_value(w_at.at(0.0), 0.0), c.bound};
    if (!next) {
      // every window is the point [0, 0]: no game, the value is the target now
      auto [P, ph] = point_targets(0);  // prepared by slice_chain
      Expr w0 = c.avoid.empty() ? Expr::inf() : Expr::stage_value(w_at.at(0.0), 0.0);
      return {min({c.reach->q, P, w0}), c.bound};
    }
    return {Expr::stage_value(*next, 0.0), c.bound};
  }
};

/// The hand-over clock: where a nested target's window [a, b] (a < b) has
/// G conjuncts still running at the hand-over, what remains of them depends
/// on the hand-over time. The window's part up to the last G end is cut into
/// `clock_samples` steps; each step carries in the union of the remaining
/// windows over the step (Slicer::target_for).
void add_clock_samples(Builder& b, const Chain& c, std::vector<double>& ends) {
  if (!c.reach || c.clock_samples == 0) return;
  for (std::size_t i = 0; i < c.reach->branches.size(); ++i) {
    const Branch& br = c.reach->branches[i];
    if (!c.targets[i].nested || !(br.a < br.b)) continue;
    // past it the remainder of every G is the same whatever the hand-over time: a finite G's end, or where
    // an open one G[a, inf) has started (it leaves G[max(a - tau, 0), inf), G[0, inf) from a on)
    double g_end = br.a;
    for (auto& g : c.avoid) g_end = std::max(g_end, g.open ? g.a : g.b);
    const double e = std::min(br.b, g_end);
    if (!(br.a < e)) continue;
    const double h = (e - br.a) / static_cast<double>(c.clock_samples);
    for (std::size_t k = 1; k < c.clock_samples; ++k) ends.push_back(br.a + static_cast<double>(k) * h);
    ends.push_back(e);
    b.plan.clock_samples = c.clock_samples;
    b.plan.notes.push_back(
        say<msg::handover_clock>(to_string(c.src), to_string(br.target), br.a, e, c.clock_samples, h));
  }
}

}  // namespace

Value slice_chain(Builder& b, Chain c, Frame fr) {
  Slicer s{b, c, fr, to_string(c.src), {}, 0, 0, {}, {}, {}, {}, {}, {}, false};
  if (c.reach)
    for (auto& br : c.reach->branches) {
      s.ends.push_back(br.a);
      s.ends.push_back(br.b);
      s.B = std::max(s.B, br.b);
    }
  for (auto& g : c.avoid) {
    s.ends.push_back(g.a);
    s.ends.push_back(g.b);
    s.E = std::max(s.E, g.b);
  }
  s.ends.push_back(0);
  add_clock_samples(b, c, s.ends);
  std::vector<Branch*> branches;
  if (c.reach)
    for (auto& br : c.reach->branches) branches.push_back(&br);
  const auto bps = chain_breakpoints(b, s.ends, branches, c.avoid, s.B, s.E, fr);
  for (std::size_t k = bps.size() - 1; k-- > 0;) {
    const double t0 = bps[k], t1 = bps[k + 1];
    const bool jump = b.is_jump(t1, s.ends);
    const bool reach_here = c.reach && t1 <= s.B;
    if (reach_here) s.prepare_targets(t0, t1);
    if (!c.avoid.empty() && t1 <= s.E) s.avoid_slice(t0, t1, jump);
    if (reach_here) s.reach_slice(t0, t1, jump);
  }
  if (c.reach && !s.next) s.prepare_targets(0, 0);
  return s.value();
}

}  // namespace hjc::planning
