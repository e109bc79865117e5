// Expression IR of the model: builders (with constant folding), pointwise
// evaluation (the same arithmetic as the folding), Model::find_spec.
// Analyses: model_analysis.cpp; formulas: model_formula.cpp; printers:
// model_print.cpp.
#include "compiler/model/model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace hjc {

namespace {

ExprRef make(ExprNode n) { return std::make_shared<const ExprNode>(std::move(n)); }

}  // namespace

// ---------------------------------------------------------------------------
// Builders

Expr::Expr() : node_(make(ExprNode{})) {}

Expr Expr::number(double v, SourceSpan span) {
  ExprNode n;
  n.op = Op::constant;
  n.value = v;
  n.span = span;
  return Expr(make(std::move(n)));
}

namespace {

/// A state, control or disturbance: component `index`, printed as `name`.
Expr indexed_leaf(Op op, std::size_t index, std::string name, SourceSpan span) {
  ExprNode n;
  n.op = op;
  n.index = index;
  n.name = std::move(name);
  n.span = span;
  return Expr(make(std::move(n)));
}

}  // namespace

Expr Expr::state(std::size_t index, std::string name, SourceSpan span) {
  return indexed_leaf(Op::state, index, std::move(name), span);
}

Expr Expr::time(SourceSpan span) {
  ExprNode n;
  n.op = Op::time;
  n.name = "t";
  n.span = span;
  return Expr(make(std::move(n)));
}

Expr Expr::control(std::size_t index, std::string name, SourceSpan span) {
  return indexed_leaf(Op::control, index, std::move(name), span);
}

Expr Expr::disturbance(std::size_t index, std::string name, SourceSpan span) {
  return indexed_leaf(Op::disturbance, index, std::move(name), span);
}

Expr Expr::stage_value(std::size_t stage, std::optional<double> at) {
  ExprNode n;
  n.op = Op::stage_value;
  n.index = stage;
  n.at = at;
  return Expr(make(std::move(n)));
}

Expr Expr::named(std::string name, Expr body, SourceSpan span) {
  if (body.is_constant()) return body;  // fold constant predicates
  ExprNode n;
  n.op = Op::named;
  n.name = std::move(name);
  n.args = {std::move(body)};
  n.span = span;
  return Expr(make(std::move(n)));
}

namespace {

double apply_unary(Op op, double a) {
  switch (op) {
    case Op::neg: return -a;
    case Op::abs: return std::fabs(a);
    case Op::sqrt: return std::sqrt(a);
    case Op::exp: return std::exp(a);
    case Op::log: return std::log(a);
    case Op::sin: return std::sin(a);
    case Op::cos: return std::cos(a);
    case Op::tan: return std::tan(a);
    default: throw std::logic_error("apply_unary: not a unary op");
  }
}

double apply_binary(Op op, double a, double b) {
  switch (op) {
    case Op::add: return a + b;
    case Op::sub: return a - b;
    case Op::mul: return a * b;
    case Op::div: return a / b;
    case Op::pow: return std::pow(a, b);
    case Op::atan2: return std::atan2(a, b);
    default: throw std::logic_error("apply_binary: not a binary op");
  }
}

}  // namespace

Expr Expr::unary(Op op, Expr a, SourceSpan span) {
  if (auto c = a.constant()) return number(apply_unary(op, *c), span);
  if (op == Op::neg && a->op == Op::neg) return a->args[0];
  if (op == Op::neg && (a->op == Op::min || a->op == Op::max)) {
    // -(min(a, b)) = max(-a, -b): keeps negated tubes readable (Lemma 2)
    std::vector<Expr> xs;
    for (auto& x : a->args) xs.push_back(unary(Op::neg, x, x.span()));
    return nary(a->op == Op::min ? Op::max : Op::min, std::move(xs), span);
  }
  ExprNode n;
  n.op = op;
  n.args = {std::move(a)};
  n.span = span;
  return Expr(make(std::move(n)));
}

Expr Expr::binary(Op op, Expr a, Expr b, SourceSpan span) {
  auto ca = a.constant(), cb = b.constant();
  if (ca && cb) return number(apply_binary(op, *ca, *cb), span);
  switch (op) {
    case Op::add:
      if (ca && *ca == 0) return b;
      if (cb && *cb == 0) return a;
      break;
    case Op::sub:
      if (cb && *cb == 0) return a;
      if (ca && *ca == 0) return unary(Op::neg, b, span);
      break;
    case Op::mul:
      if ((ca && *ca == 0) || (cb && *cb == 0)) return number(0, span);
      if (ca && *ca == 1) return b;
      if (cb && *cb == 1) return a;
      if (ca && *ca == -1) return unary(Op::neg, b, span);
      if (cb && *cb == -1) return unary(Op::neg, a, span);
      break;
    case Op::div:
      if (cb && *cb == 1) return a;
      if (ca && *ca == 0) return number(0, span);
      break;
    case Op::pow:
      if (cb && *cb == 1) return a;
      if (cb && *cb == 0) return number(1, span);
      break;
    default: break;
  }
  ExprNode n;
  n.op = op;
  n.args = {std::move(a), std::move(b)};
  n.span = span;
  return Expr(make(std::move(n)));
}

Expr Expr::nary(Op op, std::vector<Expr> args, SourceSpan span) {
  if (op == Op::norm) {
    bool all_const = std::all_of(args.begin(), args.end(), [](const Expr& e) { return e.is_constant(); });
    if (all_const) {
      double s = 0;
      for (auto& e : args) s += *e.constant() * *e.constant();
      return number(std::sqrt(s), span);
    }
    if (args.size() == 1) return unary(Op::abs, args[0], span);
    ExprNode n;
    n.op = op;
    n.args = std::move(args);
    n.span = span;
    return Expr(make(std::move(n)));
  }
  const bool is_min = op == Op::min;
  if (!is_min && op != Op::max) throw std::logic_error("nary: not min/max/norm");
  const double neutral = is_min ? kInfinity : -kInfinity;
  std::vector<Expr> flat;
  std::optional<double> folded;
  std::set<std::string> seen;
  auto add = [&](const Expr& e, auto& self) -> void {
    if (e->op == op) {
      for (auto& a : e->args) self(a, self);
      return;
    }
    if (auto c = e.constant()) {
      folded = folded ? (is_min ? std::min(*folded, *c) : std::max(*folded, *c)) : *c;
      return;
    }
    if (seen.insert(structural_key(e)).second) flat.push_back(e);
  };
  for (auto& a : args) add(a, add);
  if (folded) {
    if (*folded == -neutral) return number(*folded, span);  // min(-inf, ...) = -inf
    if (*folded != neutral) flat.push_back(number(*folded));
  }
  if (flat.empty()) return number(neutral, span);
  if (flat.size() == 1) return flat[0];
  ExprNode n;
  n.op = op;
  n.args = std::move(flat);
  n.span = span;
  return Expr(make(std::move(n)));
}

Expr Expr::piecewise(Expr variable, std::vector<Piece> pieces, SourceSpan span) {
  ExprNode n;
  n.op = Op::piecewise;
  n.args = {std::move(variable)};
  n.pieces = std::move(pieces);
  n.span = span;
  return Expr(make(std::move(n)));
}

Expr Expr::polygon_sdf(std::vector<std::size_t> axes, std::vector<std::vector<double>> vertices,
                       SourceSpan span) {
  ExprNode n;
  n.op = Op::polygon_sdf;
  n.axes = std::move(axes);
  n.vertices = std::move(vertices);
  n.span = span;
  return Expr(make(std::move(n)));
}

bool Expr::is_constant() const { return node_->op == Op::constant; }
std::optional<double> Expr::constant() const {
  if (node_->op == Op::constant) return node_->value;
  return std::nullopt;
}
bool Expr::is_constant(double v) const { return node_->op == Op::constant && node_->value == v; }
const SourceSpan& Expr::span() const { return node_->span; }

Expr operator+(const Expr& a, const Expr& b) { return Expr::binary(Op::add, a, b); }
Expr operator-(const Expr& a, const Expr& b) { return Expr::binary(Op::sub, a, b); }
Expr operator*(const Expr& a, const Expr& b) { return Expr::binary(Op::mul, a, b); }
Expr operator/(const Expr& a, const Expr& b) { return Expr::binary(Op::div, a, b); }
Expr operator-(const Expr& a) { return Expr::unary(Op::neg, a); }
Expr min(const Expr& a, const Expr& b) { return Expr::nary(Op::min, {a, b}); }
Expr max(const Expr& a, const Expr& b) { return Expr::nary(Op::max, {a, b}); }
Expr min(std::vector<Expr> args) { return Expr::nary(Op::min, std::move(args)); }
Expr max(std::vector<Expr> args) { return Expr::nary(Op::max, std::move(args)); }

// ---------------------------------------------------------------------------
// Pointwise evaluation

namespace {

double polygon_sd(const std::vector<std::vector<double>>& v, double px, double py) {
  double best = kInfinity;
  bool inside = false;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    double ax = v[j][0], ay = v[j][1], bx = v[i][0], by = v[i][1];
    double ex = bx - ax, ey = by - ay, wx = px - ax, wy = py - ay;
    double len2 = ex * ex + ey * ey;
    double s = len2 > 0 ? std::clamp((wx * ex + wy * ey) / len2, 0.0, 1.0) : 0.0;
    double dx = wx - s * ex, dy = wy - s * ey;
    best = std::min(best, std::sqrt(dx * dx + dy * dy));
    if ((ay > py) != (by > py) && px < ax + (py - ay) * (bx - ax) / (by - ay)) inside = !inside;
  }
  return inside ? best : -best;
}

}  // namespace

double polygon_signed_distance(const std::vector<std::vector<double>>& v, double px, double py);
double polygon_signed_distance(const std::vector<std::vector<double>>& v, double px, double py) {
  return polygon_sd(v, px, py);
}

double evaluate(const Expr& e, const std::vector<double>& x, double t, const std::vector<double>& u,
                const std::vector<double>& d, const std::function<double(std::size_t, std::optional<double>)>* stage) {
  auto ev = [&](const Expr& s) { return evaluate(s, x, t, u, d, stage); };
  const auto& a = e->args;
  switch (e->op) {
    case Op::constant: return e->value;
    case Op::state: return x.at(e->index);
    case Op::time: return t;
    case Op::control: return u.at(e->index);
    case Op::disturbance: return d.at(e->index);
    case Op::stage_value: return stage ? (*stage)(e->index, e->at) : std::nan("");
    case Op::named: return ev(a[0]);
    case Op::neg: case Op::abs: case Op::sqrt: case Op::exp: case Op::log:
    case Op::sin: case Op::cos: case Op::tan:
      return apply_unary(e->op, ev(a[0]));
    case Op::add: case Op::sub: case Op::mul: case Op::div: case Op::pow: case Op::atan2:
      return apply_binary(e->op, ev(a[0]), ev(a[1]));
    case Op::min: {
      double r = kInfinity;
      for (auto& s : a) r = std::min(r, ev(s));
      return r;
    }
    case Op::max: {
      double r = -kInfinity;
      for (auto& s : a) r = std::max(r, ev(s));
      return r;
    }
    case Op::norm: {
      double r = 0;
      for (auto& s : a) {
        double v = ev(s);
        r += v * v;
      }
      return std::sqrt(r);
    }
    case Op::piecewise: return ev(e->pieces[piece_at(e->pieces, ev(a[0]))].value);
    case Op::polygon_sdf: return polygon_sd(e->vertices, x.at(e->axes[0]), x.at(e->axes[1]));
  }
  return std::nan("");
}


// ---------------------------------------------------------------------------
// Model

const SpecIR* Model::find_spec(const std::string& name) const {
  for (auto& s : specs)
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace hjc
