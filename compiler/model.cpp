// Expression and formula IR of the model: builders (with constant folding),
// analyses (dependencies, jump times, derivatives), printers.
#include "compiler/model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace hjc {

namespace {

ExprRef make(ExprNode n) { return std::make_shared<const ExprNode>(std::move(n)); }

const Expr& zero_expr() {
  static const Expr z = Expr::number(0);
  return z;
}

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

Expr Expr::state(std::size_t index, std::string name, SourceSpan span) {
  ExprNode n;
  n.op = Op::state;
  n.index = index;
  n.name = std::move(name);
  n.span = span;
  return Expr(make(std::move(n)));
}

Expr Expr::time(SourceSpan span) {
  ExprNode n;
  n.op = Op::time;
  n.name = "t";
  n.span = span;
  return Expr(make(std::move(n)));
}

Expr Expr::control(std::size_t index, std::string name, SourceSpan span) {
  ExprNode n;
  n.op = Op::control;
  n.index = index;
  n.name = std::move(name);
  n.span = span;
  return Expr(make(std::move(n)));
}

Expr Expr::disturbance(std::size_t index, std::string name, SourceSpan span) {
  ExprNode n;
  n.op = Op::disturbance;
  n.index = index;
  n.name = std::move(name);
  n.span = span;
  return Expr(make(std::move(n)));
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
// Analyses

namespace {

void collect_deps(const Expr& e, ExprDeps& d) {
  switch (e->op) {
    case Op::state: d.state = true; break;
    case Op::time: d.time = true; break;
    case Op::control: d.control = true; break;
    case Op::disturbance: d.disturbance = true; break;
    case Op::stage_value:
      (e->at ? d.stage_fixed : d.stage_lockstep) = true;
      d.stages.push_back(e->index);
      break;
    case Op::polygon_sdf: d.state = true; break;
    default: break;
  }
  for (auto& a : e->args) collect_deps(a, d);
  for (auto& p : e->pieces) collect_deps(p.value, d);
}

}  // namespace

ExprDeps deps(const Expr& e) {
  ExprDeps d;
  collect_deps(e, d);
  std::sort(d.stages.begin(), d.stages.end());
  d.stages.erase(std::unique(d.stages.begin(), d.stages.end()), d.stages.end());
  return d;
}

namespace {
void collect_jumps(const Expr& e, std::vector<double>& out) {
  if (e->op == Op::piecewise && deps(e->args[0]).time) {
    // only when the variable is t itself do the boundaries map to times
    if (e->args[0]->op == Op::time && !e->pieces.empty()) {
      // interior piece boundaries (the ends of the covered range are no jumps)
      double lo = kInfinity, hi = -kInfinity;
      for (auto& p : e->pieces) {
        lo = std::min(lo, p.lo);
        hi = std::max(hi, p.hi);
      }
      for (auto& p : e->pieces)
        for (double b : {p.lo, p.hi})
          if (b != lo && b != hi) out.push_back(b);
    }
  }
  for (auto& a : e->args) collect_jumps(a, out);
  for (auto& p : e->pieces) collect_jumps(p.value, out);
}
}  // namespace

std::vector<double> jump_times(const Expr& e) {
  std::vector<double> out;
  collect_jumps(e, out);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

namespace {

bool depends_on(const Expr& e, Op role, std::size_t index) {
  if (e->op == role && e->index == index) return true;
  for (auto& a : e->args)
    if (depends_on(a, role, index)) return true;
  for (auto& p : e->pieces)
    if (depends_on(p.value, role, index)) return true;
  return false;
}

}  // namespace

std::optional<Expr> derivative(const Expr& e, Op role, std::size_t index) {
  if (!depends_on(e, role, index)) return zero_expr();
  const auto& a = e->args;
  auto d = [&](std::size_t i) { return derivative(a[i], role, index); };
  const SourceSpan& sp = e.span();
  switch (e->op) {
    case Op::control:
    case Op::disturbance: return Expr::number(1);
    case Op::named: return d(0);
    case Op::neg: {
      auto da = d(0);
      if (!da) return std::nullopt;
      return -*da;
    }
    case Op::sqrt: {
      auto da = d(0);
      if (!da) return std::nullopt;
      return *da / (Expr::number(2) * e);
    }
    case Op::exp: {
      auto da = d(0);
      if (!da) return std::nullopt;
      return e * *da;
    }
    case Op::log: {
      auto da = d(0);
      if (!da) return std::nullopt;
      return *da / a[0];
    }
    case Op::sin: {
      auto da = d(0);
      if (!da) return std::nullopt;
      return Expr::unary(Op::cos, a[0], sp) * *da;
    }
    case Op::cos: {
      auto da = d(0);
      if (!da) return std::nullopt;
      return -(Expr::unary(Op::sin, a[0], sp) * *da);
    }
    case Op::tan: {
      auto da = d(0);
      if (!da) return std::nullopt;
      auto c = Expr::unary(Op::cos, a[0], sp);
      return *da / (c * c);
    }
    case Op::add:
    case Op::sub: {
      auto da = d(0), db = d(1);
      if (!da || !db) return std::nullopt;
      return e->op == Op::add ? *da + *db : *da - *db;
    }
    case Op::mul: {
      auto da = d(0), db = d(1);
      if (!da || !db) return std::nullopt;
      return *da * a[1] + a[0] * *db;
    }
    case Op::div: {
      auto da = d(0), db = d(1);
      if (!da || !db) return std::nullopt;
      return (*da * a[1] - a[0] * *db) / (a[1] * a[1]);
    }
    case Op::pow: {
      if (depends_on(a[1], role, index)) return std::nullopt;
      auto da = d(0);
      if (!da) return std::nullopt;
      return a[1] * Expr::binary(Op::pow, a[0], a[1] - Expr::number(1), sp) * *da;
    }
    case Op::atan2: {
      auto dy = d(0), dx = d(1);
      if (!dy || !dx) return std::nullopt;
      return (a[1] * *dy - a[0] * *dx) / (a[0] * a[0] + a[1] * a[1]);
    }
    case Op::piecewise: {
      if (depends_on(a[0], role, index)) return std::nullopt;
      std::vector<Expr::Piece> ps;
      for (auto& p : e->pieces) {
        auto dp = derivative(p.value, role, index);
        if (!dp) return std::nullopt;
        ps.push_back({p.lo, p.hi, p.lo_closed, p.hi_closed, *dp});
      }
      return Expr::piecewise(a[0], std::move(ps), sp);
    }
    default: return std::nullopt;  // abs, min, max, norm: not differentiable in the input
  }
}

namespace {

Expr rebuild(const Expr& e, std::vector<Expr> args, std::vector<Expr::Piece> pieces) {
  switch (e->op) {
    case Op::named: return Expr::named(e->name, args[0], e.span());
    case Op::neg: case Op::abs: case Op::sqrt: case Op::exp: case Op::log:
    case Op::sin: case Op::cos: case Op::tan:
      return Expr::unary(e->op, args[0], e.span());
    case Op::add: case Op::sub: case Op::mul: case Op::div: case Op::pow: case Op::atan2:
      return Expr::binary(e->op, args[0], args[1], e.span());
    case Op::min: case Op::max: case Op::norm: return Expr::nary(e->op, std::move(args), e.span());
    case Op::piecewise: return Expr::piecewise(args[0], std::move(pieces), e.span());
    default: return e;
  }
}

Expr transform(const Expr& e, const std::function<std::optional<Expr>(const Expr&)>& leaf) {
  if (auto r = leaf(e)) return *r;
  if (e->args.empty() && e->pieces.empty()) return e;
  std::vector<Expr> args;
  for (auto& a : e->args) args.push_back(transform(a, leaf));
  std::vector<Expr::Piece> ps;
  for (auto& p : e->pieces) ps.push_back({p.lo, p.hi, p.lo_closed, p.hi_closed, transform(p.value, leaf)});
  return rebuild(e, std::move(args), std::move(ps));
}

}  // namespace

Expr zero_inputs(const Expr& e) {
  return transform(e, [](const Expr& x) -> std::optional<Expr> {
    if (x->op == Op::control || x->op == Op::disturbance) return Expr::number(0);
    return std::nullopt;
  });
}

std::size_t piece_at(const std::vector<ExprPiece>& pieces, double v) {
  auto inside = [v](const ExprPiece& p) {
    return (p.lo_closed ? v >= p.lo : v > p.lo) && (p.hi_closed ? v <= p.hi : v < p.hi);
  };
  auto distance = [v](const ExprPiece& p) { return std::min(std::fabs(v - p.lo), std::fabs(v - p.hi)); };
  std::size_t best = 0;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    if (inside(pieces[k])) return k;
    if (distance(pieces[k]) < distance(pieces[best])) best = k;
  }
  return best;  // outside every piece (or NaN): the nearest piece
}

Expr strip_names(const Expr& e) {
  return transform(e, [](const Expr& x) -> std::optional<Expr> {
    if (x->op == Op::named) return strip_names(x->args[0]);
    return std::nullopt;
  });
}

Expr restrict_to_slice(const Expr& e, double t0, double t1) {
  return transform(e, [&](const Expr& x) -> std::optional<Expr> {
    if (x->op != Op::piecewise || x->args[0]->op != Op::time) return std::nullopt;
    // the piece whose range holds the open slice (t0, t1): on the slice the
    // function is that piece (the ends do not matter: the solver reads
    // coefficients inside the slice, and tubes at its ends are continuous
    // there after Algorithm 1's split)
    for (auto& p : x->pieces)
      if (p.lo <= t0 && t1 <= p.hi) return restrict_to_slice(p.value, t0, t1);
    return std::nullopt;
  });
}

Expr map_stage_refs(const Expr& e, const std::function<Expr(std::size_t, std::optional<double>)>& to) {
  return transform(e, [&](const Expr& x) -> std::optional<Expr> {
    if (x->op == Op::stage_value) return to(x->index, x->at);
    return std::nullopt;
  });
}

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

std::string interval(const Interval& i) { return fmt::format("[{},{}]", num(i.lo), num(i.hi)); }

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
// Model

const SpecIR* Model::find_spec(const std::string& name) const {
  for (auto& s : specs)
    if (s.name == name) return &s;
  return nullptr;
}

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
