// build_model: formulas -> Formula in negation normal form, with intervals checked.
#include "compiler/build/build_model_internal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace hjc::model_building {

Interval ModelBuilder::interval(const ast::Interval& i) {
  Interval r;
  r.lo = constant(i.lo);
  r.hi = i.unbounded() ? i.hi.number : constant(i.hi);
  r.span = i.span;
  if (!(r.lo >= 0 && std::isfinite(r.lo) && r.lo <= r.hi && (std::isfinite(r.hi) || i.unbounded())))
    unreachable("an interval outside 0 <= a <= b, a finite, b finite or `inf`");
  return r;
}

/// NNF: `neg` says whether the formula sits under an odd number of negations.
Formula ModelBuilder::formula(const ast::Formula& f, bool neg) {
  using K = ast::Formula::Kind;
  auto sub = [&](std::size_t i, bool n) { return formula(f.args.at(i), n); };
  switch (f.kind) {
    case K::atom: {
      Expr e = scalar(eval(f.atom), f.atom.span);
      auto d = deps(e);
      if (d.control || d.disturbance) unreachable("a predicate of an input");
      return formula::pred(neg ? Expr::unary(Op::neg, e, f.span) : e, f.span);
    }
    case K::constant: return formula::constant(f.value != neg, f.span);
    case K::not_: return sub(0, !neg);
    case K::and_:
    case K::or_: {
      std::vector<Formula> xs{sub(0, neg), sub(1, neg)};
      bool conj = (f.kind == K::and_) != neg;
      return conj ? formula::conj(xs, f.span) : formula::disj(xs, f.span);
    }
    case K::implies: {
      // a -> b = !a | b;  !(a -> b) = a & !b
      std::vector<Formula> xs{sub(0, !neg), sub(1, neg)};
      return neg ? formula::conj(xs, f.span) : formula::disj(xs, f.span);
    }
    case K::until:
    case K::release: {
      Interval i = interval(f.interval);
      bool until = (f.kind == K::until) != neg;
      return until ? formula::until(sub(0, neg), sub(1, neg), i, f.span, f.op_span)
                   : formula::release(sub(0, neg), sub(1, neg), i, f.span, f.op_span);
    }
    case K::eventually:
    case K::always: {
      Interval i = interval(f.interval);
      bool ev = (f.kind == K::eventually) != neg;
      return ev ? formula::eventually(sub(0, neg), i, f.span, f.op_span)
                : formula::always(sub(0, neg), i, f.span, f.op_span);
    }
  }
  unreachable("a formula of no known kind");
}

}  // namespace hjc::model_building
