// build_model: shape calls -> Shape, and a shape's signed distance (sdf),
// positive inside, on the first state axes.
#include "compiler/build/build_model_internal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace hjc::model_building {

/// A call of a shape: box, ball, halfspace, polygon, union, intersect, complement.
Val ModelBuilder::shape_call(const ast::Expr& e) {
  const std::string& f = e.name;
  auto need = [&](std::size_t lo, std::size_t hi) {
    if (e.args.size() < lo || e.args.size() > hi)
      unreachable("a call with the wrong number of arguments");
  };
  if (f == "box") {
    auto a = args_of(e, {"lo", "hi"});
    if (a.size() != 2 || !a[0] || !a[1]) unreachable("a call with the wrong number of arguments");
    Val lo = eval(*a[0]), hi = eval(*a[1]);
    std::size_t n = lo.kind == Val::Kind::vector ? lo.v.size() : hi.kind == Val::Kind::vector ? hi.v.size() : dims();
    Shape s;
    s.kind = Shape::Kind::box;
    s.a = vec(lo, n, a[0]->span);
    s.b = vec(hi, n, a[1]->span);
    s.span = e.span;
    check_dims(n, e.span);
    return shape_val(std::move(s));
  }
  if (f == "ball") {
    auto a = args_of(e, {"center", "radius"});
    if (a.size() != 2 || !a[0] || !a[1]) unreachable("a call with the wrong number of arguments");
    Val c = eval(*a[0]);
    std::size_t n = c.kind == Val::Kind::vector ? c.v.size() : dims();
    Shape s;
    s.kind = Shape::Kind::ball;
    s.a = vec(c, n, a[0]->span);
    s.r = scalar(eval(*a[1]), a[1]->span);
    s.span = e.span;
    check_dims(n, e.span);
    return shape_val(std::move(s));
  }
  if (f == "halfspace") {
    auto a = args_of(e, {"normal", "offset"});
    if (a.size() != 2 || !a[0] || !a[1]) unreachable("a call with the wrong number of arguments");
    Val nv = eval(*a[0]);
    Shape s;
    s.kind = Shape::Kind::halfspace;
    s.a = vec(nv, nv.kind == Val::Kind::vector ? nv.v.size() : dims(), a[0]->span);
    s.r = scalar(eval(*a[1]), a[1]->span);
    s.span = e.span;
    check_dims(s.a.size(), e.span);
    return shape_val(std::move(s));
  }
  if (f == "polygon") {
    need(1, 1);
    const ast::Expr& list = e.args[0];
    Shape s;
    s.kind = Shape::Kind::polygon;
    s.span = e.span;
    if (list.kind != ast::Expr::Kind::vector || list.args.size() < 3) unreachable("a polygon of fewer than 3 points");
    for (auto& vtx : list.args) s.vertices.push_back(constants(vtx, 2));
    check_dims(2, e.span);
    return shape_val(std::move(s));
  }
  if (f == "union" || f == "intersect" || f == "complement") {
    Shape s;
    s.kind = f == "union" ? Shape::Kind::union_ : f == "intersect" ? Shape::Kind::intersect : Shape::Kind::complement;
    if (f == "complement") need(1, 1);
    else if (e.args.empty()) unreachable("a call with the wrong number of arguments");
    for (auto& a : e.args) s.kids.push_back(shape_of(a));
    s.span = e.span;
    return shape_val(std::move(s));
  }
  unreachable("an unknown function");
}

void ModelBuilder::check_dims(std::size_t n, SourceSpan span) {
  if (n > dims() || n == 0)
    fatal(span, say<msg::shape_dimension_system_state>(n, n == 1 ? "" : "s", dims(),
                            dims() == 1 ? "" : "s"));
}

/// Signed distance to the shape, positive inside (on the first k state axes).
Expr ModelBuilder::sdf(const Shape& s) {
  switch (s.kind) {
    case Shape::Kind::box: {
      std::vector<Expr> out, ins;
      for (std::size_t i = 0; i < s.a.size(); ++i) {
        Expr ei = max(s.a[i] - x(i), x(i) - s.b[i]);  // > 0 outside along axis i
        out.push_back(max(ei, Expr::number(0)));
        ins.push_back(ei);
      }
      Expr outside = Expr::nary(Op::norm, out);
      return -(outside + min(max(ins), Expr::number(0)));
    }
    case Shape::Kind::ball: {
      std::vector<Expr> d;
      for (std::size_t i = 0; i < s.a.size(); ++i) d.push_back(x(i) - s.a[i]);
      return s.r - Expr::nary(Op::norm, d);
    }
    case Shape::Kind::halfspace: {
      // inside: normal . x <= offset
      Expr dot = Expr::number(0);
      std::vector<Expr> nn;
      for (std::size_t i = 0; i < s.a.size(); ++i) {
        dot = dot + s.a[i] * x(i);
        nn.push_back(s.a[i]);
      }
      return (s.r - dot) / Expr::nary(Op::norm, nn);
    }
    case Shape::Kind::polygon: return Expr::polygon_sdf({0, 1}, s.vertices, s.span);
    case Shape::Kind::union_:
    case Shape::Kind::intersect: {
      std::vector<Expr> ks;
      for (auto& k : s.kids) ks.push_back(sdf(k));
      return Expr::nary(s.kind == Shape::Kind::union_ ? Op::max : Op::min, ks, s.span);
    }
    case Shape::Kind::complement: return -sdf(s.kids[0]);
  }
  return Expr::number(0);
}

}  // namespace hjc::model_building
