// The slicing engine of the reach / avoid rules (plan_builder.hpp): Theorem 1
// backward over the slices of a formula's windows, split at jumps.
#include "compiler/plan_builder.hpp"
#include "compiler/reasons.hpp"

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

  bool in(double a, double b_, double t0, double t1) const { return a <= t0 && t1 <= b_ && a < b_; }

  /// min of the G conjuncts whose window covers [t0, t1].
  Expr avoid_active(double t0, double t1) const {
    std::vector<Expr> qs;
    for (auto& g : c.avoid)
      if (in(g.a, g.b, t0, t1)) qs.push_back(g.s);
    return min(qs);
  }

  /// max of the targets of the point windows [t, t], and whom they hand over to.
  std::pair<Expr, std::vector<std::size_t>> point_targets(double t) const {
    std::vector<Expr> ps;
    std::vector<std::size_t> hs;
    for (std::size_t i = 0; i < c.reach->branches.size(); ++i)
      if (c.reach->branches[i].a == t && c.reach->branches[i].b == t) {
        ps.push_back(c.targets[i].value);
        hs.insert(hs.end(), c.targets[i].handover.begin(), c.targets[i].handover.end());
      }
    return {max(ps), hs};
  }

  /// A slice of W, the avoid value of the G conjuncts; +inf at E (the
  /// constraint at E is applied by the projection).
  void avoid_slice(double t0, double t1, bool jump) {
    PlanStage s;
    s.t0 = t0;
    s.t1 = t1;
    s.constraint = avoid_active(t0, t1);
    s.terminal = w_next ? Expr::stage_value(*w_next, t1) : Expr::inf();
    s.downstream = w_next;
    s.rule = s.constraint.is_constant(kInfinity) ? std::string(rules::always) + " (terminal-only slice before the window)"
                                                 : std::string(rules::always) + " (avoid slice)";
    if (c.reach) s.rule += "; the W of reach-always-avoid";
    s.formula = text;
    s.span = c.src->span;
    w_next = b.add_stage(std::move(s), Citation{"", jump}, fr);
    w_at[t0] = *w_next;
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
    for (std::size_t i = 0; i < c.reach->branches.size(); ++i) {
      auto& br = c.reach->branches[i];
      if (!in(br.a, br.b, t0, t1)) continue;
      rs.push_back(c.targets[i].value);
      hand.insert(c.targets[i].handover.begin(), c.targets[i].handover.end());
      nested_target = nested_target || !c.targets[i].handover.empty();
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
    s.constraint = min(c.reach->q, avoid_active(t0, t1));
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
    Citation cite{c.base ? c.base : "", jump};
    if (nested_target) cite.base = "nested reach: dynamic programming at the reach time";
    if (lockstep) cite.base = "reach-always-avoid: dynamic programming at the reach time, W in lockstep";
    const std::size_t id = b.add_stage(std::move(s), std::move(cite), fr);
    if (lockstep) {
      b.plan.groups.push_back({{*w_here, id}, t0, t1});
      b.plan.stages[*w_here].group = b.plan.groups.size() - 1;
      b.plan.stages[id].group = b.plan.groups.size() - 1;
    }
    next = id;
  }

  /// The spec's value at the chain's start.
  Value value() const {
    if (!c.reach) return {Expr::stage_value(w_at.at(0.0), 0.0), c.bound};
    if (!next) {
      // every window is the point [0, 0]: no game, the value is the target now
      auto [P, ph] = point_targets(0);
      Expr w0 = c.avoid.empty() ? Expr::inf() : Expr::stage_value(w_at.at(0.0), 0.0);
      return {min({c.reach->q, P, w0}), c.bound};
    }
    return {Expr::stage_value(*next, 0.0), c.bound};
  }
};

}  // namespace

Value slice_chain(Builder& b, Chain c, Frame fr) {
  Slicer s{b, c, fr, to_string(c.src), {}, 0, 0, {}, {}, {}};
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
  const auto bps = b.breakpoints(s.ends, std::max(s.B, s.E), fr);
  // window ends as breakpoints (so that the comparisons of the slices are exact)
  if (c.reach)
    for (auto& br : c.reach->branches) {
      br.a = snap(br.a, bps);
      br.b = snap(br.b, bps);
    }
  for (auto& g : c.avoid) {
    g.a = snap(g.a, bps);
    g.b = snap(g.b, bps);
  }
  s.B = snap(s.B, bps);
  s.E = snap(s.E, bps);
  for (std::size_t k = bps.size() - 1; k-- > 0;) {
    const double t0 = bps[k], t1 = bps[k + 1];
    const bool jump = b.is_jump(t1, s.ends);
    if (!c.avoid.empty() && t1 <= s.E) s.avoid_slice(t0, t1, jump);
    if (c.reach && t1 <= s.B) s.reach_slice(t0, t1, jump);
  }
  return s.value();
}

}  // namespace hjc::planning
