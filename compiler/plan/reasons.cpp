// reasons: the "not exactly decomposable" reasons and their diagnostics.
#include "compiler/plan/reasons.hpp"
#include "grammar/messages.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace hjc {

namespace {
/// Which ')' of `t` close a parenthesis, not an unbounded interval's
/// `[a, inf)` (brackets matched over the whole text; comments and strings
/// skipped).
std::vector<bool> paren_closes(const std::string& t) {
  std::vector<bool> closes(t.size(), false);
  std::vector<char> open;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '#') {
      while (i < t.size() && t[i] != '\n') ++i;
    } else if (c == '"') {
      while (++i < t.size() && t[i] != '"' && t[i] != '\n') {}
    } else if (c == '(' || c == '[') {
      open.push_back(c);
    } else if (c == ']' && !open.empty() && open.back() == '[') {
      open.pop_back();
    } else if (c == ')' && !open.empty()) {
      closes[i] = open.back() == '(';
      open.pop_back();
    } else if (c == ')') {
      closes[i] = true;
    }
  }
  return closes;
}
}  // namespace

SourceSpan balanced_span(const SourceSpan& span, const SourceFile* source) {
  // The parser drops the outer parentheses of a parenthesised operand, so the
  // span of `(a) | (b)` runs from inside the first to inside the last: widen
  // it to the enclosing parentheses until they balance. The ')' of `[a, inf)`
  // closes no parenthesis.
  if (!source || !span.valid() || span.end > source->text().size()) return span;
  const std::string& t = source->text();
  const std::vector<bool> closes = paren_closes(t);
  const auto is_close = [&](std::size_t i) { return t[i] == ')' && closes[i]; };
  std::size_t b = span.begin, e = span.end;
  for (int guard = 0; guard < 64; ++guard) {
    int depth = 0, lowest = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (t[i] == '(') ++depth;
      if (is_close(i)) lowest = std::min(lowest, --depth);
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
      while (k < t.size() && !is_close(k)) ++k;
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
  d.message = say<msg::not_exactly_decomposable_into>(quote(n.where, source), n.why);
  d.notes.push_back({{}, say<msg::rule_tried>(n.rule)});
  for (auto& s : n.suggestions) d.notes.push_back({{}, s});
  if (bound_under_asked && !n.boundable)
    d.notes.push_back({{}, say<msg::bound_under_not_a_disjunction>()});
  return d;
}

namespace reasons {

namespace {
std::string iv(const Interval& i) {
  return i.unbounded() || i.far_end ? fmt::format("[{},inf)", i.lo) : fmt::format("[{},{}]", i.lo, i.hi);
}

/// A reason about `where` from the rule tried (why and suggestions follow).
NotExact reason(const Formula& where, const char* rule) {
  NotExact n;
  n.where = where;
  n.rule = rule;
  return n;
}
}  // namespace

NotExact always_of_temporal(const Formula& g) {
  NotExact n = reason(g, rules::always);
  const Formula& body = g->args[0];
  n.why = say<msg::always_of_temporal>(to_string(body), iv(g->interval));
  if (body->kind == FormulaKind::eventually && is_state_formula(body->args[0])) {
    const auto& a = g->interval;
    const auto& b = body->interval;
    n.suggestions.push_back(say<msg::suggestion_g_stronger_formula>(a.lo + b.lo,
        a.hi + b.lo, to_string(body->args[0])));
  } else if (body->kind == FormulaKind::always && is_state_formula(body->args[0])) {
    const auto& a = g->interval;
    const auto& b = body->interval;
    n.suggestions.push_back(say<msg::suggestion_equivalent_g_which>(a.lo + b.lo, a.hi + b.hi, to_string(body->args[0])));
  }
  return n;
}

NotExact until_constraint_temporal(const Formula& u) {
  NotExact n = reason(u, rules::until);
  n.why = say<msg::until_constraint_temporal>(to_string(u->args[0]));
  return n;
}

NotExact release_temporal(const Formula& r) {
  NotExact n = reason(r, rules::release);
  n.why = say<msg::release_temporal>();
  return n;
}

NotExact disjunction_different_constraints(const Formula& disj, const Formula& a, const Formula& b) {
  NotExact n = reason(disj, rules::disjunction);
  auto constraint = [](const Formula& f) -> std::string {
    if (f->kind == FormulaKind::until) return to_string(f->args[0]);
    if (f->kind == FormulaKind::always) return to_string(f->args[0]);
    return "true";
  };
  n.why = say<msg::disjuncts_differ_in_constraint>(to_string(a), constraint(a), to_string(b), constraint(b));
  n.suggestions.push_back(say<msg::suggestion_give_every_until>());
  n.boundable = true;
  return n;
}

NotExact disjunction_not_reach(const Formula& disj, const Formula& member) {
  NotExact n = reason(disj, rules::disjunction);
  n.why = say<msg::disjunct_not_reach>(to_string(member));
  n.suggestions.push_back(say<msg::suggestion_pass_bound_under>());
  n.boundable = true;
  return n;
}

NotExact conjunction_of_reaches(const Formula& conj, const std::vector<Formula>& tasks, std::size_t limit) {
  NotExact n = reason(conj, rules::memory);
  const std::size_t k = tasks.size();
  const double states = std::ldexp(1.0, static_cast<int>(std::min<std::size_t>(k, 1000)));
  n.why = say<msg::conjunction_of_reaches>(k, k, states, limit, std::ldexp(1.0, static_cast<int>(limit)));
  n.suggestions.push_back(say<msg::suggestion_raise_memory_limit>(k));
  const Formula& a = tasks[0];
  const Formula& b = tasks[1];
  if (a->kind == FormulaKind::eventually && b->kind == FormulaKind::eventually && is_state_formula(a->args[0]) &&
      is_state_formula(b->args[0]))
    n.suggestions.push_back(say<msg::suggestion_if_order_acceptable>(iv(a->interval), to_string(a->args[0]),
                                                                     b->interval.hi, to_string(b->args[0])));
  return n;
}

NotExact memory_temporal_target(const Formula& conj, const Formula& task, const Formula& target) {
  NotExact n = reason(conj, rules::memory);
  n.why = say<msg::memory_temporal_target>(to_string(target), to_string(task));
  n.suggestions.push_back(say<msg::suggestion_memory_flat_tasks>());
  return n;
}

NotExact memory_dnf_shared(const Formula& disj, const Formula& member) {
  NotExact n = reason(disj, rules::memory);
  n.why = say<msg::memory_dnf_shared>(to_string(member));
  n.boundable = true;
  return n;
}

NotExact conjunction_member(const Formula& conj, const Formula& member) {
  NotExact n = reason(conj, rules::reach_always_avoid);
  n.why = say<msg::conjunction_member>(to_string(member));
  return n;
}

NotExact nested_time_varying(const Formula& outer, const Formula& inner, const std::string& cause) {
  NotExact n = reason(outer, rules::nested);
  n.why = say<msg::nested_time_varying>(to_string(inner), cause);
  n.suggestions.push_back(say<msg::suggestion_make_dynamics_predicates>());
  return n;
}

NotExact recurrence(const Formula& where, std::string why) {
  NotExact n = reason(where, rules::recurrence);
  n.why = std::move(why);
  return n;
}

}  // namespace reasons

}  // namespace hjc
