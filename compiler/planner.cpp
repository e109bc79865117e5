// plan: Model -> Plan by the decomposition rules of planner.hpp's table.
#include "compiler/planner.hpp"

#include "compiler/fragment.hpp"
#include "compiler/simplify.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace hjc {

namespace {

/// A compiled formula: its value at the start time as an expression over
/// states, t (meaning the start time) and stage values.
struct Value {
  Expr expr;
  bool bound = false;
};

/// absolute: the formula starts at t = 0 of the spec (stage times absolute,
/// split at jump times); nested: a target formula of a time-invariant
/// problem, solved once in its own time (read at its start).
enum class Frame { absolute, nested };

struct Branch {
  double a = 0, b = 0;
  Formula target;
};

/// A disjunction of untils that share the constraint q (F: q = true,
/// G[0,b] q: the point window [b, b] with target q).
struct ReachGroup {
  Expr q = Expr::inf();
  std::string key;
  std::vector<Branch> branches;
  std::vector<Formula> members;
};

/// G[a,b] s, a conjunct.
struct GTerm {
  double a = 0, b = 0;
  Expr s;
};

/// Window ends and jump times closer than this (relative) are one time:
/// 0.1 + 0.2 and 0.3 must not make a slice of 5e-17.
bool same_time(double a, double b) {
  return std::fabs(a - b) <= 1e-9 * std::max({1.0, std::fabs(a), std::fabs(b)});
}

class Planner {
 public:
  Planner(const Model& m, const PlanOptions& o) : m_(m), opt_(o) {}

  Plan run(const Formula& f0, const std::string& name, SourceSpan span) {
    Formula f = opt_.simplify ? simplify(f0) : f0;
    p_.spec = name;
    p_.formula = to_string(f);
    p_.span = span;
    std::set<double> js(m_.system.jump_times.begin(), m_.system.jump_times.end());
    collect_pred_jumps(f, js);
    jumps_.assign(js.begin(), js.end());
    Value v = compile(f, Frame::absolute);
    v.expr = drop_unread_stages(v.expr);
    p_.answer = v.expr;
    p_.bound = v.bound;
    auto d = deps(v.expr);
    if (v.expr->op == Op::stage_value)
      p_.answer_stage = v.expr->index;
    else if (!d.stages.empty())
      p_.answer_stage = d.stages.back();
    p_.jump_times.assign(used_jumps_.begin(), used_jumps_.end());
    std::sort(p_.jump_times.begin(), p_.jump_times.end());
    p_.jump_times.erase(std::unique(p_.jump_times.begin(), p_.jump_times.end()), p_.jump_times.end());
    for (auto& pr : m_.preds) p_.predicates.emplace_back(pr.name, to_string(pr.body));
    return std::move(p_);
  }

 private:
  const Model& m_;
  PlanOptions opt_;
  Plan p_;
  std::vector<double> jumps_;
  std::map<std::string, Value> nested_cache_;
  std::set<double> used_jumps_;  // jump times some stage was split at
  bool in_negation_ = false;     // planning !f for through_negation()

  /// Removes the stages nothing reads (e.g. the W slices before a reach
  /// window, whose value no target needs) and renumbers the rest; returns the
  /// answer with its references renumbered.
  Expr drop_unread_stages(const Expr& answer) {
    const std::size_t n = p_.stages.size();
    std::vector<bool> live(n, false);
    for (auto k : deps(answer).stages) live[k] = true;
    for (std::size_t i = n; i-- > 0;) {
      if (!live[i]) continue;
      for (auto k : p_.stages[i].reads) live[k] = true;
      if (p_.stages[i].group)
        for (auto k : p_.groups[*p_.stages[i].group].stages) live[k] = true;
    }
    if (std::all_of(live.begin(), live.end(), [](bool b) { return b; })) return answer;
    std::vector<std::size_t> to(n, 0);
    std::size_t next = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (live[i]) to[i] = next++;
    auto remap = [&](const Expr& e) {
      return map_stage_refs(e, [&](std::size_t k, std::optional<double> at) { return Expr::stage_value(to[k], at); });
    };
    auto remap_all = [&](std::vector<std::size_t> ks) {
      for (auto& k : ks) k = to[k];
      return ks;
    };
    std::vector<Stage> kept;
    for (std::size_t i = 0; i < n; ++i) {
      if (!live[i]) continue;
      Stage s = p_.stages[i];
      s.id = to[i];
      s.target = remap(s.target);
      s.constraint = remap(s.constraint);
      s.terminal = remap(s.terminal);
      if (s.downstream) {
        s.downstream = to[*s.downstream];
        auto pos = s.result.rfind("downstream = stage ");
        if (pos != std::string::npos) s.result = s.result.substr(0, pos) + fmt::format("downstream = stage {}", *s.downstream + 1);
      }
      s.reads = remap_all(s.reads);
      s.handover = remap_all(s.handover);
      kept.push_back(std::move(s));
    }
    for (auto& g : p_.groups) g.stages = remap_all(g.stages);
    p_.stages = std::move(kept);
    return remap(answer);
  }

  [[noreturn]] void fail(const NotExact& n) { throw NotExactError{n}; }

  static void collect_pred_jumps(const Formula& f, std::set<double>& out) {
    if (f->kind == FormulaKind::pred)
      for (double j : jump_times(f->pred)) out.insert(j);
    for (auto& a : f->args) collect_pred_jumps(a, out);
  }

  static bool depends_on_time(const Formula& f) {
    if (f->kind == FormulaKind::pred) {
      if (deps(f->pred).time) return true;
    }
    for (auto& a : f->args)
      if (depends_on_time(a)) return true;
    return false;
  }

  /// Why `inner` cannot be a nested target solved once ("" when it can).
  std::string time_variance(const Formula& inner) const {
    if (!m_.system.jump_times.empty())
      return fmt::format("the dynamics jump in t (at {})", fmt::join(m_.system.jump_times, ", "));
    if (m_.system.time_varying) return "the dynamics depend on t";
    if (depends_on_time(inner)) return "its predicates depend on t";
    return "";
  }

  // ---- the rules ---------------------------------------------------------

  Value compile(const Formula& f, Frame fr) {
    if (is_state_formula(f)) return {state_expr(f)};
    std::string key;
    if (fr == Frame::nested) {
      key = structural_key(f);
      if (auto it = nested_cache_.find(key); it != nested_cache_.end()) return it->second;  // share: solve once
    }
    Value v;
    try {
      v = compile_direct(f, fr);
    } catch (const NotExactError&) {
      // a conjunction (disjunction) that NNF made from a negated disjunction
      // (conjunction) may be the negation of a chain: Lemma 2
      if (in_negation_ || (f->kind != FormulaKind::and_ && f->kind != FormulaKind::or_)) throw;
      auto n = through_negation(f, fr);
      if (!n) throw;
      v = *n;
    }
    if (fr == Frame::nested) nested_cache_[key] = v;
    return v;
  }

  /// Plans f as the negation of the chain of !f, each stage negated by
  /// Lemma 2: r~ = -q, q~ = -min(q, r), l~ = max(-q(T), min(-r(T), -l_own, V~_next(T))).
  /// Only for chains whose tubes are state expressions (no nested target,
  /// no lockstep); nullopt (nothing planned) otherwise.
  std::optional<Value> through_negation(const Formula& f, Frame fr) {
    const std::size_t first = p_.stages.size(), groups0 = p_.groups.size();
    const auto cache0 = nested_cache_;
    const bool bound0 = opt_.bound_under;
    auto rollback = [&] {
      p_.stages.resize(first);
      p_.groups.resize(groups0);
      nested_cache_ = cache0;
    };
    Value w;
    in_negation_ = true;
    opt_.bound_under = false;  // -max(V1, V2) is no bound of anything
    try {
      w = compile_direct(simplify(negate(f)), fr);
    } catch (const NotExactError&) {
      in_negation_ = false;
      opt_.bound_under = bound0;
      rollback();
      return std::nullopt;
    }
    in_negation_ = false;
    opt_.bound_under = bound0;
    const std::size_t end = p_.stages.size();
    bool chain = end > first && w.expr->op == Op::stage_value && w.expr->at && w.expr->index + 1 == end;
    for (std::size_t i = first; chain && i < end; ++i) {
      const Stage& s = p_.stages[i];
      chain = !s.group && deps(s.target).stages.empty() && deps(s.constraint).stages.empty();
      auto ts = deps(s.terminal).stages;
      chain = chain && ts.size() <= 1 && (ts.empty() || (s.downstream && ts[0] == *s.downstream && ts[0] >= first));
    }
    if (!chain) {
      rollback();
      return std::nullopt;
    }
    for (std::size_t i = first; i < end; ++i) {
      Stage& s = p_.stages[i];
      Expr l_own = s.terminal;
      if (s.downstream) {
        std::vector<Expr> rest;
        if (s.terminal->op == Op::max)
          for (auto& a : s.terminal->args)
            if (a->op != Op::stage_value) rest.push_back(a);
        l_own = max(rest);
      }
      Expr next = s.downstream ? Expr::stage_value(*s.downstream, s.t1) : Expr::inf();
      Expr r = s.target, q = s.constraint;
      s.target = -q;
      s.constraint = -min(q, r);
      s.terminal = max(-q, min({-r, -l_own, next}));
      s.rule = "negation through Lemma 2 of the chain of " + s.formula + " (" + s.rule + ")";
      s.result = "Lemma 2 (pathwise), " + s.result;
      s.formula = to_string(f);
      s.span = f->span;
      s.handover.clear();
    }
    return w;
  }

  Value compile_direct(const Formula& f, Frame fr) {
    Value v;
    switch (f->kind) {
      case FormulaKind::and_: v = compile_and(f, fr); break;
      case FormulaKind::or_: v = compile_or(f, fr); break;
      case FormulaKind::until:
      case FormulaKind::eventually: {
        if (f->kind == FormulaKind::until && !is_state_formula(f->args[0])) fail(reasons::until_constraint_temporal(f));
        auto rg = as_reach(f);
        v = compile_reach(rg, {}, fr, f);
        break;
      }
      case FormulaKind::always:
        if (!is_state_formula(f->args[0])) fail(reasons::always_of_temporal(f));
        v = compile_reach(std::nullopt, {GTerm{f->interval.lo, f->interval.hi, state_expr(f->args[0])}}, fr, f);
        break;
      case FormulaKind::release: v = compile_release(f, fr); break;
      default: v = {state_expr(f)};
    }
    return v;
  }

  std::optional<ReachGroup> as_reach(const Formula& f) {
    ReachGroup g;
    switch (f->kind) {
      case FormulaKind::until:
        if (!is_state_formula(f->args[0])) fail(reasons::until_constraint_temporal(f));
        g.q = state_expr(f->args[0]);
        g.branches.push_back({f->interval.lo, f->interval.hi, f->args[1]});
        break;
      case FormulaKind::eventually:
        g.branches.push_back({f->interval.lo, f->interval.hi, f->args[0]});
        break;
      case FormulaKind::always:
        if (f->interval.lo != 0 || !is_state_formula(f->args[0])) return std::nullopt;
        g.q = state_expr(f->args[0]);
        g.branches.push_back({f->interval.hi, f->interval.hi, f->args[0]});
        break;
      case FormulaKind::or_: {
        std::optional<ReachGroup> merged;
        for (auto& a : f->args) {
          auto r = as_reach(a);
          if (!r || (merged && merged->key != r->key)) return std::nullopt;
          if (!merged)
            merged = r;
          else {
            merged->branches.insert(merged->branches.end(), r->branches.begin(), r->branches.end());
            merged->members.insert(merged->members.end(), r->members.begin(), r->members.end());
          }
        }
        return merged;
      }
      default: return std::nullopt;
    }
    g.key = structural_key(strip_names(g.q));
    g.members.push_back(f);
    return g;
  }

  /// The operands of an n-ary and/or: the state formulas (as robustness
  /// expressions) and the temporal ones, each in order.
  std::pair<std::vector<Expr>, std::vector<Formula>> split_state_temporal(const Formula& f) {
    std::vector<Expr> state;
    std::vector<Formula> temporal;
    for (auto& a : f->args) {
      if (is_state_formula(a))
        state.push_back(state_expr(a));
      else
        temporal.push_back(a);
    }
    return {std::move(state), std::move(temporal)};
  }

  Value compile_or(const Formula& f, Frame fr) {
    auto [state, temporal] = split_state_temporal(f);
    Value v;
    if (temporal.size() == 1) {
      v = compile(temporal[0], fr);
    } else {
      std::optional<NotExact> why;
      std::optional<ReachGroup> merged;
      for (auto& t : temporal) {
        if (t->kind == FormulaKind::until && !is_state_formula(t->args[0])) fail(reasons::until_constraint_temporal(t));
        auto rg = as_reach(t);
        if (!rg) {
          why = reasons::disjunction_not_reach(f, t);
          break;
        }
        if (merged && merged->key != rg->key) {
          why = reasons::disjunction_different_constraints(f, merged->members[0], t);
          break;
        }
        if (!merged)
          merged = rg;
        else {
          merged->branches.insert(merged->branches.end(), rg->branches.begin(), rg->branches.end());
          merged->members.insert(merged->members.end(), rg->members.begin(), rg->members.end());
        }
      }
      if (why) {
        if (!(opt_.bound_under && why->boundable)) fail(*why);
        // sound under-approximation: max of the values of the disjuncts
        std::size_t first = p_.stages.size();
        std::vector<Expr> vs;
        for (auto& t : temporal) vs.push_back(compile(t, fr).expr);
        for (std::size_t i = first; i < p_.stages.size(); ++i) p_.stages[i].bound = true;
        v = {max(vs), true};
        p_.notes.push_back(fmt::format("`{}` is planned as the under-approximation max of its disjuncts' values "
                                       "(--bound under): {}",
                                       quote(f, m_.source.get()), why->why));
      } else {
        Formula tf = temporal.size() == f->args.size() ? f : formula::disj(temporal, f->span);
        v = compile_reach(merged, {}, fr, tf);
      }
    }
    if (!state.empty()) {
      state.push_back(v.expr);
      v.expr = max(state);
    }
    return v;
  }

  Value compile_and(const Formula& f, Frame fr) {
    auto [state, temporal] = split_state_temporal(f);
    Value v;
    if (temporal.size() == 1) {
      v = compile(temporal[0], fr);
    } else {
      std::vector<GTerm> gs;
      std::optional<ReachGroup> reach;
      Formula reach_f;
      for (auto& t : temporal) {
        switch (t->kind) {
          case FormulaKind::always:
            if (!is_state_formula(t->args[0])) fail(reasons::always_of_temporal(t));
            gs.push_back({t->interval.lo, t->interval.hi, state_expr(t->args[0])});
            break;
          case FormulaKind::until:
          case FormulaKind::eventually:
          case FormulaKind::or_: {
            if (t->kind == FormulaKind::until && !is_state_formula(t->args[0]))
              fail(reasons::until_constraint_temporal(t));
            auto rg = as_reach(t);
            if (!rg) fail(reasons::conjunction_member(f, t));
            if (reach) fail(reasons::conjunction_of_reaches(f, reach_f, t));
            reach = rg;
            reach_f = t;
            break;
          }
          default: fail(reasons::conjunction_member(f, t));
        }
      }
      Formula tf = temporal.size() == f->args.size() ? f : formula::conj(temporal, f->span);
      v = compile_reach(reach, gs, fr, tf);
    }
    if (!state.empty()) {
      state.push_back(v.expr);
      v.expr = min(state);
    }
    return v;
  }

  std::vector<double> breakpoints(std::vector<double> bps, double end, Frame fr) {
    bps.push_back(0);
    if (fr == Frame::absolute)
      for (double j : jumps_)
        if (j > 0 && j < end) {
          bps.push_back(j);
          used_jumps_.insert(j);
        }
    std::sort(bps.begin(), bps.end());
    bps.erase(std::unique(bps.begin(), bps.end(), same_time), bps.end());
    return bps;
  }

  static double snap(double x, const std::vector<double>& bps) {
    for (double b : bps)
      if (same_time(x, b)) return b;
    return x;
  }

  bool is_jump(double t, const std::vector<double>& formula_bps) const {
    auto has = [t](const std::vector<double>& v) {
      return std::any_of(v.begin(), v.end(), [t](double x) { return same_time(x, t); });
    };
    return has(jumps_) && !has(formula_bps);
  }

  std::string result_text(const Stage& s, bool jump, const char* base) const {
    std::string r = base ? std::string(base) + ", " : std::string();
    if (s.downstream) {
      if (jump)
        r += fmt::format("Corollary 1 (Algorithm 1: split at the jump t = {}), downstream = stage {}", s.t1,
                         *s.downstream + 1);
      else
        r += fmt::format("Theorem 1, downstream = stage {}", *s.downstream + 1);
    } else {
      r += "Theorem 2 (GRA value, last slice)";
    }
    return r;
  }

  std::size_t add_stage(Stage s, Frame fr) {
    s.id = p_.stages.size();
    s.solve_once = fr == Frame::nested;
    std::set<std::size_t> reads;
    for (const Expr* e : {&s.target, &s.constraint, &s.terminal})
      for (auto k : deps(*e).stages) reads.insert(k);
    s.reads.assign(reads.begin(), reads.end());
    for (auto k : s.reads)
      if (p_.stages[k].bound) s.bound = true;
    p_.stages.push_back(std::move(s));
    return p_.stages.back().id;
  }

  Value compile_reach(const std::optional<ReachGroup>& rg, const std::vector<GTerm>& gs, Frame fr,
                      const Formula& src) {
    std::vector<double> formula_bps;
    double B = 0, E = 0;
    if (rg)
      for (auto& br : rg->branches) {
        formula_bps.push_back(br.a);
        formula_bps.push_back(br.b);
        B = std::max(B, br.b);
      }
    for (auto& g : gs) {
      formula_bps.push_back(g.a);
      formula_bps.push_back(g.b);
      E = std::max(E, g.b);
    }
    formula_bps.push_back(0);
    const double end = std::max(B, E);
    auto bps = breakpoints(formula_bps, end, fr);
    // window ends as breakpoints (so that the comparisons below are exact)
    std::optional<ReachGroup> rg_snapped = rg;
    std::vector<GTerm> gs_snapped = gs;
    if (rg_snapped)
      for (auto& br : rg_snapped->branches) {
        br.a = snap(br.a, bps);
        br.b = snap(br.b, bps);
      }
    for (auto& g : gs_snapped) {
      g.a = snap(g.a, bps);
      g.b = snap(g.b, bps);
    }
    B = snap(B, bps);
    E = snap(E, bps);
    return reach_chain(rg_snapped, gs_snapped, fr, src, bps, formula_bps, B, E);
  }

  Value reach_chain(const std::optional<ReachGroup>& rg, const std::vector<GTerm>& gs, Frame fr, const Formula& src,
                    const std::vector<double>& bps, const std::vector<double>& formula_bps, double B, double E) {
    const std::string text = to_string(src);
    bool bound = false;

    // targets: state formulas, or nested temporal formulas solved once
    std::vector<Expr> targets;
    std::vector<std::vector<std::size_t>> handovers;
    if (rg) {
      for (auto& br : rg->branches) {
        if (is_state_formula(br.target)) {
          targets.push_back(state_expr(br.target));
          handovers.emplace_back();
          continue;
        }
        if (auto cause = time_variance(br.target); !cause.empty())
          fail(reasons::nested_time_varying(src, br.target, cause));
        Value w = compile(br.target, Frame::nested);
        bound = bound || w.bound;
        targets.push_back(w.expr);
        handovers.push_back(deps(w.expr).stages);
      }
    }
    auto g_active = [&](double t0, double t1) {
      std::vector<Expr> qs;
      for (auto& g : gs)
        if (g.a <= t0 && t1 <= g.b && g.a < g.b) qs.push_back(g.s);
      return min(qs);
    };

    // The avoid chain W of the G conjuncts over [0, E] and the reach chain
    // over [0, B], built slice by slice backward: on a slice where the reach
    // target reads W in lockstep, W's slice comes right before (one group).
    const char* rule = rules::until;
    if (src->kind == FormulaKind::eventually) rule = rules::eventually;
    if (rg && src->kind == FormulaKind::or_) {
      bool has_g = std::any_of(rg->members.begin(), rg->members.end(),
                               [](const Formula& m) { return m->kind == FormulaKind::always; });
      rule = has_g && rg->members.size() == 2 ? rules::gra : rules::disjunction;
    }
    if (!gs.empty()) rule = rules::reach_always_avoid;

    auto point_targets = [&](double t) {
      std::vector<Expr> ps;
      std::vector<std::size_t> hs;
      for (std::size_t i = 0; i < rg->branches.size(); ++i)
        if (rg->branches[i].a == t && rg->branches[i].b == t) {
          ps.push_back(targets[i]);
          hs.insert(hs.end(), handovers[i].begin(), handovers[i].end());
        }
      return std::make_pair(max(ps), hs);
    };

    std::map<double, std::size_t> w_at;
    std::optional<std::size_t> w_next, next;
    for (std::size_t k = bps.size() - 1; k-- > 0;) {
      const double t0 = bps[k], t1 = bps[k + 1];
      const bool jump = is_jump(t1, formula_bps);
      if (!gs.empty() && t1 <= E) {
        Stage s;
        s.t0 = t0;
        s.t1 = t1;
        s.constraint = g_active(t0, t1);
        // terminal: +inf at E (the constraint at E is applied by the projection)
        s.terminal = w_next ? Expr::stage_value(*w_next, t1) : Expr::inf();
        s.downstream = w_next;
        s.rule = s.constraint.is_constant(kInfinity)
                     ? std::string(rules::always) + " (terminal-only slice before the window)"
                     : std::string(rules::always) + " (avoid slice)";
        if (rg) s.rule += "; the W of reach-always-avoid";
        s.formula = text;
        s.span = src->span;
        s.result = result_text(s, jump, nullptr);
        w_next = add_stage(std::move(s), fr);
        w_at[t0] = *w_next;
      }
      if (!rg || t1 > B) continue;
      Stage s;
      s.t0 = t0;
      s.t1 = t1;
      std::vector<Expr> rs;
      std::set<std::size_t> hand;
      bool nested_target = false;
      for (std::size_t i = 0; i < rg->branches.size(); ++i) {
        auto& br = rg->branches[i];
        if (br.a <= t0 && t1 <= br.b && br.a < br.b) {
          rs.push_back(targets[i]);
          hand.insert(handovers[i].begin(), handovers[i].end());
          nested_target = nested_target || !handovers[i].empty();
        }
      }
      Expr R = max(rs);
      std::optional<std::size_t> w_here;
      if (!gs.empty() && t1 <= E) w_here = w_at.at(t0);
      if (w_here && !R.is_constant(-kInfinity)) {
        s.target = min(R, Expr::stage_value(*w_here, std::nullopt));
        hand.insert(*w_here);
      } else {
        s.target = R;
      }
      s.constraint = min(rg->q, g_active(t0, t1));
      auto [P, ph] = point_targets(t1);
      hand.insert(ph.begin(), ph.end());
      Expr l_own = P;
      if (!P.is_constant(-kInfinity) && !gs.empty() && t1 < E) l_own = min(P, Expr::stage_value(w_at.at(t1), t1));
      s.terminal = next ? max(l_own, Expr::stage_value(*next, t1)) : l_own;
      s.downstream = next;
      s.handover.assign(hand.begin(), hand.end());
      s.rule = rule;
      if (s.target.is_constant(-kInfinity)) s.rule += " (constrained terminal slice before the window)";
      s.formula = text;
      s.span = src->span;
      s.bound = bound;
      std::string base;
      if (rule == rules::gra) base = "definition of the GRA (paper Example 1)";
      if (nested_target) base = "nested reach: dynamic programming at the reach time";
      if (w_here && deps(s.target).stage_lockstep)
        base = "reach-always-avoid: dynamic programming at the reach time, W in lockstep";
      s.result = result_text(s, jump, base.empty() ? nullptr : base.c_str());
      std::size_t id = add_stage(std::move(s), fr);
      if (w_here && deps(p_.stages[id].target).stage_lockstep) {
        p_.groups.push_back({{*w_here, id}, t0, t1});
        p_.stages[*w_here].group = p_.groups.size() - 1;
        p_.stages[id].group = p_.groups.size() - 1;
      }
      next = id;
    }
    if (!rg) return {Expr::stage_value(w_at.at(0.0), 0.0), bound};
    if (!next) {
      // every window is the point [0, 0]: no game, the value is the target now
      auto [P, ph] = point_targets(0);
      Expr w0 = gs.empty() ? Expr::inf() : Expr::stage_value(w_at.at(0.0), 0.0);
      return {min({rg->q, P, w0}), bound};
    }
    return {Expr::stage_value(*next, 0.0), bound};
  }

  Value compile_release(const Formula& f, Frame fr) {
    if (!is_state_formula(f->args[0]) || !is_state_formula(f->args[1])) fail(reasons::release_temporal(f));
    const Expr s1 = state_expr(f->args[0]), s2 = state_expr(f->args[1]);
    std::vector<double> formula_bps{0, f->interval.lo, f->interval.hi};
    auto bps = breakpoints(formula_bps, f->interval.hi, fr);
    const double a = snap(f->interval.lo, bps), b = snap(f->interval.hi, bps);
    // the dual: (!S1) U[a,b] (!S2); every slice negated by Lemma 2:
    //   r~ = -q, q~ = -min(q, r), l~ = max(-q(T), min(-r(T), -l_own, V~_next(T)))
    std::optional<std::size_t> next;
    for (std::size_t k = bps.size() - 1; k-- > 0;) {
      double t0 = bps[k], t1 = bps[k + 1];
      Expr qd = -s1;
      Expr rd = (a <= t0 && t1 <= b && a < b) ? -s2 : Expr::neg_inf();
      Expr ld = (a == b && b == t1) ? -s2 : Expr::neg_inf();
      Stage s;
      s.t0 = t0;
      s.t1 = t1;
      s.target = -qd;
      s.constraint = -min(qd, rd);
      s.terminal = max(-qd, min({-rd, -ld, next ? Expr::stage_value(*next, t1) : Expr::inf()}));
      s.downstream = next;
      s.rule = rules::release;
      s.formula = to_string(f);
      s.span = f->span;
      s.result = result_text(s, is_jump(t1, formula_bps), "Lemma 2 (negation of the dual until's GRA, pathwise)");
      next = add_stage(std::move(s), fr);
    }
    return {Expr::stage_value(*next, 0.0)};
  }
};

}  // namespace

namespace {
Plan verified(Plan p) {
  auto errors = verify(p);
  if (!errors.empty())
    throw std::logic_error(fmt::format("internal error: the plan of `{}` violates its invariants: {}", p.spec,
                                       fmt::join(errors, "; ")));
  return p;
}
}  // namespace

Plan plan_formula(const Model& model, const Formula& formula, const std::string& name, const PlanOptions& options) {
  Planner p(model, options);
  try {
    return verified(p.run(formula, name, formula->span));
  } catch (const NotExactError& e) {
    throw DiagnosticError({to_diagnostic(e.reason, model.source.get())});
  }
}

Classification classify(const Model& model, const std::string& spec_name, const PlanOptions& options) {
  Classification c;
  const SpecIR* spec = model.find_spec(spec_name);
  if (!spec) throw std::invalid_argument(fmt::format("no spec named `{}`", spec_name));
  try {
    Planner p(model, options);
    Plan pl = p.run(spec->formula, spec->name, spec->span);
    c.exact = !pl.bound;
    c.stages = pl.stages.size();
    c.rule = pl.answer_stage ? pl.stages[*pl.answer_stage].rule : std::string(rules::state);
  } catch (const NotExactError& e) {
    c.reason = e.reason;
  }
  return c;
}

Plan plan(const Model& model, const std::string& spec_name, const PlanOptions& options) {
  const SpecIR* spec = model.find_spec(spec_name);
  if (!spec) {
    Diagnostic d;
    d.file = model.source ? model.source->name() : "";
    std::vector<std::string> names;
    for (auto& s : model.specs) names.push_back(s.name);
    d.message = fmt::format("no spec named `{}` (the file has: {})", spec_name, fmt::join(names, ", "));
    throw DiagnosticError({d});
  }
  Planner p(model, options);
  Plan result;
  try {
    result = verified(p.run(spec->formula, spec->name, spec->span));
  } catch (const NotExactError& e) {
    throw DiagnosticError({to_diagnostic(e.reason, model.source.get(), options.bound_under)});
  }
  if (options.bound_under && !result.bound) {
    Diagnostic d;
    d.severity = Severity::warning;
    d.file = model.source ? model.source->name() : "";
    d.span = spec->span;
    d.message = fmt::format("--bound under does not apply to '{}': it is exactly decomposable, so its plan is exact",
                            spec->name);
    result.warnings.push_back(std::move(d));
  }
  return result;
}

}  // namespace hjc
