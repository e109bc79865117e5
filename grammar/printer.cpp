// to_source(): minimal-parenthesis printing that parses back to the same AST;
// dump(): the indented tree of `hjc check --emit ast`.
#include "grammar/printer.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <functional>
#include <vector>

namespace hjc::ast {

const char* spelling(BinaryOp op) {
  switch (op) {
    case BinaryOp::add: return "+";
    case BinaryOp::sub: return "-";
    case BinaryOp::mul: return "*";
    case BinaryOp::div: return "/";
    case BinaryOp::pow: return "^";
  }
  return "?";
}

const char* spelling(CompareOp op) {
  switch (op) {
    case CompareOp::lt: return "<";
    case CompareOp::le: return "<=";
    case CompareOp::gt: return ">";
    case CompareOp::ge: return ">=";
  }
  return "?";
}

namespace {

// ---- expressions: precedence levels as in rules.hpp
enum ExprLevel { kCompare = 1, kAdd = 2, kMul = 3, kUnary = 4, kPow = 5, kPrimary = 6 };

int level(const Expr& e) {
  switch (e.kind) {
    case Expr::Kind::compare: return kCompare;
    case Expr::Kind::binary:
      switch (e.binary_op) {
        case BinaryOp::add:
        case BinaryOp::sub: return kAdd;
        case BinaryOp::mul:
        case BinaryOp::div: return kMul;
        case BinaryOp::pow: return kPow;
      }
      return kPow;
    case Expr::Kind::unary: return kUnary;
    case Expr::Kind::number: return e.number < 0 ? kUnary : kPrimary;
    default: return kPrimary;
  }
}

std::string number_text(double v) { return fmt::format("{}", v); }

std::string print(const Expr& e);

std::string wrap(const Expr& e, bool parens) { return parens ? "(" + print(e) + ")" : print(e); }

/// An exponent: a chain of signs and '^' whose bases are primaries.
std::string exponent(const Expr& e) {
  if (e.kind == Expr::Kind::unary) return "-" + exponent(e.args[0]);
  if (e.kind == Expr::Kind::binary && e.binary_op == BinaryOp::pow) return print(e);
  return wrap(e, level(e) < kPrimary);
}

std::string join(const std::vector<Expr>& xs) {
  std::string out;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (i) out += ", ";
    out += print(xs[i]);
  }
  return out;
}

std::string print(const Expr& e) {
  switch (e.kind) {
    case Expr::Kind::number: return number_text(e.number);
    case Expr::Kind::name: return e.name;
    case Expr::Kind::index: return e.name + "[" + print(e.args.at(0)) + "]";
    case Expr::Kind::call: {
      std::string out = e.name + "(";
      for (std::size_t i = 0; i < e.args.size(); ++i) {
        if (i) out += ", ";
        if (i < e.arg_names.size() && !e.arg_names[i].empty()) out += e.arg_names[i] + " = ";
        out += print(e.args[i]);
      }
      return out + ")";
    }
    case Expr::Kind::unary: {
      const Expr& x = e.args.at(0);
      // "- -x" keeps two signs apart; "-(a * b)" needs its parentheses.
      if (x.kind == Expr::Kind::unary || (x.kind == Expr::Kind::number && x.number < 0)) return "-" + print(x);
      return "-" + wrap(x, level(x) < kPow);
    }
    case Expr::Kind::binary: {
      const Expr& a = e.args.at(0);
      const Expr& b = e.args.at(1);
      if (e.binary_op == BinaryOp::pow) return wrap(a, level(a) < kPrimary) + "^" + exponent(b);
      int l = level(e);
      return wrap(a, level(a) < l) + " " + spelling(e.binary_op) + " " + wrap(b, level(b) <= l);
    }
    case Expr::Kind::compare: {
      const Expr& a = e.args.at(0);
      const Expr& b = e.args.at(1);
      return wrap(a, level(a) < kAdd) + " " + spelling(e.compare_op) + " " + wrap(b, level(b) < kAdd);
    }
    case Expr::Kind::vector: return "[" + join(e.args) + "]";
    case Expr::Kind::piecewise: {
      std::string out = "piecewise { ";
      for (std::size_t i = 0; i < e.pieces.size(); ++i) {
        const Piece& p = e.pieces[i];
        if (i) out += "; ";
        out += wrap(p.value, level(p.value) < kAdd) + " on " + (p.lo_closed ? "[" : "(") +
               wrap(p.lo, level(p.lo) < kAdd) + ", " + wrap(p.hi, level(p.hi) < kAdd) + (p.hi_closed ? "]" : ")");
      }
      return out + " }";
    }
  }
  return "?";
}

// ---- formulas
enum FormulaLevel { kImplies = 1, kOr = 2, kAnd = 3, kUntil = 4, kPrefix = 5, kAtom = 6 };

int level(const Formula& f) {
  switch (f.kind) {
    case Formula::Kind::implies: return kImplies;
    case Formula::Kind::or_: return kOr;
    case Formula::Kind::and_: return kAnd;
    case Formula::Kind::until:
    case Formula::Kind::release: return kUntil;
    case Formula::Kind::not_:
    case Formula::Kind::eventually:
    case Formula::Kind::always: return kPrefix;
    default: return kAtom;
  }
}

std::string interval_text(const Interval& iv) {
  if (iv.unbounded())
    return fmt::format("[{}, inf)", wrap(iv.lo, level(iv.lo) < kAdd));
  return fmt::format("[{}, {}]", wrap(iv.lo, level(iv.lo) < kAdd), wrap(iv.hi, level(iv.hi) < kAdd));
}

std::string print(const Formula& f);

std::string wrap(const Formula& f, bool parens) { return parens ? "(" + print(f) + ")" : print(f); }

std::string print(const Formula& f) {
  switch (f.kind) {
    case Formula::Kind::atom: return print(f.atom);
    case Formula::Kind::constant: return f.value ? "true" : "false";
    case Formula::Kind::not_: return "!" + wrap(f.args.at(0), level(f.args.at(0)) < kPrefix);
    case Formula::Kind::eventually:
      return "F" + interval_text(f.interval) + " " + wrap(f.args.at(0), level(f.args.at(0)) < kPrefix);
    case Formula::Kind::always:
      return "G" + interval_text(f.interval) + " " + wrap(f.args.at(0), level(f.args.at(0)) < kPrefix);
    case Formula::Kind::until:
    case Formula::Kind::release: {
      const char* op = f.kind == Formula::Kind::until ? "U" : "R";
      const Formula& a = f.args.at(0);
      const Formula& b = f.args.at(1);
      return wrap(a, level(a) <= kUntil) + " " + op + interval_text(f.interval) + " " + wrap(b, level(b) < kUntil);
    }
    case Formula::Kind::and_:
    case Formula::Kind::or_: {
      int l = level(f);
      const char* op = f.kind == Formula::Kind::and_ ? "&" : "|";
      const Formula& a = f.args.at(0);
      const Formula& b = f.args.at(1);
      return wrap(a, level(a) < l) + " " + op + " " + wrap(b, level(b) <= l);
    }
    case Formula::Kind::implies: {
      const Formula& a = f.args.at(0);
      const Formula& b = f.args.at(1);
      return wrap(a, level(a) <= kImplies) + " -> " + print(b);
    }
  }
  return "?";
}

std::string set_text(const InputSet& s) {
  switch (s.kind) {
    case InputSet::Kind::box: return "box(" + print(s.lo) + ", " + print(s.hi) + ")";
    case InputSet::Kind::ball: return "ball(" + print(s.center) + ", " + print(s.radius) + ")";
    case InputSet::Kind::interval: return "[" + print(s.lo) + ", " + print(s.hi) + "]";
  }
  return "?";
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

/// A setting's value as it can be written again: names and numbers as they
/// are, anything else (the text of a string, which the AST keeps unquoted)
/// quoted.
std::string setting_value(const std::string& v) {
  const bool name = !v.empty() && (std::isalpha(static_cast<unsigned char>(v[0])) || v[0] == '_') &&
                    std::all_of(v.begin(), v.end(), [](char c) {
                      return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                    });
  char* end = nullptr;
  const bool number = !v.empty() && (std::strtod(v.c_str(), &end), end != nullptr && *end == '\0') &&
                      (std::isdigit(static_cast<unsigned char>(v[0])) || v[0] == '-' || v[0] == '.');
  return name || number ? v : quoted(v);
}
}  // namespace

std::string to_source(const Expr& e) { return print(e); }
std::string to_source(const Formula& f) { return print(f); }

std::string to_source(const SpecFile& file) {
  std::string out;
  if (file.system) {
    const System& s = *file.system;
    out += "system " + s.name + " {\n";
    for (const Param& p : s.params) {
      out += "  param " + p.name;
      if (!p.params.empty()) {
        out += "(";
        for (std::size_t i = 0; i < p.params.size(); ++i) out += (i ? ", " : "") + p.params[i];
        out += ")";
      }
      out += " = " + print(p.value) + "\n";
    }
    if (!s.states.empty()) {
      out += "  state {\n";
      for (const StateAxis& a : s.states) {
        out += fmt::format("    {} in [{}, {}] nodes {}{}\n", a.name, wrap(a.lo, level(a.lo) < kAdd),
                           wrap(a.hi, level(a.hi) < kAdd), a.nodes, a.periodic ? " periodic" : "");
      }
      out += "  }\n";
    }
    for (const Input& in : s.inputs) {
      out += fmt::format("  {} {}{} in {}\n", in.role == InputRole::control ? "control" : "disturbance", in.name,
                         in.size ? fmt::format("[{}]", *in.size) : std::string(), set_text(in.set));
    }
    if (!s.dynamics.empty()) {
      out += "  dynamics {\n";
      for (const Equation& eq : s.dynamics) out += "    " + eq.state + "' = " + print(eq.rhs) + "\n";
      out += "  }\n";
    }
    out += "}\n";
  }
  // Definitions and specs in source order (a definition may use earlier ones).
  struct Item {
    std::size_t at;
    std::string text;
  };
  std::vector<Item> items;
  for (const Definition& d : file.lets) items.push_back({d.span.begin, "let " + d.name + " = " + print(d.value)});
  for (const Definition& d : file.preds) items.push_back({d.span.begin, "pred " + d.name + " = " + print(d.value)});
  for (const Spec& s : file.specs) items.push_back({s.span.begin, "spec " + s.name + " = " + print(s.formula)});
  for (const Solve& s : file.solves) {
    std::string text = "solve " + (s.spec.empty() ? std::string() : s.spec + " ") + "{\n";
    if (!s.scheme.empty()) {
      text += "  scheme " + s.scheme + (s.integrator.empty() ? "" : " " + s.integrator) + "\n";
    }
    if (s.cfl) text += "  cfl " + number_text(*s.cfl) + "\n";
    for (const Output& o : s.outputs) {
      text += "  output " + quoted(o.path);
      if (!o.times.empty()) text += " at " + join(o.times);
      if (o.every) text += " every " + print(*o.every);
      text += "\n";
    }
    for (const Setting& st : s.settings) text += "  " + st.key + " " + setting_value(st.value) + "\n";
    items.push_back({s.span.begin, text + "}"});
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.at < b.at; });
  for (const Item& item : items) out += item.text + "\n";
  return out;
}

// ---- dump
namespace {

class Dumper {
 public:
  explicit Dumper(const DumpOptions& o) : options_(o) {}
  std::string out;

  void line(int depth, const std::string& text, const SourceSpan& span) {
    out.append(static_cast<std::size_t>(depth) * 2, ' ');
    out += text;
    if (options_.spans && span.valid()) out += fmt::format(" @{}:{}", span.line, span.column);
    out += '\n';
  }

  void expr(const Expr& e, int d, const std::string& label = "") {
    std::string head = label.empty() ? "" : label + ": ";
    switch (e.kind) {
      case Expr::Kind::number: line(d, head + "Number " + number_text(e.number), e.span); return;
      case Expr::Kind::name: line(d, head + "Name " + e.name, e.span); return;
      case Expr::Kind::index: line(d, head + "Index " + e.name, e.span); break;
      case Expr::Kind::call: line(d, head + "Call " + e.name, e.span); break;
      case Expr::Kind::unary: line(d, head + "Neg", e.span); break;
      case Expr::Kind::binary: line(d, head + "Binary " + spelling(e.binary_op), e.span); break;
      case Expr::Kind::compare: line(d, head + "Compare " + spelling(e.compare_op), e.span); break;
      case Expr::Kind::vector: line(d, head + "Vector", e.span); break;
      case Expr::Kind::piecewise:
        line(d, head + "Piecewise", e.span);
        for (const Piece& p : e.pieces) {
          line(d + 1, fmt::format("Piece {}{}", p.lo_closed ? "[" : "(", p.hi_closed ? "]" : ")"), p.span);
          expr(p.value, d + 2, "value");
          expr(p.lo, d + 2, "lo");
          expr(p.hi, d + 2, "hi");
        }
        return;
    }
    for (std::size_t i = 0; i < e.args.size(); ++i) {
      std::string name = i < e.arg_names.size() ? e.arg_names[i] : std::string();
      expr(e.args[i], d + 1, name);
    }
  }

  void formula(const Formula& f, int d) {
    auto with_interval = [&](const char* name) {
      line(d, name, f.span);
      expr(f.interval.lo, d + 1, "from");
      expr(f.interval.hi, d + 1, "to");
    };
    switch (f.kind) {
      case Formula::Kind::atom:
        line(d, "Atom", f.span);
        expr(f.atom, d + 1);
        return;
      case Formula::Kind::constant: line(d, f.value ? "True" : "False", f.span); return;
      case Formula::Kind::not_: line(d, "Not", f.span); break;
      case Formula::Kind::and_: line(d, "And", f.span); break;
      case Formula::Kind::or_: line(d, "Or", f.span); break;
      case Formula::Kind::implies: line(d, "Implies", f.span); break;
      case Formula::Kind::until: with_interval("Until"); break;
      case Formula::Kind::release: with_interval("Release"); break;
      case Formula::Kind::eventually: with_interval("Eventually"); break;
      case Formula::Kind::always: with_interval("Always"); break;
    }
    for (const Formula& a : f.args) formula(a, d + 1);
  }

  void set(const InputSet& s, int d) {
    switch (s.kind) {
      case InputSet::Kind::box:
        line(d, "Box", s.span);
        expr(s.lo, d + 1, "lo");
        expr(s.hi, d + 1, "hi");
        return;
      case InputSet::Kind::ball:
        line(d, "Ball", s.span);
        expr(s.center, d + 1, "center");
        expr(s.radius, d + 1, "radius");
        return;
      case InputSet::Kind::interval:
        line(d, "Interval", s.span);
        expr(s.lo, d + 1, "lo");
        expr(s.hi, d + 1, "hi");
        return;
    }
  }

  void file(const SpecFile& f) {
    line(0, "SpecFile " + (f.source ? f.source->name() : std::string()), {});
    if (f.system) {
      const System& s = *f.system;
      line(1, "System " + s.name, s.span);
      for (const StateAxis& a : s.states) {
        line(2, fmt::format("State {} nodes {}{}", a.name, a.nodes, a.periodic ? " periodic" : ""), a.span);
        expr(a.lo, 3, "lo");
        expr(a.hi, 3, "hi");
      }
      for (const Param& p : s.params) {
        std::string args;
        for (std::size_t i = 0; i < p.params.size(); ++i) args += (i ? ", " : "") + p.params[i];
        line(2, "Param " + p.name + (p.params.empty() ? "" : "(" + args + ")"), p.span);
        expr(p.value, 3);
      }
      for (const Input& in : s.inputs) {
        line(2,
             fmt::format("{} {}{}", in.role == InputRole::control ? "Control" : "Disturbance", in.name,
                         in.size ? fmt::format("[{}]", *in.size) : std::string()),
             in.span);
        set(in.set, 3);
      }
      for (const Equation& eq : s.dynamics) {
        line(2, "Dynamics " + eq.state, eq.span);
        expr(eq.rhs, 3);
      }
    }
    for (const Definition& dfn : f.lets) {
      line(1, "Let " + dfn.name, dfn.span);
      expr(dfn.value, 2);
    }
    for (const Definition& dfn : f.preds) {
      line(1, "Pred " + dfn.name, dfn.span);
      expr(dfn.value, 2);
    }
    for (const Spec& s : f.specs) {
      line(1, "Spec " + s.name, s.span);
      formula(s.formula, 2);
    }
    for (const Solve& s : f.solves) {
      line(1, "Solve " + (s.spec.empty() ? std::string("*") : s.spec), s.span);
      if (!s.scheme.empty()) line(2, "Scheme " + s.scheme, s.scheme_span);
      if (!s.integrator.empty()) line(2, "Integrator " + s.integrator, s.integrator_span);
      if (s.cfl) line(2, "Cfl " + number_text(*s.cfl), s.cfl_span);
      for (const Output& o : s.outputs) {
        line(2, "Output " + quoted(o.path), o.span);
        for (const Expr& t : o.times) expr(t, 3, "at");
        if (o.every) expr(*o.every, 3, "every");
      }
      for (const Setting& st : s.settings) line(2, "Setting " + st.key + " " + st.value, st.span);
    }
  }

 private:
  DumpOptions options_;
};

}  // namespace

std::string dump(const Expr& e, const DumpOptions& options) {
  Dumper d(options);
  d.expr(e, 0);
  return d.out;
}

std::string dump(const Formula& f, const DumpOptions& options) {
  Dumper d(options);
  d.formula(f, 0);
  return d.out;
}

std::string dump(const SpecFile& file, const DumpOptions& options) {
  Dumper d(options);
  d.file(file);
  return d.out;
}

}  // namespace hjc::ast
