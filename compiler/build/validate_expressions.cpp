// validate(): expressions. check() returns a Type, so an error is reported
// once, where it happens (Type::error silences the enclosing checks).
#include "compiler/build/validate_internal.hpp"
#include "grammar/arguments.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace hjc::validation {

Type Validator::scalar_operand(const Expr& e, const Context& ctx, const char* what) {
  Type t = check(e, ctx);
  switch (t.kind) {
    case Type::Kind::scalar:
    case Type::Kind::error: return t;
    case Type::Kind::compare:
      error(e.span, say<msg::comparison_predicate_not_number>(what));
      return Type::error();
    case Type::Kind::shape:
      error(e.span, say<msg::shape_cannot_used_use>(what));
      return Type::error();
    default:
      if (e.kind == Expr::Kind::name) {
        error(e.span, say<msg::vector_use_components_0>(e.name, t.size,
                                  e.name, e.name, t.size == 0 ? 0 : t.size - 1, what));
      } else {
        error(e.span, say<msg::expected_number_found_vector>(what));
      }
      return Type::error();
  }
}

Type Validator::name(const Expr& e, const Context& ctx) {
  if (e.name == "pi") return Type::scalar(true);
  if (e.name == "t") {
    if (!ctx.time) {
      error(e.span, say<msg::time_t_cannot_used>(ctx.where));
      return Type::error();
    }
    return Type::scalar();
  }
  auto it = symbols_.find(e.name);
  if (it == symbols_.end()) {
    if (find_function(e.name)) {
      error(e.span, say<msg::function_call>(e.name, e.name));
    } else if (spec_names_.count(e.name)) {
      error(e.span, say<msg::spec_formula_refer_predicates>(e.name));
    } else {
      undefined(e.span, e.name);
    }
    return Type::error();
  }
  const Symbol& s = it->second;
  switch (s.kind) {
    case SymbolKind::state:
      if (!ctx.states) {
        error(e.span, say<msg::state_cannot_used>(e.name, ctx.where));
        return Type::error();
      }
      return Type::scalar();
    case SymbolKind::constant_param: return Type::scalar(true);
    case SymbolKind::function_param:
      error(e.span, say<msg::function_t_write_t>(e.name, e.name));
      return Type::error();
    case SymbolKind::control:
    case SymbolKind::disturbance:
      if (!ctx.inputs) {
        error(e.span, say<msg::cannot_used_inputs_appear>(s.kind == SymbolKind::control ? "control" : "disturbance",
                                                         e.name, ctx.where));
        return Type::error();
      }
      if (s.size > 0) return Type{Type::Kind::vector, static_cast<std::size_t>(s.size), false};
      return Type::scalar();
    case SymbolKind::let:
    case SymbolKind::pred: {
      bool is_pred = s.kind == SymbolKind::pred;
      if (!ctx.definitions || (is_pred && !ctx.preds)) {
        error(e.span, say<msg::cannot_used>(is_pred ? "predicate" : "definition", e.name,
                                  ctx.where));
        return Type::error();
      }
      if (s.order >= ctx.before) {
        before_definition(error(e.span, say<msg::used_before_definition>(e.name)), s.span);
        return Type::error();
      }
      if (s.is_shape) return Type{Type::Kind::shape, 0, false};
      if (s.is_vector) return Type{Type::Kind::vector, s.vector_size, constant(*s.value).has_value()};
      bool c = !is_pred && constant(*s.value).has_value();
      if (ctx.constant && !c) {
        error(e.span, say<msg::not_constant_expected_constant>(e.name, ctx.where));
        return Type::error();
      }
      return Type::scalar(c);
    }
  }
  return Type::error();
}

Type Validator::index(const Expr& e, const Context& ctx) {
  auto it = symbols_.find(e.name);
  if (it == symbols_.end()) {
    undefined(e.name_span, e.name);
    return Type::error();
  }
  const Symbol& s = it->second;
  if (s.kind != SymbolKind::control && s.kind != SymbolKind::disturbance) {
    error(e.name_span, say<msg::only_control_disturbance_vectors>(e.name,
                                   describe(s.kind)));
    return Type::error();
  }
  if (!ctx.inputs) {
    error(e.span, say<msg::input_cannot_used_inputs>(e.name, ctx.where));
    return Type::error();
  }
  if (s.size == 0) {
    error(e.span, say<msg::scalar_input_cannot_indexed>(e.name, e.name));
    return Type::error();
  }
  const Expr& ix = e.args.at(0);
  auto v = constant(ix);
  if (ix.kind != Expr::Kind::number || !v || *v != std::floor(*v)) {
    error(ix.span, say<msg::index_must_integer_literal>(e.name, s.size - 1));
    return Type::error();
  }
  if (*v < 0 || *v >= static_cast<double>(s.size)) {
    error(ix.span, say<msg::index_out_range_vector>(*v, e.name,
                               s.size, s.size - 1));
    return Type::error();
  }
  return Type::scalar();
}

Type Validator::shape_arg(const Expr& e, const Context& ctx, const std::string& fn) {
  Type t = check(e, ctx);
  if (t.kind == Type::Kind::error || t.kind == Type::Kind::shape) return t;
  error(e.span, say<msg::takes_shapes_box_ball>(fn));
  return Type::error();
}

Type Validator::vector_or_scalar(const Expr& e, const Context& ctx, const char* what) {
  Type t = check(e, ctx);
  if (t.kind == Type::Kind::error || t.kind == Type::Kind::scalar || t.kind == Type::Kind::vector) return t;
  error(e.span, say<msg::expected_number_vector>(what));
  return Type::error();
}

/// Named arguments are for the shapes that double as sets: box(lo, hi),
/// ball(center, radius), halfspace(normal, offset). Returns the arguments
/// in positional order, or nullopt after reporting a bad name.
std::optional<std::vector<const Expr*>> Validator::ordered_args(const Expr& e) {
  std::vector<const Expr*> out;
  for (const auto& a : e.args) out.push_back(&a);
  bool named = std::any_of(e.arg_names.begin(), e.arg_names.end(), [](const std::string& n) { return !n.empty(); });
  if (!named) return out;
  const auto names = grammar::argument_names(e.name);
  if (!names) {
    for (std::size_t i = 0; i < e.args.size(); ++i) {
      if (!e.arg_names[i].empty()) {
        error(e.args[i].span, say<msg::named_arguments_box_lo>(e.name));
        return std::nullopt;
      }
    }
    return std::nullopt;
  }
  const auto& [first, second] = *names;
  std::vector<const Expr*> slots(2, nullptr);
  for (std::size_t i = 0; i < e.args.size(); ++i) {
    const std::string& n = e.arg_names[i];
    std::size_t slot = n.empty() ? i : n == first ? 0 : n == second ? 1 : 2;
    if (slot >= 2) {
      error(e.args[i].span, n.empty() ? grammar::two_arguments_expected(e.name)
                                      : grammar::no_such_argument(e.name, n));
      return std::nullopt;
    }
    if (slots[slot] != nullptr) {
      error(e.args[i].span, say<msg::given_twice>(slot == 0 ? first : second));
      return std::nullopt;
    }
    slots[slot] = &e.args[i];
  }
  if (slots[0] == nullptr || slots[1] == nullptr) {
    error(e.span, grammar::two_arguments_expected(e.name));
    return std::nullopt;
  }
  return slots;
}

/// A polygon's vertices are constant 2-D points.
bool Validator::polygon_vertices(const Expr& list) {
  for (const auto& v : definition(list).args) {
    const Expr& point = definition(v);
    if (point.args.size() != 2) {
      error(v.span, say<msg::polygon_vertex_not_2d>(point.args.size()));
      return false;
    }
    for (const auto& c : point.args)
      if (!constant(c)) {
        error(c.span, say<msg::polygon_vertices_constant>());
        return false;
      }
  }
  return true;
}

Type Validator::call(const Expr& e, const Context& ctx) {
  auto ordered = ordered_args(e);
  if (!ordered) return Type::error();
  auto sit = symbols_.find(e.name);
  if (sit != symbols_.end()) return function_param_call(e, sit->second, ctx);
  const Signature* sig = find_function(e.name);
  if (sig == nullptr) {
    error(e.name_span, say<msg::unknown_function>(e.name, suggestion(e.name)));
    return Type::error();
  }
  int n = static_cast<int>(e.args.size());
  if (n < sig->min_args || (sig->max_args >= 0 && n > sig->max_args)) {
    std::string expected = sig->max_args < 0 ? say<msg::arity_at_least>(sig->min_args)
                           : sig->min_args == sig->max_args ? fmt::format("{}", sig->min_args)
                                                             : say<msg::arity_between>(sig->min_args, sig->max_args);
    wrong_arity(e.span, e.name, expected, sig->max_args == 1, e.args.size());
    return Type::error();
  }
  return builtin_call(e, *ordered, ctx);
}

/// A call of a parameter function `s` (or of a name that is not one).
Type Validator::function_param_call(const Expr& e, const Symbol& s, const Context& ctx) {
  if (s.kind != SymbolKind::function_param) {
    error(e.name_span, say<msg::not_function>(e.name, describe(s.kind)));
    return Type::error();
  }
  if (e.args.size() != s.arity) {
    wrong_arity(e.span, e.name, fmt::format("{}", s.arity), s.arity == 1, e.args.size());
    return Type::error();
  }
  if (ctx.constant) {
    error(e.span, say<msg::function_time_expected_constant>(e.name, ctx.where));
    return Type::error();
  }
  bool bad = false;
  for (const auto& a : e.args) bad |= scalar_operand(a, ctx, "as an argument").kind == Type::Kind::error;
  return bad ? Type::error() : Type::scalar();
}

/// A call of a built-in function or shape with the right number of
/// arguments; `args` in positional order.
Type Validator::builtin_call(const Expr& e, const std::vector<const Expr*>& args, const Context& ctx) {
  const std::string& f = e.name;
  bool bad = false;
  auto ok = [&](const Type& t) { bad |= t.kind == Type::Kind::error; return t; };
  if (f == "sdf") {
    ok(shape_arg(e.args[0], ctx, f));
    return bad ? Type::error() : Type::scalar();
  }
  if (f == "union" || f == "intersect" || f == "complement") {
    for (const auto& a : e.args) ok(shape_arg(a, ctx, f));
    return bad ? Type::error() : Type{Type::Kind::shape, 0, false};
  }
  if (f == "box" || f == "ball" || f == "halfspace") {
    Type a = ok(vector_or_scalar(*args[0], ctx, fmt::format("as the first argument of '{}'", f).c_str()));
    Type b = f == "box" ? ok(vector_or_scalar(*args[1], ctx, "as the second argument of 'box'"))
                        : ok(scalar_operand(*args[1], ctx, fmt::format("as the second argument of '{}'", f).c_str()));
    if (!bad && f == "box" && a.kind == Type::Kind::vector && b.kind == Type::Kind::vector && a.size != b.size) {
      error(e.span, say<msg::box_corners_have_different>(a.size, b.size));
      return Type::error();
    }
    return bad ? Type::error() : Type{Type::Kind::shape, 0, false};
  }
  if (f == "polygon") {
    Type a = ok(check(e.args[0], ctx));
    if (!bad && a.kind != Type::Kind::points) {
      error(e.args[0].span, say<msg::polygon_takes_list_2>());
      return Type::error();
    }
    if (!bad && a.size < 3) {
      error(e.args[0].span, say<msg::polygon_needs_least_3>(a.size));
      return Type::error();
    }
    if (!bad && !polygon_vertices(e.args[0])) return Type::error();
    return bad ? Type::error() : Type{Type::Kind::shape, 0, false};
  }
  if (f == "norm") {
    for (const auto& a : e.args) ok(vector_or_scalar(a, ctx, "as an argument of 'norm'"));
    return bad ? Type::error() : Type::scalar();
  }
  bool all_constant = true;
  for (const auto& a : e.args) {
    Type t = ok(scalar_operand(a, ctx, fmt::format("as an argument of '{}'", f).c_str()));
    all_constant &= t.constant;
  }
  return bad ? Type::error() : Type::scalar(all_constant);
}

Type Validator::vector(const Expr& e, const Context& ctx) {
  if (e.args.empty()) {
    error(e.span, say<msg::empty_vector_has_no>());
    return Type::error();
  }
  bool any_vector = false, any_scalar = false, bad = false;
  std::size_t inner = 0;
  for (const auto& a : e.args) {
    Type t = check(a, ctx);
    if (t.kind == Type::Kind::error) bad = true;
    else if (t.kind == Type::Kind::scalar) any_scalar = true;
    else if (t.kind == Type::Kind::vector) {
      if (any_vector && t.size != inner) {
        error(a.span, say<msg::points_different_sizes>(inner, t.size));
        return Type::error();
      }
      any_vector = true;
      inner = t.size;
    } else {
      error(a.span, say<msg::vector_elements_numbers>());
      bad = true;
    }
  }
  if (bad) return Type::error();
  if (any_vector && any_scalar) {
    error(e.span, say<msg::vector_mixes_numbers_points>());
    return Type::error();
  }
  if (any_vector) return Type{Type::Kind::points, e.args.size(), false};
  return Type{Type::Kind::vector, e.args.size(), false};
}

void Validator::piecewise_pieces(const Expr& e, const Context& ctx) {
  const auto& ps = e.pieces;
  if (ps.empty()) {
    error(e.span, say<msg::piecewise_function_needs_least>());
    return;
  }
  Context bound_ctx = constant_context("as a piece's bound");
  std::vector<std::optional<double>> lo(ps.size()), hi(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    scalar_operand(ps[i].value, ctx, "as a piece's value");
    lo[i] = require_constant(ps[i].lo, bound_ctx);
    hi[i] = require_constant(ps[i].hi, bound_ctx);
    if (lo[i] && hi[i] && !(*lo[i] < *hi[i])) {
      error(ps[i].span, say<msg::empty_piece_range_needs>(*lo[i], *hi[i]));
      lo[i].reset();
    }
  }
  for (std::size_t i = 0; i + 1 < ps.size(); ++i) {
    if (!lo[i] || !hi[i] || !lo[i + 1] || !hi[i + 1]) continue;
    double end = *hi[i], next = *lo[i + 1];
    if (next < end || (next == end && ps[i].hi_closed && ps[i + 1].lo_closed)) {
      auto& d = error(ps[i + 1].span, say<msg::pieces_overlap_t_write>(next < end ? next : end));
      earlier_piece(d, ps[i].span);
    } else if (next > end || (!ps[i].hi_closed && !ps[i + 1].lo_closed)) {
      auto& d = error(ps[i + 1].span,
                      next > end ? say<msg::gap_between_pieces_nothing>(end, next)
                                 : say<msg::gap_between_pieces_t>(end));
      earlier_piece(d, ps[i].span);
    }
  }
  // The whole time horizon of the specs must be covered.
  if (horizon_ && lo.front() && hi.back()) {
    double first = *lo.front(), last = *hi.back();
    if (first > 0 || (first == 0 && !ps.front().lo_closed)) {
      error(ps.front().span, say<msg::pieces_do_not_cover>(ps.front().lo_closed ? "[" : "(", first));
    }
    if (last < *horizon_ || (last == *horizon_ && !ps.back().hi_closed && *horizon_ > first)) {
      error(ps.back().span, say<msg::pieces_end_t_but>(last, *horizon_));
    }
  }
}

Type Validator::check(const Expr& e, const Context& ctx) {
  switch (e.kind) {
    case Expr::Kind::number: return Type::scalar(true);
    case Expr::Kind::name: return name(e, ctx);
    case Expr::Kind::index: return index(e, ctx);
    case Expr::Kind::call: return call(e, ctx);
    case Expr::Kind::unary: {
      Type t = scalar_operand(e.args[0], ctx, "after unary '-'");
      return t;
    }
    case Expr::Kind::binary: {
      const char* what = "in arithmetic";
      Type a = scalar_operand(e.args[0], ctx, what);
      Type b = scalar_operand(e.args[1], ctx, what);
      if (a.kind == Type::Kind::error || b.kind == Type::Kind::error) return Type::error();
      return Type::scalar(a.constant && b.constant);
    }
    case Expr::Kind::compare:
      error(e.span, say<msg::comparison_only_whole_predicate>(ctx.where));
      return Type::error();
    case Expr::Kind::vector: return vector(e, ctx);
    case Expr::Kind::piecewise:
      if (!ctx.piecewise) {
        error(e.span, say<msg::piecewise_function_time_define>());
        return Type::error();
      }
      piecewise_pieces(e, ctx);
      return Type::scalar();
  }
  return Type::error();
}

/// A predicate body: a comparison (at the top only) or a number.
void Validator::predicate_body(const Expr& e, const Context& ctx) {
  if (e.kind == Expr::Kind::compare) {
    scalar_operand(e.args[0], ctx, "in a comparison");
    scalar_operand(e.args[1], ctx, "in a comparison");
    return;
  }
  scalar_operand(e, ctx, ctx.where);
}

}  // namespace hjc::validation
