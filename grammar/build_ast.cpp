// Parse tree -> AST (see detail/tree.hpp). Each node kind of the unified
// precedence grammar is converted by one function; a Term is either an
// arithmetic Expr or a Formula until the context says which it must be.
#include "grammar/detail/tree.hpp"
#include "grammar/messages.hpp"
#include "grammar/arguments.hpp"
#include "grammar/errors.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <limits>
#include <charconv>
#include <optional>
#include <utility>

namespace hjc::grammar::detail {

SourceSpan span_of(const Node& node) {
  SourceSpan s;
  s.begin = node.m_begin.byte;
  s.end = node.has_content() ? node.m_end.byte : node.m_begin.byte;
  s.line = node.m_begin.line;
  s.column = node.m_begin.column;
  return s;
}

namespace {

using ast::Expr;
using ast::Formula;

[[noreturn]] void fail(const SourceSpan& span, std::string message) {
  throw BuildError{span, std::move(message)};
}

template <typename... Rules>
bool is_any(const Node& n) {
  return (n.is_type<Rules>() || ...);
}

/// An expression or a formula, with the depth of its tree.
struct Term {
  std::optional<Expr> expr;
  std::optional<Formula> formula;
  int depth = 1;
  SourceSpan span() const { return expr ? expr->span : formula->span; }
};

void check_depth(int depth, const SourceSpan& span) {
  if (depth > kMaxTreeDepth) {
    fail(span, say<msg::expression_nested_too_deeply>(kMaxTreeDepth));
  }
}

Term make_expr(Expr e, int depth) {
  check_depth(depth, e.span);
  Term t;
  t.expr = std::move(e);
  t.depth = depth;
  return t;
}

Term make_formula(Formula f, int depth) {
  check_depth(depth, f.span);
  Term t;
  t.formula = std::move(f);
  t.depth = depth;
  return t;
}

Expr take_expr(Term&& t, const char* context) {
  if (t.expr) return std::move(*t.expr);
  fail(t.formula->span, say<msg::formula_cannot_used_expected>(context));
}

Formula take_formula(Term&& t) {
  if (t.formula) return std::move(*t.formula);
  Formula f;
  f.kind = Formula::Kind::atom;
  f.span = t.expr->span;
  f.atom = std::move(*t.expr);
  return f;
}

double parse_number(const Node& n) {
  std::string_view text = n.string_view();
  double value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) {
    fail(span_of(n), say<msg::number_out_range>(text));
  }
  return value;
}

std::int64_t parse_integer(const Node& n) {
  std::string_view text = n.string_view();
  std::int64_t value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) {
    fail(span_of(n), say<msg::integer_out_range>(text));
  }
  return value;
}

class Converter {
 public:
  Term term(const Node& n);

  Expr expr(const Node& n, const char* context = "here") { return take_expr(term(n), context); }
  Formula formula(const Node& n) { return take_formula(term(n)); }

 private:
  unsigned nesting_ = 0;

  Term chain_left(const Node& n, Formula::Kind kind);
  Term chain_right_implies(const Node& n);
  Term until_chain(const Node& n);
  Term unary_formula(const Node& n);
  Term comparison(const Node& n);
  Term additive(const Node& n);
  Term multiplicative(const Node& n);
  Term signed_power(const Node& n);
  Term power(const Node& n);
  Term name_ref(const Node& n);
  Term vector(const Node& n);
  Term piecewise(const Node& n);
  ast::Interval interval(const Node& n);
};

ast::Interval Converter::interval(const Node& n) {
  ast::Interval iv;
  iv.span = span_of(n);
  iv.lo = expr(*n.children.at(0), "as an interval bound");
  const Node& hi = *n.children.at(1);
  if (hi.is_type<r::inf_bound>()) {  // [a, inf): +inf, positioned at `inf`
    iv.hi.kind = ast::Expr::Kind::number;
    iv.hi.number = std::numeric_limits<double>::infinity();
    iv.hi.span = span_of(hi);
  } else {
    iv.hi = expr(hi, "as an interval bound");
  }
  return iv;
}

/// Nodes that are only their child when they have one (a chain without
/// operators, a paren): skipped in a loop, so that each bracket level costs a
/// few stack frames, not one per precedence level.
bool is_passthrough(const Node& n) {
  if (n.children.size() != 1) return false;
  return is_any<r::implies_chain, r::formula, r::expect_formula, r::vector_element, r::expect_vector_element,
                r::or_chain, r::expect_or_chain, r::and_chain, r::expect_and_chain, r::until_chain,
                r::expect_until_chain, r::unary_formula, r::expect_unary_formula, r::comparison, r::expect_operand,
                r::additive, r::expect_expr, r::expect_set, r::output_time, r::expect_output_time, r::output_step,
                r::expect_output_step, r::multiplicative, r::expect_multiplicative, r::signed_power, r::expect_signed_power,
                r::exponent_operand, r::power, r::expect_primary, r::paren>(n);
}

Term Converter::term(const Node& node) {
  const Node* p = &node;
  while (is_passthrough(*p)) p = p->children.front().get();
  const Node& n = *p;
  if (is_any<r::implies_chain, r::formula, r::expect_formula, r::vector_element, r::expect_vector_element>(n)) {
    return chain_right_implies(n);
  }
  if (is_any<r::or_chain, r::expect_or_chain>(n)) return chain_left(n, Formula::Kind::or_);
  if (is_any<r::and_chain, r::expect_and_chain>(n)) return chain_left(n, Formula::Kind::and_);
  if (is_any<r::until_chain, r::expect_until_chain>(n)) return until_chain(n);
  if (is_any<r::unary_formula, r::expect_unary_formula>(n)) return unary_formula(n);
  if (is_any<r::comparison, r::expect_operand>(n)) return comparison(n);
  if (is_any<r::additive, r::expect_expr, r::expect_set, r::output_time, r::expect_output_time, r::output_step,
             r::expect_output_step>(n)) {
    return additive(n);
  }
  if (is_any<r::multiplicative, r::expect_multiplicative>(n)) return multiplicative(n);
  if (is_any<r::signed_power, r::expect_signed_power, r::exponent_operand>(n)) return signed_power(n);
  if (n.is_type<r::power>()) return power(n);
  if (is_any<r::number, r::expect_number>(n)) {
    Expr e;
    e.kind = Expr::Kind::number;
    e.span = span_of(n);
    e.number = parse_number(n);
    return make_expr(std::move(e), 1);
  }
  if (is_any<r::true_literal, r::false_literal>(n)) {
    Formula f;
    f.kind = Formula::Kind::constant;
    f.span = span_of(n);
    f.value = n.is_type<r::true_literal>();
    return make_formula(std::move(f), 1);
  }
  if (n.is_type<r::expect_primary>()) return term(*n.children.at(0));
  if (n.is_type<r::paren>()) {
    // Parentheses are dropped; what is inside keeps its own span.
    return term(*n.children.at(0));
  }
  if (n.is_type<r::name_ref>()) return name_ref(n);
  if (n.is_type<r::vector_literal>()) return vector(n);
  if (n.is_type<r::piecewise>()) return piecewise(n);
  fail(span_of(n), say<msg::internal_error_unexpected_parse>(n.type));
}

// implies_chain: or (-> or)*, right-associative.
Term Converter::chain_right_implies(const Node& n) {
  const auto& c = n.children;
  if (c.size() == 1) return term(*c[0]);
  Term acc = term(*c.back());
  for (std::size_t i = c.size() - 1; i >= 2; i -= 2) {
    Term lhs = term(*c[i - 2]);
    int depth = std::max(lhs.depth, acc.depth) + 1;
    Formula f;
    f.kind = Formula::Kind::implies;
    f.op_span = span_of(*c[i - 1]);
    f.span = SourceSpan::merge(lhs.span(), acc.span());
    f.args.push_back(take_formula(std::move(lhs)));
    f.args.push_back(take_formula(std::move(acc)));
    acc = make_formula(std::move(f), depth);
  }
  return acc;
}

// or_chain / and_chain: x (op x)*, left-associative.
Term Converter::chain_left(const Node& n, Formula::Kind kind) {
  const auto& c = n.children;
  Term acc = term(*c[0]);
  for (std::size_t i = 1; i + 1 < c.size(); i += 2) {
    Term rhs = term(*c[i + 1]);
    int depth = std::max(acc.depth, rhs.depth) + 1;
    Formula f;
    f.kind = kind;
    f.op_span = span_of(*c[i]);
    f.span = SourceSpan::merge(acc.span(), rhs.span());
    f.args.push_back(take_formula(std::move(acc)));
    f.args.push_back(take_formula(std::move(rhs)));
    acc = make_formula(std::move(f), depth);
  }
  return acc;
}

// until_chain: unary (binary_temporal unary)*, right-associative:
// a U b R c = a U (b R c).
Term Converter::until_chain(const Node& n) {
  const auto& c = n.children;
  if (c.size() == 1) return term(*c[0]);
  Term acc = term(*c.back());
  for (std::size_t i = c.size() - 1; i >= 2; i -= 2) {
    const Node& op = *c[i - 1];  // binary_temporal: (until_op | release_op) interval
    Term lhs = term(*c[i - 2]);
    int depth = std::max(lhs.depth, acc.depth) + 1;
    Formula f;
    f.kind = op.children.at(0)->is_type<r::until_op>() ? Formula::Kind::until : Formula::Kind::release;
    f.op_span = span_of(*op.children[0]);
    f.interval = interval(*op.children.at(1));
    f.span = SourceSpan::merge(lhs.span(), acc.span());
    f.args.push_back(take_formula(std::move(lhs)));
    f.args.push_back(take_formula(std::move(acc)));
    acc = make_formula(std::move(f), depth);
  }
  return acc;
}

// unary_formula: prefix* operand; prefixes apply right to left.
Term Converter::unary_formula(const Node& n) {
  const auto& c = n.children;
  Term acc = term(*c.back());
  for (std::size_t k = c.size() - 1; k-- > 0;) {
    const Node& p = *c[k];
    Formula f;
    f.span = SourceSpan::merge(span_of(p), acc.span());
    if (p.is_type<r::not_op>()) {
      f.kind = Formula::Kind::not_;
      f.op_span = span_of(p);
    } else {  // temporal_prefix: (eventually_op | always_op) interval
      f.kind = p.children.at(0)->is_type<r::eventually_op>() ? Formula::Kind::eventually : Formula::Kind::always;
      f.op_span = span_of(*p.children[0]);
      f.interval = interval(*p.children.at(1));
    }
    int depth = acc.depth + 1;
    f.args.push_back(take_formula(std::move(acc)));
    acc = make_formula(std::move(f), depth);
  }
  return acc;
}

ast::CompareOp compare_op(std::string_view s) {
  if (s == "<") return ast::CompareOp::lt;
  if (s == "<=") return ast::CompareOp::le;
  if (s == ">") return ast::CompareOp::gt;
  return ast::CompareOp::ge;
}

Term Converter::comparison(const Node& n) {
  const auto& c = n.children;
  if (c.size() == 1) return term(*c[0]);
  Term lhs = term(*c[0]);
  Term rhs = term(*c[2]);
  int depth = std::max(lhs.depth, rhs.depth) + 1;
  Expr e;
  e.kind = Expr::Kind::compare;
  e.compare_op = compare_op(c[1]->string_view());
  e.name_span = span_of(*c[1]);
  e.span = SourceSpan::merge(lhs.span(), rhs.span());
  e.args.push_back(take_expr(std::move(lhs), "on the left of a comparison"));
  e.args.push_back(take_expr(std::move(rhs), "on the right of a comparison"));
  return make_expr(std::move(e), depth);
}

Term binary(Term lhs, Term rhs, ast::BinaryOp op, const SourceSpan& op_span) {
  int depth = std::max(lhs.depth, rhs.depth) + 1;
  Expr e;
  e.kind = Expr::Kind::binary;
  e.binary_op = op;
  e.name_span = op_span;
  e.span = SourceSpan::merge(lhs.span(), rhs.span());
  e.args.push_back(take_expr(std::move(lhs), "as an operand of arithmetic"));
  e.args.push_back(take_expr(std::move(rhs), "as an operand of arithmetic"));
  return make_expr(std::move(e), depth);
}

Term Converter::additive(const Node& n) {
  const auto& c = n.children;
  Term acc = term(*c[0]);
  for (std::size_t i = 1; i + 1 < c.size(); i += 2) {
    auto op = c[i]->string_view() == "+" ? ast::BinaryOp::add : ast::BinaryOp::sub;
    acc = binary(std::move(acc), term(*c[i + 1]), op, span_of(*c[i]));
  }
  return acc;
}

Term Converter::multiplicative(const Node& n) {
  const auto& c = n.children;
  Term acc = term(*c[0]);
  for (std::size_t i = 1; i + 1 < c.size(); i += 2) {
    auto op = c[i]->string_view() == "*" ? ast::BinaryOp::mul : ast::BinaryOp::div;
    acc = binary(std::move(acc), term(*c[i + 1]), op, span_of(*c[i]));
  }
  return acc;
}

// minus* operand: -(-(x)).
Term Converter::signed_power(const Node& n) {
  const auto& c = n.children;
  Term acc = term(*c.back());
  for (std::size_t k = c.size() - 1; k-- > 0;) {
    int depth = acc.depth + 1;
    Expr e;
    e.kind = Expr::Kind::unary;
    e.unary_op = ast::UnaryOp::neg;
    e.name_span = span_of(*c[k]);
    e.span = SourceSpan::merge(span_of(*c[k]), acc.span());
    e.args.push_back(take_expr(std::move(acc), "after unary '-'"));
    acc = make_expr(std::move(e), depth);
  }
  return acc;
}

// primary (^ exponent_operand)*, right-associative, with the minus signs of
// an exponent applying to the rest of the chain: a^-b^c = a^(-(b^c)).
Term Converter::power(const Node& n) {
  const auto& c = n.children;
  if (c.size() == 1) return term(*c[0]);
  auto negate = [](Term t, const Node& sign) {
    int depth = t.depth + 1;
    Expr e;
    e.kind = Expr::Kind::unary;
    e.unary_op = ast::UnaryOp::neg;
    e.name_span = span_of(sign);
    e.span = SourceSpan::merge(span_of(sign), t.span());
    e.args.push_back(take_expr(std::move(t), "after unary '-'"));
    return make_expr(std::move(e), depth);
  };
  // c = P0 ^ E1 ^ ... ^ En, each Ek = minus* Pk.
  std::optional<Term> acc;
  for (std::size_t i = c.size() - 1; i >= 2; i -= 2) {
    const Node& operand = *c[i];
    Term base = term(*operand.children.back());
    Term value = acc ? binary(std::move(base), std::move(*acc), ast::BinaryOp::pow, span_of(*c[i + 1]))
                     : std::move(base);
    for (std::size_t k = operand.children.size() - 1; k-- > 0;) value = negate(std::move(value), *operand.children[k]);
    acc = std::move(value);
  }
  return binary(term(*c[0]), std::move(*acc), ast::BinaryOp::pow, span_of(*c[1]));
}

Term Converter::name_ref(const Node& n) {
  const auto& c = n.children;
  Expr e;
  e.span = span_of(n);
  e.name = c.at(0)->string();
  e.name_span = span_of(*c[0]);
  int depth = 1;
  if (c.size() == 1) {
    e.kind = Expr::Kind::name;
    return make_expr(std::move(e), depth);
  }
  if (++nesting_ > kMaxNesting) fail(e.span, say<msg::nesting_too_deep_in_expression>());
  const Node& tail = *c[1];
  if (tail.is_type<r::index_arg>()) {
    e.kind = Expr::Kind::index;
    Term idx = term(*tail.children.at(0));
    depth = idx.depth + 1;
    e.args.push_back(take_expr(std::move(idx), "as an index"));
  } else {  // call_args: call_arg*
    e.kind = Expr::Kind::call;
    for (const auto& arg : tail.children) {
      std::string arg_name;
      const Node* value = arg->children.at(0).get();
      if (arg->children.size() == 2) {
        arg_name = arg->children[0]->string();
        value = arg->children[1].get();
      }
      Term t = term(*value);
      depth = std::max(depth, t.depth + 1);
      e.args.push_back(take_expr(std::move(t), "as a function argument"));
      e.arg_names.push_back(std::move(arg_name));
    }
  }
  --nesting_;
  return make_expr(std::move(e), depth);
}

Term Converter::vector(const Node& n) {
  Expr e;
  e.kind = Expr::Kind::vector;
  e.span = span_of(n);
  int depth = 1;
  for (const auto& el : n.children) {
    Term t = term(*el);
    depth = std::max(depth, t.depth + 1);
    e.args.push_back(take_expr(std::move(t), "as a vector element"));
  }
  return make_expr(std::move(e), depth);
}

// piecewise { value on [lo, hi) ... }
Term Converter::piecewise(const Node& n) {
  Expr e;
  e.kind = Expr::Kind::piecewise;
  e.span = span_of(n);
  int depth = 1;
  for (const auto& p : n.children) {
    // piece: additive expect_range_open expect_expr expect_expr expect_range_close
    const auto& pc = p->children;
    ast::Piece piece;
    piece.span = span_of(*p);
    Term value = term(*pc.at(0));
    depth = std::max(depth, value.depth + 1);
    piece.value = take_expr(std::move(value), "as a piece's value");
    piece.lo_closed = pc.at(1)->string_view() == "[";
    piece.lo = expr(*pc.at(2), "as a piece's bound");
    piece.hi = expr(*pc.at(3), "as a piece's bound");
    piece.hi_closed = pc.at(4)->string_view() == "]";
    e.pieces.push_back(std::move(piece));
  }
  return make_expr(std::move(e), depth);
}

// ---- statements

const ast::Expr* find_arg(const Expr& call, std::string_view name, std::size_t position) {
  bool any_named = std::any_of(call.arg_names.begin(), call.arg_names.end(), [](const std::string& s) { return !s.empty(); });
  if (any_named) {
    for (std::size_t i = 0; i < call.args.size(); ++i) {
      if (call.arg_names[i] == name) return &call.args[i];
    }
    return nullptr;
  }
  return position < call.args.size() ? &call.args[position] : nullptr;
}

ast::InputSet input_set(Expr e) {
  ast::InputSet set;
  set.span = e.span;
  if (e.kind == Expr::Kind::vector) {
    if (e.args.size() != 2) {
      fail(e.span, say<msg::interval_set_has_two>(e.args.size()));
    }
    set.kind = ast::InputSet::Kind::interval;
    set.lo = std::move(e.args[0]);
    set.hi = std::move(e.args[1]);
    return set;
  }
  if (e.kind == Expr::Kind::call && (e.name == "box" || e.name == "ball")) {
    bool box = e.name == "box";
    const char* first = box ? "lo" : "center";
    const char* second = box ? "hi" : "radius";
    for (std::size_t i = 0; i < e.args.size(); ++i) {
      const std::string& an = e.arg_names[i];
      if (!an.empty() && an != first && an != second) {
        fail(e.args[i].span, no_such_argument(e.name, an));
      }
    }
    const Expr* a = find_arg(e, first, 0);
    const Expr* b = find_arg(e, second, 1);
    if (e.args.size() != 2 || a == nullptr || b == nullptr) {
      fail(e.span, two_arguments_expected(e.name));
    }
    set.kind = box ? ast::InputSet::Kind::box : ast::InputSet::Kind::ball;
    (box ? set.lo : set.center) = *a;
    (box ? set.hi : set.radius) = *b;
    return set;
  }
  fail(e.span, grammar::error_message<grammar::rules::expect_set>);
}

ast::StateAxis state_axis(Converter& cv, const Node& n) {
  const auto& c = n.children;  // decl_name expect_bounds expect_integer periodic_flag?
  ast::StateAxis axis;
  axis.span = span_of(n);
  axis.name = c.at(0)->string();
  axis.name_span = span_of(*c[0]);
  axis.lo = cv.expr(*c.at(1)->children.at(0), "as a bound");
  axis.hi = cv.expr(*c.at(1)->children.at(1), "as a bound");
  axis.nodes = parse_integer(*c.at(2));
  axis.nodes_span = span_of(*c[2]);
  axis.periodic = c.size() > 3;
  return axis;
}

ast::Param param(Converter& cv, const Node& n) {
  const auto& c = n.children;  // decl_name param_list? expect_formula
  ast::Param p;
  p.span = span_of(n);
  p.name = c.at(0)->string();
  p.name_span = span_of(*c[0]);
  if (c.size() == 3) {
    for (const auto& arg : c[1]->children) {
      p.params.push_back(arg->string());
      p.param_spans.push_back(span_of(*arg));
    }
  }
  p.value = cv.expr(*c.back(), "as a parameter's value");
  return p;
}

ast::Input input(Converter& cv, const Node& n, ast::InputRole role) {
  const auto& c = n.children;  // expect_decl_name input_size? expect_set
  ast::Input in;
  in.role = role;
  in.span = span_of(n);
  in.name = c.at(0)->string();
  in.name_span = span_of(*c[0]);
  if (c.size() == 3) {
    const Node& size = *c[1]->children.at(0);
    in.size = parse_integer(size);
    in.size_span = span_of(size);
  }
  in.set = input_set(cv.expr(*c.back(), "as a set"));
  return in;
}

ast::System system(Converter& cv, const Node& n) {
  ast::System sys;
  sys.span = span_of(n);
  sys.name = n.children.at(0)->string();
  sys.name_span = span_of(*n.children[0]);
  for (std::size_t i = 1; i < n.children.size(); ++i) {
    const Node& item = *n.children[i];
    if (item.is_type<r::state_block>()) {
      for (const auto& axis : item.children) sys.states.push_back(state_axis(cv, *axis));
    } else if (item.is_type<r::param_stmt>()) {
      for (const auto& def : item.children) sys.params.push_back(param(cv, *def));
    } else if (item.is_type<r::control_decl>()) {
      sys.inputs.push_back(input(cv, item, ast::InputRole::control));
    } else if (item.is_type<r::disturbance_decl>()) {
      sys.inputs.push_back(input(cv, item, ast::InputRole::disturbance));
    } else {  // dynamics_block
      for (const auto& eq : item.children) {
        ast::Equation e;
        e.span = span_of(*eq);
        e.state = eq->children.at(0)->string();
        e.state_span = span_of(*eq->children[0]);
        e.rhs = cv.expr(*eq->children.at(1), "on the right of a dynamics equation");
        sys.dynamics.push_back(std::move(e));
      }
    }
  }
  return sys;
}

ast::Definition definition(Converter& cv, const Node& n, const char* what) {
  ast::Definition d;
  d.span = span_of(n);
  d.name = n.children.at(0)->string();
  d.name_span = span_of(*n.children[0]);
  d.value = cv.expr(*n.children.at(1), what);
  return d;
}

std::string unquote(std::string_view s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return std::string(s);
}

ast::Solve solve(Converter& cv, const Node& n) {
  ast::Solve s;
  s.span = span_of(n);
  for (const auto& item_ptr : n.children) {
    const Node& item = *item_ptr;
    const auto& c = item.children;
    if (item.is_type<r::solve_target>()) {
      s.spec = item.string();
      s.spec_span = span_of(item);
    } else if (item.is_type<r::scheme_item>()) {
      s.scheme = c.at(0)->string();
      s.scheme_span = span_of(*c[0]);
      for (std::size_t i = 1; i < c.size(); ++i) {
        if (c[i]->is_type<r::integrator>()) {
          s.integrator = c[i]->string();
          s.integrator_span = span_of(*c[i]);
        } else {  // cfl_item
          s.cfl = parse_number(*c[i]->children.at(0));
          s.cfl_span = span_of(*c[i]->children[0]);
        }
      }
    } else if (item.is_type<r::cfl_item>()) {
      s.cfl = parse_number(*c.at(0));
      s.cfl_span = span_of(*c[0]);
    } else if (item.is_type<r::output_item>()) {
      ast::Output out;
      out.span = span_of(item);
      const Node& path = *c.at(0);  // expect_string: '"' string_body '"'
      out.path = path.children.empty() ? std::string() : path.children[0]->string();
      out.path_span = span_of(path);
      if (c.size() > 1 && c[1]->is_type<r::output_every>()) {
        out.every = cv.expr(*c[1]->children.at(0), "as the time between snapshots");
      } else if (c.size() > 1) {
        for (const auto& t : c[1]->children) out.times.push_back(cv.expr(*t, "as an output time"));
      }
      s.outputs.push_back(std::move(out));
    } else {  // setting_item
      ast::Setting set;
      set.span = span_of(item);
      set.key = c.at(0)->string();
      set.key_span = span_of(*c[0]);
      set.value = unquote(c.at(1)->string_view());
      set.value_span = span_of(*c[1]);
      s.settings.push_back(std::move(set));
    }
  }
  return s;
}

}  // namespace

void AstBuilder::statement(const Node& n) {
  Converter cv;
  if (n.is_type<r::system_stmt>()) {
    ast::System sys = system(cv, n);
    if (out_.system) {
      fail(sys.name_span, say<msg::spec_file_describes_one>(out_.system->name, out_.system->span.line));
    }
    out_.system = std::move(sys);
  } else if (n.is_type<r::let_stmt>()) {
    out_.lets.push_back(definition(cv, n, "as the value of 'let'"));
  } else if (n.is_type<r::pred_stmt>()) {
    out_.preds.push_back(definition(cv, n, "as a predicate (a pred is real-valued, > 0 where it holds)"));
  } else if (n.is_type<r::spec_stmt>()) {
    ast::Spec s;
    s.span = span_of(n);
    s.name = n.children.at(0)->string();
    s.name_span = span_of(*n.children[0]);
    s.formula = cv.formula(*n.children.at(1));
    out_.specs.push_back(std::move(s));
  } else if (n.is_type<r::solve_stmt>()) {
    out_.solves.push_back(solve(cv, n));
  } else {
    fail(span_of(n), say<msg::internal_error_unexpected_statement>(n.type));
  }
}

ast::Formula AstBuilder::formula(const Node& n) {
  Converter cv;
  return cv.formula(n);
}

ast::Expr AstBuilder::expr(const Node& n) {
  Converter cv;
  return cv.expr(n);
}

}  // namespace hjc::grammar::detail
