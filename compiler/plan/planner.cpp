// plan: Model -> Plan, one function per rule of planner.hpp's table. Each
// precondition of a rule is checked in one place: as_reach (the constraint
// of U is a state formula), as_always (G of a state formula), release (both
// sides state formulas), nested_target (time-invariant problem).
#include "compiler/plan/planner.hpp"
#include "grammar/messages.hpp"

#include "compiler/plan/reasons.hpp"
#include "compiler/plan/lemma2.hpp"
#include "compiler/plan/plan_builder.hpp"
#include "compiler/plan/simplify.hpp"
#include "compiler/plan/unbounded.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <variant>
#include <map>
#include <set>
#include <stdexcept>

namespace hjc {

namespace {

using namespace planning;

[[noreturn]] void fail(const NotExact& n) { throw NotExactError{n}; }

void collect_pred_jumps(const Formula& f, std::set<double>& out) {
  if (f->kind == FormulaKind::pred)
    for (double j : jump_times(f->pred)) out.insert(j);
  for (auto& a : f->args) collect_pred_jumps(a, out);
}

bool depends_on_time(const Formula& f) {
  if (f->kind == FormulaKind::pred && deps(f->pred).time) return true;
  return std::any_of(f->args.begin(), f->args.end(), depends_on_time);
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

/// Precondition of the always rule: G of a state formula.
GTerm as_always(const Formula& g) {
  if (!is_state_formula(g->args[0])) fail(reasons::always_of_temporal(g));
  return {g->interval.lo, g->interval.hi, state_expr(g->args[0]), g->interval.far_end};
}

std::optional<ReachGroup> as_reach(const Formula& f);

/// Merges the reach groups of `members` (the disjuncts of `disj`) into `out`;
/// the reason when one is no reach task or its constraint differs.
std::optional<NotExact> merge_reaches(const Formula& disj, const std::vector<Formula>& members,
                                      std::optional<ReachGroup>& out) {
  for (auto& t : members) {
    auto rg = as_reach(t);
    if (!rg) return reasons::disjunction_not_reach(disj, t);
    if (out && out->key != rg->key) return reasons::disjunction_different_constraints(disj, out->members[0], t);
    if (!out) {
      out = std::move(rg);
      continue;
    }
    out->branches.insert(out->branches.end(), rg->branches.begin(), rg->branches.end());
    out->members.insert(out->members.end(), rg->members.begin(), rg->members.end());
  }
  return std::nullopt;
}

/// `f` as a reach group: an until (precondition: its constraint is a state
/// formula), an eventually, G[0,b] q, or a disjunction of those sharing q.
std::optional<ReachGroup> as_reach(const Formula& f) {
  ReachGroup g;
  switch (f->kind) {
    case FormulaKind::until:
      if (!is_state_formula(f->args[0])) fail(reasons::until_constraint_temporal(f));
      g.q = state_expr(f->args[0]);
      g.branches.push_back({f->interval.lo, f->interval.hi, f->args[1]});
      break;
    case FormulaKind::eventually: g.branches.push_back({f->interval.lo, f->interval.hi, f->args[0]}); break;
    case FormulaKind::always:
      if (f->interval.lo != 0 || !is_state_formula(f->args[0])) return std::nullopt;
      g.q = state_expr(f->args[0]);
      g.branches.push_back({f->interval.hi, f->interval.hi, f->args[0]});
      break;
    case FormulaKind::or_: {
      std::optional<ReachGroup> merged;
      if (merge_reaches(f, f->args, merged)) return std::nullopt;
      return merged;
    }
    default: return std::nullopt;
  }
  g.key = structural_key(strip_names(g.q));
  g.members.push_back(f);
  return g;
}

/// G[a,inf) of a temporal formula, or G[0,H] F[0,T] S: a recurrence (the clock rule).
bool is_recurrence(const Formula& f) {
  if (f->kind != FormulaKind::always || is_state_formula(f->args[0])) return false;
  if (f->interval.far_end) return true;
  const Formula& body = f->args[0];
  return f->interval.lo == 0 && body->kind == FormulaKind::eventually && body->interval.lo == 0 &&
         !body->interval.far_end && body->interval.hi > 0 && is_state_formula(body->args[0]);
}

/// The GRA form: a disjunction of exactly an until / eventually and G[0,b] q.
bool is_gra_form(const ReachGroup& rg) {
  bool has_g = std::any_of(rg.members.begin(), rg.members.end(),
                           [](const Formula& m) { return m->kind == FormulaKind::always; });
  return has_g && rg.members.size() == 2;
}

class Planner {
 public:
  Planner(const Model& m, const PlanOptions& o) : m_(m), opt_(o) {}

  Plan run(const Formula& f0, const std::string& name, SourceSpan span) {
    Formula f = opt_.simplify ? simplify(f0) : f0;
    Plan& p = b_.plan;
    p.spec = name;
    p.formula = to_string(f);
    p.span = span;
    // [a, inf): planned with inf at a far end past every finite breakpoint,
    // the stages ending there solved to convergence (unbounded.hpp)
    const Formula unbounded = first_unbounded(f);
    const double finite = unbounded ? finite_horizon(f) : 0.0, far_end = finite + 1.0;
    if (unbounded) {
      require_time_invariant(m_, f);
      f = truncate_unbounded(f, far_end);
    }
    std::set<double> js(m_.system.jump_times.begin(), m_.system.jump_times.end());
    collect_pred_jumps(f, js);
    b_.jumps.assign(js.begin(), js.end());
    Value v = plan(f, Frame::absolute);
    v.expr = drop_unread_stages(b_, v.expr);
    b_.cite_all();
    p.answer = v.expr;
    p.bound = v.bound;
    auto d = deps(v.expr);
    if (v.expr->op == Op::stage_value)
      p.answer_stage = v.expr->index;
    else if (!d.stages.empty())
      p.answer_stage = d.stages.back();
    p.jump_times.assign(b_.used_jumps.begin(), b_.used_jumps.end());  // a set: sorted, unique
    for (auto& pr : m_.preds) p.predicates.emplace_back(pr.name, to_string(pr.body));
    if (unbounded)
      if (auto why = mark_converging(p, finite, far_end, unbounded)) fail(*why);
    return std::move(p);
  }

 private:
  const Model& m_;
  PlanOptions opt_;
  Builder b_;
  std::map<std::string, Value> nested_cache_;
  bool in_negation_ = false;  // planning !f for through_negation()

  /// Any formula: a state formula, a row of the table by its top operator,
  /// or (when that fails for a conjunction / disjunction) the negation of
  /// a chain. Nested formulas are shared: equal ones are solved once.
  Value plan(const Formula& f, Frame fr) {
    if (is_state_formula(f)) return {state_expr(f)};  // S: no stage
    std::string key;
    if (fr == Frame::nested) {
      key = structural_key(f);
      if (auto it = nested_cache_.find(key); it != nested_cache_.end()) return it->second;
    }
    Value v;
    try {
      v = by_operator(f, fr);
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

  Value by_operator(const Formula& f, Frame fr) {
    switch (f->kind) {
      case FormulaKind::and_: return conjunction(f, fr);
      case FormulaKind::or_: return disjunction(f, fr);
      case FormulaKind::until:
      case FormulaKind::eventually: return until(f, fr);
      case FormulaKind::always:
        if (is_recurrence(f)) return recurrence(f, {f}, f, fr);
        return always({as_always(f)}, f, fr);
      case FormulaKind::release: return release(f, fr);
      default: return {state_expr(f)};
    }
  }

  // ---- the rows of the table ---------------------------------------------

  /// S1 U[a,b] S2, F[a,b] S: a slice per window end (Theorem 1).
  Value until(const Formula& f, Frame fr) {
    const char* rule = f->kind == FormulaKind::eventually ? rules::eventually : rules::until;
    return reach(as_reach(f), {}, rule, nullptr, f, fr);
  }

  /// G[a,b] S and conjunctions of such G: a time-varying constraint tube.
  Value always(std::vector<GTerm> gs, const Formula& src, Frame fr) {
    return reach(std::nullopt, std::move(gs), rules::always, nullptr, src, fr);
  }

  /// (S1 U[0,b] S2) | G[0,b] S1 (Example 1), and disjunctions of untils
  /// sharing their constraint (Example 2).
  Value shared_constraint(const ReachGroup& rg, const Formula& src, Frame fr) {
    if (is_gra_form(rg)) return reach(rg, {}, rules::gra, "definition of the GRA (paper Example 1)", src, fr);
    return reach(rg, {}, rules::disjunction, nullptr, src, fr);
  }

  /// G[..] S & ... & (reach group): W in lockstep.
  Value reach_always_avoid(const ReachGroup& rg, std::vector<GTerm> gs, const Formula& src, Frame fr) {
    return reach(rg, std::move(gs), rules::reach_always_avoid, nullptr, src, fr);
  }

  /// S1 U[a,b] Phi, Phi temporal: Phi's chain solved once (precondition:
  /// the dynamics and Phi's predicates do not depend on t).
  Target nested_target(const Formula& outer, const Formula& inner, bool& bound) {
    if (auto cause = time_variance(inner); !cause.empty()) fail(reasons::nested_time_varying(outer, inner, cause));
    Value w = plan(inner, Frame::nested);
    bound = bound || w.bound;
    return {w.expr, deps(w.expr).stages, inner};
  }

  /// G[0,inf) F[0,T] p, with the G[0,inf) S of `parts` (the temporal
  /// operands of its conjunction, `rec` among them) as every period's
  /// constraint, or G[0,H] F[0,T] p alone: one stage on the clock c in
  /// [0, T], its target min(p, V(x, c = 0)) the reset, a read of its own
  /// value (docs/recurrence.md).
  Value recurrence(const Formula& rec, const std::vector<Formula>& parts, const Formula& src, Frame fr) {
    if (rec->interval.lo != 0) fail(reasons::recurrence(rec, say<msg::recurrence_late_start>(rec->interval.lo)));
    // G[0,inf) (S & F[0,T] p) is G[0,inf) S & G[0,inf) F[0,T] p
    std::vector<Expr> qs;
    Formula body = rec->args[0];
    const bool finite = !rec->interval.far_end;
    if (finite)  // G[0,H] F[0,T] p alone: past H nothing more is owed, so no constraint may run on
      for (auto& t : parts)
        if (t != rec) fail(reasons::recurrence(src, say<msg::recurrence_beside_finite>(to_string(t))));
    if (body->kind == FormulaKind::and_) {
      auto [state, temporal] = split_state_temporal(body);
      if (temporal.size() == 1) {
        qs = std::move(state);
        body = temporal[0];
      }
    }
    if (body->kind != FormulaKind::eventually || body->interval.lo != 0 || !(body->interval.hi > 0) ||
        body->interval.far_end || !is_state_formula(body->args[0]))
      fail(reasons::recurrence(rec, say<msg::recurrence_body>(to_string(rec->args[0]))));
    for (auto& t : parts) {
      if (t == rec) continue;
      if (is_recurrence(t)) fail(reasons::recurrence(src, say<msg::recurrence_two>(to_string(rec), to_string(t))));
      if (t->kind != FormulaKind::always || t->interval.lo != 0 || !t->interval.far_end ||
          !is_state_formula(t->args[0]))
        fail(reasons::recurrence(src, say<msg::recurrence_beside>(to_string(t))));
      qs.push_back(state_expr(t->args[0]));
    }
    PlanStage s;
    s.t0 = 0;
    s.t1 = body->interval.hi;
    s.constraint = min(qs);
    s.rule = rules::recurrence;
    s.formula = to_string(src);
    s.span = src->span;
    s.recur = true;
    s.clock_steps = std::max<std::size_t>(opt_.clock_samples, 1);
    if (finite) {
      // H a whole number of clock steps: the solve runs (H + T) / dc blocks
      const double H = rec->interval.hi, T = s.t1;
      std::size_t k = s.clock_steps;
      auto whole = [&](std::size_t n) {
        const double m = H * static_cast<double>(n) / T;
        return std::fabs(m - std::round(m)) <= 1e-9 * std::max(1.0, m);
      };
      while (!whole(k) && k < 64 * s.clock_steps) ++k;
      if (!whole(k)) fail(reasons::recurrence(rec, say<msg::recurrence_horizon_steps>(H, T)));
      s.clock_steps = k;
      s.recur_horizon = H;
    }
    b_.plan.clock_samples = std::max(b_.plan.clock_samples, s.clock_steps);
    const std::size_t id =
        b_.add_stage(std::move(s),
                     {"recurrence through the clock (docs/recurrence.md)", false,
                      finite ? exact_because::recurrence_finite : exact_because::recurrence},
                     fr);
    PlanStage& st = b_.plan.stages[id];
    st.solve_once = true;  // stage time is the clock, restarted at every visit
    st.target = min(std::vector<Expr>{state_expr(body->args[0]), Expr::stage_value(id, 0.0)});
    st.reads.push_back(id);
    std::sort(st.reads.begin(), st.reads.end());
    st.handover = {id};
    return {Expr::stage_value(id, 0.0)};
  }

  /// S1 R[a,b] S2: the dual (!S1) U[a,b] (!S2), every slice negated by Lemma 2.
  Value release(const Formula& f, Frame fr) {
    if (!is_state_formula(f->args[0]) || !is_state_formula(f->args[1])) fail(reasons::release_temporal(f));
    const Expr s1 = state_expr(f->args[0]), s2 = state_expr(f->args[1]);
    std::vector<double> ends{0, f->interval.lo, f->interval.hi};
    auto bps = b_.breakpoints(ends, f->interval.hi, fr);
    const double a = snap(f->interval.lo, bps), b = snap(f->interval.hi, bps);
    std::optional<std::size_t> next;
    for (std::size_t k = bps.size() - 1; k-- > 0;) {
      const double t0 = bps[k], t1 = bps[k + 1];
      const Expr qd = -s1;
      const Expr rd = (a <= t0 && t1 <= b && a < b) ? -s2 : Expr::neg_inf();
      const Expr ld = (a == b && b == t1) ? -s2 : Expr::neg_inf();
      Tubes n = negate_by_lemma2(rd, qd, ld, next ? Expr::stage_value(*next, t1) : Expr::inf());
      PlanStage s;
      s.t0 = t0;
      s.t1 = t1;
      s.target = n.target;
      s.constraint = n.constraint;
      s.terminal = n.terminal;
      s.downstream = next;
      s.rule = rules::release;
      s.formula = to_string(f);
      s.span = f->span;
      next = b_.add_stage(std::move(s),
                          {"Lemma 2 (negation of the dual until's GRA, pathwise)", b_.is_jump(t1, ends),
                           exact_because::release},
                          fr);
    }
    return {Expr::stage_value(*next, 0.0)};
  }

  /// S & Phi (min with S at the start time), and the conjunction rows: G
  /// conjuncts alone, or with one reach task (reach-always-avoid).
  Value conjunction(const Formula& f, Frame fr) {
    return with_state_operands(f, fr, /*is_and=*/true, [&](const std::vector<Formula>& temporal) {
      Formula tf = temporal.size() == f->args.size() ? f : formula::conj(temporal, f->span);
      for (auto& t : temporal)
        if (is_recurrence(t)) return recurrence(t, temporal, tf, fr);
      std::vector<GTerm> gs;
      std::vector<ReachGroup> tasks;
      std::vector<Formula> task_fs;
      for (auto& t : temporal) {
        if (t->kind == FormulaKind::always) {
          gs.push_back(as_always(t));
          continue;
        }
        auto r = t->kind == FormulaKind::until || t->kind == FormulaKind::eventually || t->kind == FormulaKind::or_
                     ? as_reach(t)
                     : std::nullopt;
        if (!r) fail(reasons::conjunction_member(f, t));
        tasks.push_back(std::move(*r));
        task_fs.push_back(t);
      }
      if (tasks.size() >= 2) return memory(f, tasks, task_fs, {(1u << tasks.size()) - 1}, std::move(gs), tf, fr);
      if (tasks.size() == 1) return reach_always_avoid(tasks[0], std::move(gs), tf, fr);
      return always(std::move(gs), tf, fr);
    });
  }

  /// An and / or with its state operands S taken at the start time (min /
  /// max with the temporal part's value: S is fixed by the start state); the
  /// temporal operands planned by `several` when there are two or more.
  template <typename Several>
  Value with_state_operands(const Formula& f, Frame fr, bool is_and, Several several) {
    auto [state, temporal] = split_state_temporal(f);
    Value v = temporal.size() == 1 ? plan(temporal[0], fr) : several(temporal);
    if (!state.empty()) {
      state.push_back(v.expr);
      v.expr = is_and ? min(state) : max(state);
    }
    return v;
  }

  /// Conjunctions of reach tasks (and disjunctions of them): one GRA value
  /// per set of achieved tasks, in lockstep (memory_chain.cpp).
  Value memory(const Formula& where, const std::vector<ReachGroup>& tasks, const std::vector<Formula>& task_fs,
               std::vector<std::uint32_t> clauses, std::vector<GTerm> gs, const Formula& src, Frame fr) {
    if (tasks.size() > opt_.max_memory_tasks || tasks.size() > 16)
      fail(reasons::conjunction_of_reaches(where, task_fs, std::min<std::size_t>(opt_.max_memory_tasks, 16)));
    MemoryChain c;
    c.clauses = std::move(clauses);
    c.avoid = std::move(gs);
    c.src = src;
    std::set<std::string> used;
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      MemoryTask t;
      t.reach = tasks[i];
      t.member = task_fs[i];
      for (auto& br : t.reach.branches) {
        if (!is_state_formula(br.target)) fail(reasons::memory_temporal_target(where, task_fs[i], br.target));
        t.targets.push_back(state_expr(br.target));
      }
      t.label = t.reach.branches.size() == 1 ? to_string(t.reach.branches[0].target) : to_string(task_fs[i]);
      const bool plain = !t.label.empty() && std::all_of(t.label.begin(), t.label.end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
      });
      if (!plain || used.count(t.label)) t.label = fmt::format("task{}", i + 1);
      used.insert(t.label);
      c.tasks.push_back(std::move(t));
    }
    return memory_chain(b_, std::move(c), fr);
  }

  /// A disjunction whose disjuncts are conjunctions of reach tasks (or reach
  /// tasks): one memory over all their tasks, done once a disjunct's are
  /// achieved; the reason when it does not fit (a G part, a state part,
  /// constraints that differ).
  std::variant<Value, NotExact> disjunction_of_conjunctions(const Formula& f, const std::vector<Formula>& members,
                                                            Frame fr) {
    std::vector<ReachGroup> tasks;
    std::vector<Formula> task_fs;
    std::vector<std::string> keys;
    std::vector<std::uint32_t> clauses;
    for (auto& d : members) {
      std::vector<Formula> parts = d->kind == FormulaKind::and_ ? d->args : std::vector<Formula>{d};
      std::uint32_t clause = 0;
      for (auto& t : parts) {
        std::optional<ReachGroup> r;
        if (t->kind == FormulaKind::until || t->kind == FormulaKind::eventually || t->kind == FormulaKind::or_)
          r = as_reach(t);
        if (!r) return reasons::memory_dnf_shared(f, d);
        if (!tasks.empty() && r->key != tasks[0].key) return reasons::memory_dnf_shared(f, d);
        const std::string key = structural_key(t);
        auto it = std::find(keys.begin(), keys.end(), key);
        std::size_t idx = static_cast<std::size_t>(it - keys.begin());
        if (it == keys.end()) {
          if (keys.size() >= 31) return reasons::conjunction_of_reaches(f, task_fs, opt_.max_memory_tasks);
          keys.push_back(key);
          tasks.push_back(std::move(*r));
          task_fs.push_back(t);
        }
        clause |= 1u << idx;
      }
      clauses.push_back(clause);
    }
    return memory(f, tasks, task_fs, std::move(clauses), {}, f, fr);
  }

  /// S | Phi (max with S at the start time), and the disjunction rows:
  /// reach tasks sharing a constraint, or (`--bound under`) max(V1, V2).
  Value disjunction(const Formula& f, Frame fr) {
    return with_state_operands(f, fr, /*is_and=*/false, [&](const std::vector<Formula>& temporal) {
      std::optional<ReachGroup> merged;
      const bool of_conjunctions = std::any_of(temporal.begin(), temporal.end(), [](const Formula& t) {
        return t->kind == FormulaKind::and_;
      });
      Formula tf = temporal.size() == f->args.size() ? f : formula::disj(temporal, f->span);
      std::optional<NotExact> why = of_conjunctions ? std::nullopt : merge_reaches(f, temporal, merged);
      Value v;
      if (of_conjunctions) {
        auto r = disjunction_of_conjunctions(tf, temporal, fr);
        if (auto* val = std::get_if<Value>(&r))
          v = *val;
        else
          why = std::get<NotExact>(r);
      }
      if (why) {
        if (!(opt_.bound_under && why->boundable)) fail(*why);
        return bounded(f, temporal, *why, fr);
      }
      return of_conjunctions ? v : shared_constraint(*merged, tf, fr);
    });
  }

  /// `--bound under`: the sound under-approximation max of the disjuncts' values.
  Value bounded(const Formula& f, const std::vector<Formula>& disjuncts, const NotExact& why, Frame fr) {
    const std::size_t first = b_.plan.stages.size();
    std::vector<Expr> vs;
    for (auto& t : disjuncts) vs.push_back(plan(t, fr).expr);
    for (std::size_t i = first; i < b_.plan.stages.size(); ++i) b_.plan.stages[i].bound = true;
    b_.plan.notes.push_back(say<msg::planned_under_approximation_max>(quote(f, m_.source.get()), why.why));
    return {max(vs), true};
  }

  /// Phi whose negation is a chain with state tubes only (no nested target,
  /// no lockstep): that chain, each stage negated by Lemma 2; nullopt
  /// (nothing planned) otherwise.
  std::optional<Value> through_negation(const Formula& f, Frame fr) {
    const auto mark = b_.mark();
    const auto cache0 = nested_cache_;
    const bool bound0 = opt_.bound_under;
    auto rollback = [&] {
      b_.rollback(mark);
      nested_cache_ = cache0;
    };
    Value w;
    in_negation_ = true;
    opt_.bound_under = false;  // -max(V1, V2) is no bound of anything
    try {
      w = by_operator(simplify(negate(f)), fr);
    } catch (const NotExactError&) {
      in_negation_ = false;
      opt_.bound_under = bound0;
      rollback();
      return std::nullopt;
    }
    in_negation_ = false;
    opt_.bound_under = bound0;
    if (!is_plain_chain(mark.stages, w)) {
      rollback();
      return std::nullopt;
    }
    for (std::size_t i = mark.stages; i < b_.plan.stages.size(); ++i) negate_stage(i, f);
    return w;
  }

  /// Stages [first, end) form one chain read at its last stage, each with
  /// state tubes and a terminal that reads at most its downstream stage.
  bool is_plain_chain(std::size_t first, const Value& w) const {
    const auto& st = b_.plan.stages;
    const std::size_t end = st.size();
    bool chain = end > first && w.expr->op == Op::stage_value && w.expr->at && w.expr->index + 1 == end;
    for (std::size_t i = first; chain && i < end; ++i) {
      const PlanStage& s = st[i];
      chain = !s.group && deps(s.target).stages.empty() && deps(s.constraint).stages.empty();
      auto ts = deps(s.terminal).stages;
      chain = chain && ts.size() <= 1 && (ts.empty() || (s.downstream && ts[0] == *s.downstream && ts[0] >= first));
    }
    return chain;
  }

  /// Stage i of the chain of !f, negated by Lemma 2 into a stage of f.
  void negate_stage(std::size_t i, const Formula& f) {
    PlanStage& s = b_.plan.stages[i];
    Expr l_own = s.terminal;
    if (s.downstream) {
      std::vector<Expr> rest;
      if (s.terminal->op == Op::max)
        for (auto& a : s.terminal->args)
          if (a->op != Op::stage_value) rest.push_back(a);
      l_own = max(rest);
    }
    Expr next = s.downstream ? Expr::stage_value(*s.downstream, s.t1) : Expr::inf();
    Tubes n = negate_by_lemma2(s.target, s.constraint, l_own, next);
    s.target = n.target;
    s.constraint = n.constraint;
    s.terminal = n.terminal;
    s.rule = "negation through Lemma 2 of the chain of " + s.formula + " (" + s.rule + ")";
    Citation& c = b_.cites[i];
    c.base = c.base.empty() ? "Lemma 2 (pathwise)" : "Lemma 2 (pathwise), " + c.base;
    c.exact_because = exact_because::negated_chain;
    s.formula = to_string(f);
    s.span = f->span;
    s.handover.clear();
  }

  // ---- shared by the reach / avoid rows ----------------------------------

  /// The chain of a reach group and / or G conjuncts under `rule`: targets
  /// (state formulas, or nested targets solved once), then the slices.
  Value reach(std::optional<ReachGroup> rg, std::vector<GTerm> gs, const char* rule, const char* base,
              const Formula& src, Frame fr) {
    Chain c;
    c.rule = rule;
    c.base = base;
    c.avoid = std::move(gs);
    c.src = src;
    if (rg)
      for (auto& br : rg->branches)
        c.targets.push_back(is_state_formula(br.target) ? Target{state_expr(br.target), {}, nullptr}
                                                        : nested_target(src, br.target, c.bound));
    c.reach = std::move(rg);
    // a nested target beside G conjuncts: planned again with what remains of them
    c.clock_samples = opt_.negative_control_nested_min ? 0 : std::max<std::size_t>(opt_.clock_samples, 1);
    bool carried_bound = false;
    c.plan_nested = [this, &src, &carried_bound](const Formula& f) { return nested_target(src, f, carried_bound); };
    Value v = slice_chain(b_, std::move(c), fr);
    v.bound = v.bound || carried_bound;
    return v;
  }

  /// Why `inner` cannot be a nested target solved once ("" when it can).
  std::string time_variance(const Formula& inner) const {
    if (!m_.system.jump_times.empty())
      return say<msg::dynamics_jump_t>(fmt::join(m_.system.jump_times, ", "));
    if (m_.system.time_varying) return "the dynamics depend on t";
    if (depends_on_time(inner)) return "its predicates depend on t";
    return "";
  }
};

Diagnostic no_such_spec(const Model& model, const std::string& spec_name) {
  Diagnostic d;
  d.file = model.source ? model.source->name() : "";
  std::vector<std::string> names;
  for (auto& s : model.specs) names.push_back(s.name);
  d.message = say<msg::no_spec_named_file>(spec_name, fmt::join(names, ", "));
  return d;
}

Plan verified(Plan p) {
  auto errors = verify(p);
  if (!errors.empty())
    throw std::logic_error(say<msg::internal_error_plan_violates>(p.spec,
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

const SpecIR& spec_named(const Model& model, const std::string& spec_name) {
  const SpecIR* spec = model.find_spec(spec_name);
  if (!spec) throw std::invalid_argument(no_such_spec(model, spec_name).message);
  return *spec;
}

Classification classify(const Model& model, const std::string& spec_name, const PlanOptions& options) {
  Classification c;
  const SpecIR* spec = &spec_named(model, spec_name);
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
  if (!spec) throw DiagnosticError({no_such_spec(model, spec_name)});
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
    d.message = say<msg::bound_under_exact>(spec->name);
    result.warnings.push_back(std::move(d));
  }
  return result;
}

}  // namespace hjc
