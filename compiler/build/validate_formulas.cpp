// validate(): 'let' and 'pred' definitions and specs (formulas, intervals, the
// horizon that piecewise functions must cover).
#include "compiler/build/validate_internal.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace hjc::validation {

void Validator::let(const ast::Definition& d) {
  Context c{"in a 'let'", false, true, true, false, true};
  c.before = d.span.begin;
  Type t = check(d.value, c);
  (void)t;
}

void Validator::pred(const ast::Definition& d) {
  Context c{"in a predicate", false, true, true, false, true, true};
  c.before = d.span.begin;
  predicate_body(d.value, c);
}

std::optional<double> Validator::spec_horizon() const {
  std::optional<double> h;
  std::function<void(const Formula&, double)> walk = [&](const Formula& f, double offset) {
    double here = offset;
    if (f.kind == Formula::Kind::until || f.kind == Formula::Kind::release || f.kind == Formula::Kind::eventually ||
        f.kind == Formula::Kind::always) {
      auto b = constant(f.interval.hi);
      if (!b || !std::isfinite(*b)) return;
      here = offset + *b;
      h = std::max(h.value_or(0.0), here);
    }
    for (const auto& a : f.args) walk(a, here);
  };
  for (const auto& s : file_.specs) walk(s.formula, 0.0);
  return h;
}

void Validator::interval(const ast::Interval& iv) {
  Context c = constant_context("as an interval bound");
  auto a = require_constant(iv.lo, c);
  auto b = iv.unbounded() ? std::optional<double>(iv.hi.number) : require_constant(iv.hi, c);
  if (!a || !b) return;
  if (*a < 0) error(iv.lo.span, say<msg::interval_start_negative>(*a));
  else if (*a > *b) error(iv.span, say<msg::empty_interval_needs_b>(*a, *b));
}

void Validator::formula(const Formula& f, const Context& c) {
  switch (f.kind) {
    case Formula::Kind::atom: predicate_body(f.atom, c); return;
    case Formula::Kind::constant: return;
    case Formula::Kind::until:
    case Formula::Kind::release:
    case Formula::Kind::eventually:
    case Formula::Kind::always: interval(f.interval); break;
    default: break;
  }
  for (const auto& a : f.args) formula(a, c);
}

void Validator::spec(const ast::Spec& s) {
  Context c{"in a spec", false, true, true, false, true, true};
  formula(s.formula, c);
}

}  // namespace hjc::validation
