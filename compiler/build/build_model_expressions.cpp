// build_model: expressions of the syntax tree -> Val (numbers, vectors,
// shapes), names inlined, parameter functions applied.
#include "compiler/build/build_model_internal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hjc::model_building {

Expr ModelBuilder::scalar(const Val& v, SourceSpan span) {
  if (v.kind == Val::Kind::scalar) return v.s;
  if (v.kind == Val::Kind::vector && v.v.size() == 1) return v.v[0];
  (void)span;
  unreachable(v.kind == Val::Kind::shape ? "a shape where a number belongs" : "a vector where a number belongs");
}

std::vector<Expr> ModelBuilder::vec(const Val& v, std::size_t n, SourceSpan span) {
  if (v.kind == Val::Kind::vector) {
    if (n && v.v.size() != n) unreachable("vectors of different sizes");
    return v.v;
  }
  return std::vector<Expr>(n ? n : 1, scalar(v, span));
}

const Val* ModelBuilder::local(const std::string& name) const {
  for (auto it = locals_.rbegin(); it != locals_.rend(); ++it)
    if (auto f = it->find(name); f != it->end()) return &f->second;
  return nullptr;
}

Val ModelBuilder::name(const ast::Expr& e) {
  const std::string& n = e.name;
  if (auto l = local(n)) return *l;
  if (n == "t") return sv(Expr::time(e.span), e.span);
  if (n == "pi") return sv(Expr::number(std::numbers::pi, e.span), e.span);
  if (auto it = states_.find(n); it != states_.end()) return sv(Expr::state(it->second, n, e.span), e.span);
  if (auto it = consts_.find(n); it != consts_.end()) return it->second;
  if (auto it = lets_.find(n); it != lets_.end()) {
    Val v = it->second;
    if (v.kind == Val::Kind::scalar) v.s = Expr::named(n, v.s, e.span);
    return v;
  }
  if (auto it = preds_.find(n); it != preds_.end()) return sv(Expr::named(n, it->second, e.span), e.span);
  if (auto it = find_input(n)) return input_val(*it, std::nullopt, e);
  if (failed_.count(n)) throw Fatal{};  // its error is recorded
  // a let that a constant param's value names, defined before it (`let c = 2`
  // above the system, `param k = c`): the params are built before the lets,
  // so its definition, a constant (validate() checked it), is evaluated here
  if (const ast::Expr* def = constants_(n)) {
    Val v = eval(*def);
    if (v.kind == Val::Kind::scalar) v.s = Expr::named(n, v.s, e.span);
    return v;
  }
  unreachable("an undefined name or a parameter function used without (t)");
}

std::optional<InputRef> ModelBuilder::find_input(const std::string& n) const {
  for (auto& c : m_.system.controls)
    if (c.name == n) return InputRef{&c, true};
  for (auto& d : m_.system.disturbances)
    if (d.name == n) return InputRef{&d, false};
  return std::nullopt;
}

Val ModelBuilder::input_val(const InputRef& r, std::optional<std::size_t> index, const ast::Expr& e) {
  auto comp = [&](std::size_t i) {
    std::string nm = r.input->scalar ? r.input->name : fmt::format("{}[{}]", r.input->name, i);
    return r.control ? Expr::control(r.input->offset + i, nm, e.span)
                     : Expr::disturbance(r.input->offset + i, nm, e.span);
  };
  if (index) {
    if (*index >= r.input->size)
      unreachable("an index out of range");
    return sv(comp(*index), e.span);
  }
  if (r.input->size == 1) return sv(comp(0), e.span);
  Val v;
  v.kind = Val::Kind::vector;
  for (std::size_t i = 0; i < r.input->size; ++i) v.v.push_back(comp(i));
  v.span = e.span;
  return v;
}

Val ModelBuilder::eval(const ast::Expr& e) {
  using K = ast::Expr::Kind;
  switch (e.kind) {
    case K::number: return sv(Expr::number(e.number, e.span), e.span);
    case K::name: return name(e);
    case K::index: return index_val(e);
    case K::unary: {
      Val a = eval(e.args.at(0));
      if (a.kind == Val::Kind::vector) {
        for (auto& x : a.v) x = Expr::unary(Op::neg, x, e.span);
        return a;
      }
      return sv(Expr::unary(Op::neg, scalar(a, e.span), e.span), e.span);
    }
    case K::binary: return binary_val(e);
    case K::compare: {
      Expr a = scalar(eval(e.args.at(0)), e.args[0].span), b = scalar(eval(e.args.at(1)), e.args[1].span);
      bool less = e.compare_op == ast::CompareOp::lt || e.compare_op == ast::CompareOp::le;
      return sv(less ? Expr::binary(Op::sub, b, a, e.span) : Expr::binary(Op::sub, a, b, e.span), e.span);
    }
    case K::vector: {
      Val r;
      r.kind = Val::Kind::vector;
      r.span = e.span;
      for (auto& a : e.args) {
        Val x = eval(a);
        if (x.kind == Val::Kind::vector)
          r.v.insert(r.v.end(), x.v.begin(), x.v.end());
        else
          r.v.push_back(scalar(x, a.span));
      }
      return r;
    }
    case K::piecewise: {
      std::vector<Expr::Piece> ps;
      for (auto& p : e.pieces) {
        double lo = constant(p.lo), hi = constant(p.hi);
        ps.push_back({lo, hi, p.lo_closed, p.hi_closed, scalar(eval(p.value), p.value.span)});
      }
      Expr var = Expr::time(e.span);
      if (auto l = local("t")) var = scalar(*l, e.span);
      return sv(Expr::piecewise(var, std::move(ps), e.span), e.span);
    }
    case K::call: return call(e);
  }
  unreachable("an expression of no known kind");
}

/// `name[i]`: a component of an input or of a vector let, param or argument.
Val ModelBuilder::index_val(const ast::Expr& e) {
  Expr ix = scalar(eval(e.args.at(0)), e.args.at(0).span);
  auto c = ix.constant();
  if (!c || *c < 0 || std::floor(*c) != *c) unreachable("an index that is not a natural number");
  auto i = static_cast<std::size_t>(*c);
  if (auto r = find_input(e.name)) return input_val(*r, i, e);
  Val base;
  if (auto l = local(e.name))
    base = *l;
  else if (auto it = lets_.find(e.name); it != lets_.end())
    base = it->second;
  else if (auto it2 = consts_.find(e.name); it2 != consts_.end())
    base = it2->second;
  else
    unreachable("an index of something that is not a vector");
  if (base.kind != Val::Kind::vector || i >= base.v.size())
    unreachable("an index out of range");
  return sv(base.v[i], e.span);
}

/// Arithmetic, elementwise over vectors.
Val ModelBuilder::binary_val(const ast::Expr& e) {
  static const std::map<ast::BinaryOp, Op> ops{{ast::BinaryOp::add, Op::add},
                                               {ast::BinaryOp::sub, Op::sub},
                                               {ast::BinaryOp::mul, Op::mul},
                                               {ast::BinaryOp::div, Op::div},
                                               {ast::BinaryOp::pow, Op::pow}};
  Val a = eval(e.args.at(0)), b = eval(e.args.at(1));
  Op op = ops.at(e.binary_op);
  if (a.kind == Val::Kind::vector || b.kind == Val::Kind::vector) {
    std::size_t n = a.kind == Val::Kind::vector ? a.v.size() : b.v.size();
    auto va = vec(a, n, e.args[0].span), vb = vec(b, n, e.args[1].span);
    Val r;
    r.kind = Val::Kind::vector;
    r.span = e.span;
    for (std::size_t i = 0; i < n; ++i) r.v.push_back(Expr::binary(op, va[i], vb[i], e.span));
    return r;
  }
  return sv(Expr::binary(op, scalar(a, e.args[0].span), scalar(b, e.args[1].span), e.span), e.span);
}

/// Positional arguments, with named ones (`ball(center = 0, radius = 1)`) put in place.
std::vector<const ast::Expr*> ModelBuilder::args_of(const ast::Expr& e, const std::vector<std::string>& names) {
  std::vector<const ast::Expr*> out(std::max(names.size(), e.args.size()), nullptr);
  std::size_t pos = 0;
  for (std::size_t i = 0; i < e.args.size(); ++i) {
    const std::string an = i < e.arg_names.size() ? e.arg_names[i] : "";
    if (an.empty()) {
      out[pos++] = &e.args[i];
      continue;
    }
    auto it = std::find(names.begin(), names.end(), an);
    if (it == names.end()) unreachable("an argument name the function does not have");
    out[static_cast<std::size_t>(it - names.begin())] = &e.args[i];
  }
  return out;
}

Val ModelBuilder::shape_val(Shape s) {
  Val v;
  v.kind = Val::Kind::shape;
  v.span = s.span;
  v.shape = std::make_shared<Shape>(std::move(s));
  return v;
}

Shape ModelBuilder::shape_of(const ast::Expr& e) {
  Val v = eval(e);
  if (v.kind != Val::Kind::shape) unreachable("a number where a shape belongs");
  return *v.shape;
}

Val ModelBuilder::call(const ast::Expr& e) {
  const std::string& f = e.name;
  auto need = [&](std::size_t lo, std::size_t hi) {
    if (e.args.size() < lo || e.args.size() > hi)
      unreachable("a call with the wrong number of arguments");
  };
  auto arg = [&](std::size_t i) { return scalar(eval(e.args.at(i)), e.args.at(i).span); };
  static const std::map<std::string, Op> unary{{"abs", Op::abs}, {"sqrt", Op::sqrt}, {"exp", Op::exp},
                                               {"log", Op::log}, {"sin", Op::sin},   {"cos", Op::cos},
                                               {"tan", Op::tan}};
  if (auto it = unary.find(f); it != unary.end()) {
    need(1, 1);
    return sv(Expr::unary(it->second, arg(0), e.span), e.span);
  }
  if (f == "atan2") {
    need(2, 2);
    return sv(Expr::binary(Op::atan2, arg(0), arg(1), e.span), e.span);
  }
  if (f == "min" || f == "max" || f == "norm") {
    if (e.args.empty()) unreachable("a call with the wrong number of arguments");
    std::vector<Expr> xs;
    for (auto& a : e.args) {
      Val v = eval(a);
      if (v.kind == Val::Kind::vector)
        xs.insert(xs.end(), v.v.begin(), v.v.end());
      else
        xs.push_back(scalar(v, a.span));
    }
    Op op = f == "min" ? Op::min : f == "max" ? Op::max : Op::norm;
    return sv(Expr::nary(op, std::move(xs), e.span), e.span);
  }
  if (f == "hill") {
    need(3, 3);
    Expr x = arg(0), k = arg(1), n = arg(2);
    Expr xn = Expr::binary(Op::pow, x, n, e.span);
    return sv(Expr::binary(Op::div, xn, Expr::binary(Op::add, Expr::binary(Op::pow, k, n, e.span), xn, e.span),
                           e.span),
              e.span);
  }
  if (f == "sdf") {
    need(1, 1);
    Expr d = sdf(shape_of(e.args[0]));
    if (e.args[0].kind == ast::Expr::Kind::name)  // sdf(pad_shape): keep the let's name for printing
      d = Expr::named(fmt::format("sdf({})", e.args[0].name), d, e.span);
    return sv(d, e.span);
  }
  if (f == "box" || f == "ball" || f == "halfspace" || f == "polygon" || f == "union" || f == "intersect" ||
      f == "complement")
    return shape_call(e);
  if (auto it = fns_.find(f); it != fns_.end()) return function_call(e, *it->second);
  unreachable("an unknown function");
}

/// A call of the parameter function `p`: its value with the arguments bound.
Val ModelBuilder::function_call(const ast::Expr& e, const ast::Param& p) {
  const std::string& f = e.name;
  auto arg = [&](std::size_t i) { return scalar(eval(e.args.at(i)), e.args.at(i).span); };
  if (e.args.size() != p.params.size())
    unreachable("a call with the wrong number of arguments");
  std::map<std::string, Val> bind;
  for (std::size_t i = 0; i < p.params.size(); ++i) bind[p.params[i]] = eval(e.args[i]);
  locals_.push_back(std::move(bind));
  Val v = eval(p.value);
  locals_.pop_back();
  if (v.kind == Val::Kind::scalar) v.s = Expr::named(fmt::format("{}({})", f, to_string(arg(0))), v.s, e.span);
  return v;
}

}  // namespace hjc::model_building
