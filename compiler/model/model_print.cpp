// Printers of the model IR: to_string / structural_key of expressions and
// formulas, and to_string of the system and the model.
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// in fprint(), a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"
#include "compiler/model/model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace hjc {

// ---------------------------------------------------------------------------
// Printing

namespace {

std::string num(double v) {
  if (v == kInfinity) return "+inf";
  if (v == -kInfinity) return "-inf";
  return fmt::format("{}", v);
}

int prec(const Expr& e) {
  switch (e->op) {
    case Op::add: case Op::sub: return 1;
    case Op::mul: case Op::div: return 2;
    case Op::neg: return 3;
    case Op::pow: return 4;
    case Op::constant: return e->value < 0 ? 3 : 5;
    default: return 5;
  }
}

const char* fn_name(Op op) {
  switch (op) {
    case Op::abs: return "abs";
    case Op::sqrt: return "sqrt";
    case Op::exp: return "exp";
    case Op::log: return "log";
    case Op::sin: return "sin";
    case Op::cos: return "cos";
    case Op::tan: return "tan";
    case Op::atan2: return "atan2";
    case Op::min: return "min";
    case Op::max: return "max";
    case Op::norm: return "norm";
    default: return "?";
  }
}

std::string print(const Expr& e, bool expand);

std::string wrap(const Expr& e, int min_prec, bool expand) {
  auto s = print(e, expand);
  return prec(e) < min_prec ? "(" + s + ")" : s;
}

std::string print(const Expr& e, bool expand) {
  const auto& a = e->args;
  switch (e->op) {
    case Op::constant: return num(e->value);
    case Op::state: case Op::control: case Op::disturbance: return e->name;
    case Op::time: return "t";
    case Op::stage_value:
      return e->at ? fmt::format("V{}(x, {})", e->index + 1, num(*e->at)) : fmt::format("V{}(x, t)", e->index + 1);
    case Op::named: return expand ? print(a[0], expand) : e->name;
    case Op::neg: return "-" + wrap(a[0], 4, expand);
    case Op::add:
      if (a[1].is_constant() && *a[1].constant() < 0) return print(a[0], expand) + " - " + num(-*a[1].constant());
      return print(a[0], expand) + " + " + wrap(a[1], 2, expand);
    case Op::sub:
      if (a[1].is_constant() && *a[1].constant() < 0) return print(a[0], expand) + " + " + num(-*a[1].constant());
      return print(a[0], expand) + " - " + wrap(a[1], 2, expand);
    case Op::mul: return wrap(a[0], 2, expand) + " * " + wrap(a[1], 3, expand);
    case Op::div: return wrap(a[0], 2, expand) + " / " + wrap(a[1], 3, expand);
    case Op::pow: return wrap(a[0], 5, expand) + "^" + wrap(a[1], 5, expand);
    case Op::piecewise: {
      std::string s = "piecewise(" + print(a[0], expand) + ") { ";
      for (std::size_t i = 0; i < e->pieces.size(); ++i) {
        auto& p = e->pieces[i];
        s += fmt::format("{}{} on {}{}, {}{}", i ? "; " : "", print(p.value, expand), p.lo_closed ? "[" : "(",
                         num(p.lo), num(p.hi), p.hi_closed ? "]" : ")");
      }
      return s + " }";
    }
    case Op::polygon_sdf: {
      std::string s = "sdf(polygon([";
      for (std::size_t i = 0; i < e->vertices.size(); ++i)
        s += fmt::format("{}[{}]", i ? ", " : "", fmt::join(e->vertices[i], ", "));
      return s + "]))";
    }
    default: {
      std::string s = std::string(fn_name(e->op)) + "(";
      for (std::size_t i = 0; i < a.size(); ++i) s += (i ? ", " : "") + print(a[i], expand);
      return s + ")";
    }
  }
}

}  // namespace

std::string to_string(const Expr& e) { return print(e, false); }
std::string structural_key(const Expr& e) { return print(e, true); }
namespace {

int fprec(const Formula& f) {
  switch (f->kind) {
    case FormulaKind::or_: return 1;
    case FormulaKind::and_: return 2;
    case FormulaKind::until: case FormulaKind::release: return 3;
    case FormulaKind::eventually: case FormulaKind::always: return 4;
    default: return 5;
  }
}

std::string fprint(const Formula& f, bool expand);
std::string fwrap(const Formula& f, int p, bool expand) {
  auto s = fprint(f, expand);
  return fprec(f) < p ? "(" + s + ")" : s;
}

std::string interval(const Interval& i) {
  return i.unbounded() || i.far_end ? fmt::format("[{},inf)", num(i.lo)) : fmt::format("[{},{}]", num(i.lo), num(i.hi));
}

std::string fprint(const Formula& f, bool expand) {
  const auto& a = f->args;
  switch (f->kind) {
    case FormulaKind::constant: return f->value ? "true" : "false";
    case FormulaKind::pred: {
      const Expr& e = f->pred;
      if (!expand && e->op == Op::named) return e->name;
      if (!expand && e->op == Op::neg && e->args[0]->op == Op::named) return "!" + e->args[0]->name;
      return "(" + print(e, expand) + " > 0)";
    }
    case FormulaKind::and_:
    case FormulaKind::or_: {
      std::string s;
      const char* sep = f->kind == FormulaKind::and_ ? " & " : " | ";
      for (std::size_t i = 0; i < a.size(); ++i) s += (i ? sep : "") + fwrap(a[i], fprec(f) + 1, expand);
      return s;
    }
    case FormulaKind::until:
    case FormulaKind::release:
      return fwrap(a[0], 4, expand) + (f->kind == FormulaKind::until ? " U" : " R") + interval(f->interval) + " " +
             fwrap(a[1], 4, expand);
    case FormulaKind::eventually: return "F" + interval(f->interval) + " " + fwrap(a[0], 4, expand);
    case FormulaKind::always: return "G" + interval(f->interval) + " " + fwrap(a[0], 4, expand);
  }
  return "?";
}

}  // namespace

std::string to_string(const Formula& f) { return fprint(f, false); }
std::string structural_key(const Formula& f) { return fprint(f, true); }

// ---------------------------------------------------------------------------
// System and model

std::string to_string(const System& s) {
  std::string out = fmt::format("system {}\n", s.name);
  for (auto& a : s.states)
    out += fmt::format("  state {} in [{}, {}] nodes {}{}\n", a.name, num(a.lo), num(a.hi), a.nodes,
                       a.periodic ? " periodic" : "");
  auto sets = [&](const char* role, const std::vector<InputIR>& ins) {
    for (auto& i : ins) {
      std::string set = i.set == InputIR::SetKind::box
                            ? fmt::format("box([{}], [{}])", fmt::join(i.lo, ", "), fmt::join(i.hi, ", "))
                            : fmt::format("ball([{}], {})", fmt::join(i.center, ", "), num(i.radius));
      out += fmt::format("  {} {} = components [{}, {}) in {}\n", role, i.name, i.offset, i.offset + i.size, set);
    }
  };
  sets("control", s.controls);
  sets("disturbance", s.disturbances);
  for (std::size_t i = 0; i < s.dims(); ++i) {
    out += fmt::format("  {}' = {}\n", s.states[i].name, to_string(s.rhs[i]));
    out += fmt::format("    f0 = {}\n", to_string(s.f0[i]));
    for (std::size_t j = 0; j < s.nu; ++j)
      if (!s.g(i, j).is_constant(0)) out += fmt::format("    G[{}] = {}\n", j, to_string(s.g(i, j)));
    for (std::size_t k = 0; k < s.nd; ++k)
      if (!s.dcoef(i, k).is_constant(0)) out += fmt::format("    D[{}] = {}\n", k, to_string(s.dcoef(i, k)));
  }
  if (!s.jump_times.empty()) out += fmt::format("  jumps in t at {}\n", fmt::join(s.jump_times, ", "));
  out += fmt::format("  {}\n", s.time_varying ? "time-varying" : "time-invariant");
  return out;
}

std::string to_string(const Model& m) {
  std::string out = to_string(m.system);
  for (auto& p : m.preds) out += fmt::format("pred {} = {}\n", p.name, to_string(p.body));
  for (auto& s : m.specs) out += fmt::format("spec {} = {}\n", s.name, to_string(s.formula));
  return out;
}

}  // namespace hjc
