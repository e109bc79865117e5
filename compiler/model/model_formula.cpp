// Formula IR of the model: builders, state formulas, negation, horizon.
#include "compiler/model/model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace hjc {

// ---------------------------------------------------------------------------
// Formulas

namespace formula {

namespace {
Formula make_f(FormulaNode n) { return std::make_shared<const FormulaNode>(std::move(n)); }
}  // namespace

Formula constant(bool v, SourceSpan span) {
  FormulaNode n;
  n.kind = FormulaKind::constant;
  n.value = v;
  n.span = span;
  return make_f(std::move(n));
}

Formula pred(Expr e, SourceSpan span) {
  FormulaNode n;
  n.kind = FormulaKind::pred;
  n.pred = std::move(e);
  n.span = span;
  return make_f(std::move(n));
}

namespace {
Formula nary(FormulaKind k, std::vector<Formula> args, SourceSpan span) {
  std::vector<Formula> flat;
  for (auto& a : args) {
    if (a->kind == k)
      flat.insert(flat.end(), a->args.begin(), a->args.end());
    else
      flat.push_back(a);
  }
  if (flat.size() == 1) return flat[0];
  FormulaNode n;
  n.kind = k;
  n.args = std::move(flat);
  n.span = span;
  return make_f(std::move(n));
}
Formula temporal(FormulaKind k, std::vector<Formula> args, Interval i, SourceSpan span, SourceSpan op) {
  FormulaNode n;
  n.kind = k;
  n.args = std::move(args);
  n.interval = i;
  n.span = span;
  n.op_span = op;
  return make_f(std::move(n));
}
}  // namespace

Formula conj(std::vector<Formula> args, SourceSpan span) { return nary(FormulaKind::and_, std::move(args), span); }
Formula disj(std::vector<Formula> args, SourceSpan span) { return nary(FormulaKind::or_, std::move(args), span); }
Formula until(Formula a, Formula b, Interval i, SourceSpan span, SourceSpan op) {
  return temporal(FormulaKind::until, {std::move(a), std::move(b)}, i, span, op);
}
Formula release(Formula a, Formula b, Interval i, SourceSpan span, SourceSpan op) {
  return temporal(FormulaKind::release, {std::move(a), std::move(b)}, i, span, op);
}
Formula eventually(Formula a, Interval i, SourceSpan span, SourceSpan op) {
  return temporal(FormulaKind::eventually, {std::move(a)}, i, span, op);
}
Formula always(Formula a, Interval i, SourceSpan span, SourceSpan op) {
  return temporal(FormulaKind::always, {std::move(a)}, i, span, op);
}

}  // namespace formula

bool is_state_formula(const Formula& f) {
  switch (f->kind) {
    case FormulaKind::constant: case FormulaKind::pred: return true;
    case FormulaKind::and_: case FormulaKind::or_:
      return std::all_of(f->args.begin(), f->args.end(), [](const Formula& a) { return is_state_formula(a); });
    default: return false;
  }
}

Expr state_expr(const Formula& f) {
  switch (f->kind) {
    case FormulaKind::constant: return f->value ? Expr::inf() : Expr::neg_inf();
    case FormulaKind::pred: return f->pred;
    case FormulaKind::and_:
    case FormulaKind::or_: {
      std::vector<Expr> xs;
      for (auto& a : f->args) xs.push_back(state_expr(a));
      return Expr::nary(f->kind == FormulaKind::and_ ? Op::min : Op::max, std::move(xs), f->span);
    }
    default: throw std::logic_error("state_expr of a temporal formula");
  }
}

Formula negate(const Formula& f) {
  using K = FormulaKind;
  const auto& a = f->args;
  switch (f->kind) {
    case K::constant: return formula::constant(!f->value, f->span);
    case K::pred: return formula::pred(-f->pred, f->span);
    case K::and_:
    case K::or_: {
      std::vector<Formula> xs;
      for (auto& s : a) xs.push_back(negate(s));
      return f->kind == K::and_ ? formula::disj(xs, f->span) : formula::conj(xs, f->span);
    }
    case K::until: return formula::release(negate(a[0]), negate(a[1]), f->interval, f->span, f->op_span);
    case K::release: return formula::until(negate(a[0]), negate(a[1]), f->interval, f->span, f->op_span);
    case K::eventually: return formula::always(negate(a[0]), f->interval, f->span, f->op_span);
    case K::always: return formula::eventually(negate(a[0]), f->interval, f->span, f->op_span);
  }
  return f;
}

double horizon(const Formula& f) {
  double h = 0;
  for (auto& a : f->args) h = std::max(h, horizon(a));
  switch (f->kind) {
    case FormulaKind::until: case FormulaKind::release: case FormulaKind::eventually: case FormulaKind::always:
      return f->interval.hi + h;
    default: return h;
  }
}

}  // namespace hjc
