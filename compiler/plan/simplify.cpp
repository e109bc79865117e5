// simplify: value-preserving rewrites of an NNF formula (see simplify.hpp).
#include "compiler/plan/simplify.hpp"

#include <map>
#include <set>

namespace hjc {

namespace {

bool is_true(const Formula& f) {
  return (f->kind == FormulaKind::constant && f->value) ||
         (f->kind == FormulaKind::pred && f->pred.is_constant(kInfinity));
}
bool is_false(const Formula& f) {
  return (f->kind == FormulaKind::constant && !f->value) ||
         (f->kind == FormulaKind::pred && f->pred.is_constant(-kInfinity));
}

Formula junction(FormulaKind k, const Formula& f, std::vector<Formula> args) {
  const bool is_and = k == FormulaKind::and_;
  std::vector<Formula> kept;
  std::set<std::string> seen;
  // G over one interval (in a conjunction) / F over one interval (in a
  // disjunction), with state bodies: merged into one operator.
  const FormulaKind mergeable = is_and ? FormulaKind::always : FormulaKind::eventually;
  std::map<std::pair<double, double>, std::size_t> merged_at;
  for (auto& a : args) {
    if (is_and ? is_true(a) : is_false(a)) continue;
    if (is_and ? is_false(a) : is_true(a)) return formula::constant(!is_and, f->span);
    if (a->kind == mergeable && is_state_formula(a->args[0])) {
      auto key = std::make_pair(a->interval.lo, a->interval.hi);
      auto it = merged_at.find(key);
      if (it != merged_at.end()) {
        auto& prev = kept[it->second];
        auto body = is_and ? formula::conj({prev->args[0], a->args[0]}, prev->args[0]->span)
                           : formula::disj({prev->args[0], a->args[0]}, prev->args[0]->span);
        prev = is_and ? formula::always(body, prev->interval, SourceSpan::merge(prev->span, a->span), prev->op_span)
                      : formula::eventually(body, prev->interval, SourceSpan::merge(prev->span, a->span),
                                            prev->op_span);
        continue;
      }
      merged_at[key] = kept.size();
    }
    if (!seen.insert(structural_key(a)).second) continue;  // share identical subformulas
    kept.push_back(a);
  }
  if (kept.empty()) return formula::constant(is_and, f->span);
  if (kept.size() == 1) return kept[0];
  return is_and ? formula::conj(std::move(kept), f->span) : formula::disj(std::move(kept), f->span);
}

}  // namespace

Formula simplify(const Formula& f) {
  using K = FormulaKind;
  std::vector<Formula> args;
  for (auto& a : f->args) args.push_back(simplify(a));
  switch (f->kind) {
    case K::constant: return f;
    case K::pred:
      if (is_true(f)) return formula::constant(true, f->span);
      if (is_false(f)) return formula::constant(false, f->span);
      return f;
    case K::and_:
    case K::or_: return junction(f->kind, f, std::move(args));
    case K::eventually:
      if (is_true(args[0]) || is_false(args[0])) return args[0];
      if (f->interval.hi == 0) return args[0];  // F[0,0] a = a
      return formula::eventually(args[0], f->interval, f->span, f->op_span);
    case K::always:
      if (is_true(args[0]) || is_false(args[0])) return args[0];
      // G[a,b] G[c,d] f = G[a+c, b+d] f: every s in [a, b] and r in [c, d]
      // is every u in their sum [a+c, b+d], and min over s of min over r is
      // min over u (the same robustness)
      if (args[0]->kind == K::always)
        return simplify(formula::always(args[0]->args[0],
                                        Interval{f->interval.lo + args[0]->interval.lo,
                                                 f->interval.hi + args[0]->interval.hi, f->interval.span},
                                        f->span, f->op_span));
      if (f->interval.hi == 0) return args[0];  // G[0,0] a = a
      if (f->interval.lo == f->interval.hi)     // G[a,a] a = F[a,a] a: a point window
        return formula::eventually(args[0], f->interval, f->span, f->op_span);
      return formula::always(args[0], f->interval, f->span, f->op_span);
    case K::until:
      // closed semantics: the constraint holds on [t, s] including the reach time
      if (is_false(args[1]) || is_false(args[0])) return formula::constant(false, f->span);
      if (is_true(args[0])) return simplify(formula::eventually(args[1], f->interval, f->span, f->op_span));
      if (is_true(args[1])) {
        if (f->interval.lo == 0) return args[0];  // S holds at t
        return formula::always(args[0], Interval{0, f->interval.lo, f->interval.span}, f->span, f->op_span);
      }
      if (f->interval.hi == 0) return simplify(formula::conj({args[0], args[1]}, f->span));  // a U[0,0] b = a & b
      return formula::until(args[0], args[1], f->interval, f->span, f->op_span);
    case K::release:
      if (is_true(args[1]) || is_true(args[0])) return formula::constant(true, f->span);
      if (is_false(args[0])) return simplify(formula::always(args[1], f->interval, f->span, f->op_span));
      if (f->interval.hi == 0) return simplify(formula::disj({args[0], args[1]}, f->span));  // a R[0,0] b = a | b
      return formula::release(args[0], args[1], f->interval, f->span, f->op_span);
  }
  return f;
}

}  // namespace hjc
