// fragment: the "not exactly decomposable" reasons and their diagnostics.
#include "compiler/fragment.hpp"

#include <fmt/format.h>

namespace hjc {

SourceSpan balanced_span(const SourceSpan& span, const SourceFile* source) {
  // The parser drops the outer parentheses of a parenthesised operand, so the
  // span of `(a) | (b)` runs from inside the first to inside the last: widen
  // it to the enclosing parentheses until they balance.
  if (!source || !span.valid() || span.end > source->text().size()) return span;
  const std::string& t = source->text();
  std::size_t b = span.begin, e = span.end;
  for (int guard = 0; guard < 64; ++guard) {
    int depth = 0, lowest = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (t[i] == '(') ++depth;
      if (t[i] == ')') lowest = std::min(lowest, --depth);
    }
    if (lowest < 0) {  // a ')' closes something opened before: extend left
      std::size_t k = b;
      while (k > 0 && t[k - 1] != '(') --k;
      if (k == 0) break;
      b = k - 1;
      continue;
    }
    if (depth > 0) {  // an open '(' : extend right
      std::size_t k = e;
      while (k < t.size() && t[k] != ')') ++k;
      if (k == t.size()) break;
      e = k + 1;
      continue;
    }
    break;
  }
  SourceSpan out = span;
  out.begin = b;
  out.end = e;
  out.line = source->line_of(b);
  out.column = source->column_of(b);
  return out;
}

std::string quote(const Formula& f, const SourceFile* source) {
  SourceSpan span = balanced_span(f->span, source);
  if (source && span.valid() && span.end > span.begin && span.end <= source->text().size()) {
    std::string s = source->text().substr(span.begin, span.end - span.begin);
    // one line, single spaces
    std::string out;
    bool space = false;
    for (char c : s) {
      if (c == '\n' || c == '\t' || c == ' ' || c == '\r') {
        space = true;
        continue;
      }
      if (space && !out.empty()) out += ' ';
      space = false;
      out += c;
    }
    return out;
  }
  return to_string(f);
}

Diagnostic to_diagnostic(const NotExact& n, const SourceFile* source, bool bound_under_asked) {
  Diagnostic d;
  d.severity = Severity::error;
  d.file = source ? source->name() : std::string("<formula>");
  d.span = balanced_span(n.where->span, source);
  d.message = fmt::format("`{}` is not exactly decomposable into GRA stages: {}", quote(n.where, source), n.why);
  d.notes.push_back({{}, fmt::format("rule tried: {}", n.rule)});
  for (auto& s : n.suggestions) d.notes.push_back({{}, s});
  if (bound_under_asked && !n.boundable)
    d.notes.push_back({{}, "--bound under does not apply here: it plans a disjunction of reach tasks as the "
                           "under-approximation max(V1, V2), and what fails here is not such a disjunction"});
  return d;
}

namespace reasons {

namespace {
std::string iv(const Interval& i) { return fmt::format("[{},{}]", i.lo, i.hi); }
}  // namespace

NotExact always_of_temporal(const Formula& g) {
  NotExact n;
  n.where = g;
  n.rule = rules::always;
  const Formula& body = g->args[0];
  n.why = fmt::format(
      "G needs a state formula inside, but `{}` is temporal: it must hold again from every start time in {}, "
      "and the controller's strategy for it depends on when it started, which a value function on the original "
      "state cannot remember",
      to_string(body), iv(g->interval));
  if (body->kind == FormulaKind::eventually && is_state_formula(body->args[0])) {
    const auto& a = g->interval;
    const auto& b = body->interval;
    n.suggestions.push_back(fmt::format(
        "suggestion: `G[{},{}] {}` is a stronger formula (it implies this one) that compiles exactly", a.lo + b.lo,
        a.hi + b.lo, to_string(body->args[0])));
  } else if (body->kind == FormulaKind::always && is_state_formula(body->args[0])) {
    const auto& a = g->interval;
    const auto& b = body->interval;
    n.suggestions.push_back(fmt::format("suggestion: this is equivalent to `G[{},{}] {}`, which compiles exactly",
                                        a.lo + b.lo, a.hi + b.hi, to_string(body->args[0])));
  }
  return n;
}

NotExact until_constraint_temporal(const Formula& u) {
  NotExact n;
  n.where = u;
  n.rule = rules::until;
  n.why = fmt::format("the constraint (left of U) must be a state formula, but `{}` is temporal: a constraint tube "
                      "must be a function of (x, t)",
                      to_string(u->args[0]));
  return n;
}

NotExact release_temporal(const Formula& r) {
  NotExact n;
  n.where = r;
  n.rule = rules::release;
  n.why = "both sides of R must be state formulas (Lemma 2 negates a GRA whose tubes are functions of (x, t))";
  return n;
}

NotExact disjunction_different_constraints(const Formula& disj, const Formula& a, const Formula& b) {
  NotExact n;
  n.where = disj;
  n.rule = rules::disjunction;
  auto constraint = [](const Formula& f) -> std::string {
    if (f->kind == FormulaKind::until) return to_string(f->args[0]);
    if (f->kind == FormulaKind::always) return to_string(f->args[0]);
    return "true";
  };
  n.why = fmt::format(
      "`{}` has constraint `{}` but `{}` has constraint `{}`; the value of a disjunction is not the max of the "
      "values (V[max(J1,J2)] >= max(V[J1],V[J2]), often strictly), and one GRA stage has one constraint tube",
      to_string(a), constraint(a), to_string(b), constraint(b));
  n.suggestions.push_back(
      "suggestion: give every until the same constraint, or pass `--bound under` to plan the sound "
      "under-approximation max(V1, V2) (marked as a bound)");
  n.boundable = true;
  return n;
}

NotExact disjunction_not_reach(const Formula& disj, const Formula& member) {
  NotExact n;
  n.where = disj;
  n.rule = rules::disjunction;
  n.why = fmt::format(
      "`{}` is not an until, eventually or G[0,b] that could share a constraint with the other disjuncts, and the "
      "value of a disjunction is not the max of the values",
      to_string(member));
  n.suggestions.push_back("suggestion: pass `--bound under` to plan the sound under-approximation max(V1, V2) "
                          "(marked as a bound)");
  n.boundable = true;
  return n;
}

NotExact conjunction_of_reaches(const Formula& conj, const Formula& a, const Formula& b) {
  NotExact n;
  n.where = conj;
  n.rule = rules::reach_always_avoid;
  n.why = fmt::format(
      "a conjunction may hold G[..] S parts and at most one reach task, but `{}` and `{}` are both reach tasks: "
      "satisfying both needs memory of which target was reached (an augmented state), and min(V1, V2) is not "
      "the value (it over-approximates it)",
      to_string(a), to_string(b));
  if (a->kind == FormulaKind::eventually && b->kind == FormulaKind::eventually && is_state_formula(a->args[0]) &&
      is_state_formula(b->args[0]))
    n.suggestions.push_back(fmt::format(
        "suggestion: if an order is acceptable, a sequenced spec such as `F{} ({} & F[0,{}] {})` compiles exactly "
        "(nested target)",
        iv(a->interval), to_string(a->args[0]), b->interval.hi, to_string(b->args[0])));
  return n;
}

NotExact conjunction_member(const Formula& conj, const Formula& member) {
  NotExact n;
  n.where = conj;
  n.rule = rules::reach_always_avoid;
  n.why = fmt::format("in a conjunction with other temporal formulas only G[a,b] S (S a state formula) and one "
                      "until / eventually are exact, but `{}` is neither",
                      to_string(member));
  return n;
}

NotExact nested_time_varying(const Formula& outer, const Formula& inner, const std::string& cause) {
  NotExact n;
  n.where = outer;
  n.rule = rules::nested;
  n.why = fmt::format(
      "the target `{}` is temporal and {}: its value W(x, s) is a different array for every start time s, so the "
      "target tube needs one solve per start time",
      to_string(inner), cause);
  n.suggestions.push_back("suggestion: make the dynamics and the predicates of the inner formula time-invariant, "
                          "or move the inner formula's time dependence into the outer constraint");
  return n;
}

}  // namespace reasons

}  // namespace hjc
