// Analyses of the expression IR: dependencies, jump times, derivatives,
// and the rewrites over it (zero inputs, strip names, time slices, stage refs).
#include "compiler/model/model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace hjc {

namespace {

const Expr& zero_expr() {
  static const Expr z = Expr::number(0);
  return z;
}

}  // namespace

// ---------------------------------------------------------------------------
// Analyses

namespace {

void collect_deps(const Expr& e, ExprDeps& d) {
  switch (e->op) {
    case Op::state:
      d.state = true;
      d.states.push_back(e->index);
      break;
    case Op::time: d.time = true; break;
    case Op::control: d.control = true; break;
    case Op::disturbance: d.disturbance = true; break;
    case Op::stage_value:
      (e->at ? d.stage_fixed : d.stage_lockstep) = true;
      d.stages.push_back(e->index);
      break;
    case Op::polygon_sdf:
      d.state = true;
      d.states.insert(d.states.end(), e->axes.begin(), e->axes.end());
      break;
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
  std::sort(d.states.begin(), d.states.end());
  d.states.erase(std::unique(d.states.begin(), d.states.end()), d.states.end());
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

namespace {

/// The derivative of a unary op of a[0] by the chain rule, given da = d a[0].
std::optional<Expr> unary_derivative(const Expr& e, const Expr& da) {
  const auto& a = e->args;
  const SourceSpan& sp = e.span();
  switch (e->op) {
    case Op::neg: return -da;
    case Op::sqrt: return da / (Expr::number(2) * e);
    case Op::exp: return e * da;
    case Op::log: return da / a[0];
    case Op::sin: return Expr::unary(Op::cos, a[0], sp) * da;
    case Op::cos: return -(Expr::unary(Op::sin, a[0], sp) * da);
    case Op::tan: {
      auto c = Expr::unary(Op::cos, a[0], sp);
      return da / (c * c);
    }
    default: return std::nullopt;
  }
}

/// The derivative of a binary op, given da = d a[0] and db = d a[1].
std::optional<Expr> binary_derivative(const Expr& e, const Expr& da, const Expr& db) {
  const auto& a = e->args;
  switch (e->op) {
    case Op::add: return da + db;
    case Op::sub: return da - db;
    case Op::mul: return da * a[1] + a[0] * db;
    case Op::div: return (da * a[1] - a[0] * db) / (a[1] * a[1]);
    case Op::atan2: return (a[1] * da - a[0] * db) / (a[0] * a[0] + a[1] * a[1]);
    default: return std::nullopt;
  }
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
    case Op::neg:
    case Op::sqrt:
    case Op::exp:
    case Op::log:
    case Op::sin:
    case Op::cos:
    case Op::tan: {
      auto da = d(0);
      if (!da) return std::nullopt;
      return unary_derivative(e, *da);
    }
    case Op::add:
    case Op::sub:
    case Op::mul:
    case Op::div:
    case Op::atan2: {
      auto da = d(0), db = d(1);
      if (!da || !db) return std::nullopt;
      return binary_derivative(e, *da, *db);
    }
    case Op::pow: {
      if (depends_on(a[1], role, index)) return std::nullopt;
      auto da = d(0);
      if (!da) return std::nullopt;
      return a[1] * Expr::binary(Op::pow, a[0], a[1] - Expr::number(1), sp) * *da;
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

}  // namespace hjc
