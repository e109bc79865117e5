// unbounded: [a, inf) windows, truncated for the planner and marked to be
// solved to convergence (unbounded.hpp).
#include "compiler/plan/unbounded.hpp"

#include "grammar/messages.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <memory>

namespace hjc::planning {

namespace {

bool is_temporal(const Formula& f) {
  return f->kind == FormulaKind::until || f->kind == FormulaKind::release || f->kind == FormulaKind::eventually ||
         f->kind == FormulaKind::always;
}

/// The first node of `e` that reads t (pre-order), or null.
const ExprNode* first_time(const Expr& e) {
  if (e->op == Op::time) return &*e;
  for (const auto& a : e->args)
    if (auto* n = first_time(a)) return n;
  for (const auto& p : e->pieces)
    if (auto* n = first_time(p.value)) return n;
  return nullptr;
}

/// The first predicate of `f` that reads t, and where it does.
const ExprNode* first_time(const Formula& f) {
  if (f->kind == FormulaKind::pred) return first_time(f->pred);
  for (const auto& a : f->args)
    if (auto* n = first_time(a)) return n;
  return nullptr;
}

}  // namespace

bool has_unbounded(const Formula& f) { return first_unbounded(f) != nullptr; }

Formula first_unbounded(const Formula& f) {
  if (is_temporal(f) && f->interval.unbounded()) return f;
  for (const auto& a : f->args)
    if (auto u = first_unbounded(a)) return u;
  return nullptr;
}

double finite_horizon(const Formula& f) {
  double inner = 0;
  for (const auto& a : f->args) inner = std::max(inner, finite_horizon(a));
  if (!is_temporal(f)) return inner;
  return (f->interval.unbounded() ? f->interval.lo : f->interval.hi) + inner;
}

Formula truncate_unbounded(const Formula& f, double end) {
  if (!has_unbounded(f)) return f;
  auto n = std::make_shared<FormulaNode>(*f);
  for (auto& a : n->args) a = truncate_unbounded(a, end);
  if (is_temporal(f) && f->interval.unbounded()) {
    n->interval.hi = end;
    n->interval.far_end = true;
  }
  return n;
}

void require_time_invariant(const Model& m, const Formula& f) {
  const Formula u = first_unbounded(f);
  if (!u) return;
  const ExprNode* t = nullptr;
  for (const auto& e : m.system.rhs)
    if ((t = first_time(e))) break;
  const bool dynamics = t || m.system.time_varying || !m.system.jump_times.empty();
  if (!dynamics && !(t = first_time(f))) return;
  Diagnostic d;
  d.file = m.source ? m.source->name() : "";
  d.span = t && t->span.valid() ? t->span : dynamics ? m.system.span : u->span;
  d.message = say<msg::unbounded_needs_time_invariance>(dynamics ? "the dynamics depend" : "a predicate depends");
  d.notes.push_back({u->interval.span, say<msg::unbounded_window_here>(quote(u, m.source.get()))});
  throw DiagnosticError({std::move(d)}, m.source);
}

std::optional<NotExact> mark_converging(Plan& p, double finite, double end, const Formula& where) {
  auto refuse = [&](const PlanStage& s, std::string why) {
    NotExact n;
    n.where = where;
    n.rule = "unbounded window [a, inf): solved to convergence";
    n.why = say<msg::unbounded_stage_not_converging>(s.id + 1, s.t0, s.t1, why);
    return n;
  };
  for (PlanStage& s : p.stages) {
    if (s.t1 == end) {
      for (const Expr* e : {&s.target, &s.constraint, &s.terminal})
        if (deps(*e).time) return refuse(s, say<msg::unbounded_stage_reads_t>(to_string(*e)));
      s.converge = true;
    } else if (s.t1 > finite) {
      return refuse(s, say<msg::unbounded_stage_cut>(finite));
    }
  }
  p.unbounded_end = end;
  return std::nullopt;
}

}  // namespace hjc::planning
