#pragma once
// Internal to grammar/: which grammar rules become parse-tree nodes, and the
// builder that turns those nodes into the AST (build_ast.cpp).
//
// parse.cpp runs the grammar one statement at a time and hands each
// statement's tree to AstBuilder. The builder rejects what the grammar
// accepts but the AST cannot represent (a formula used as a number, a set
// that is neither box, ball nor interval, too deep a tree) by throwing
// BuildError, which parse.cpp turns into a Diagnostic.

#include "grammar/ast.hpp"
#include "grammar/rules.hpp"
#include "grammar/source.hpp"

#include <tao/pegtl/contrib/parse_tree.hpp>

#include <string>

namespace hjc::grammar::detail {

using Node = tao::pegtl::parse_tree::node;

// Note: every rule with an error message (errors.hpp) that has selected rules
// below it must itself be selected: parse_tree skips the control's failure()
// of unselected inner rules, and with it must_if's raise.

/// Deepest AST allowed (operator chains count: `!!!!x` is 5 deep).
inline constexpr int kMaxTreeDepth = 256;
/// Deepest bracket nesting allowed ((, [, calls, piecewise).
inline constexpr std::size_t kMaxNesting = 100;

struct BuildError {
  SourceSpan span;
  std::string message;
};

namespace r = rules;
namespace pt = tao::pegtl::parse_tree;

// clang-format off
template <typename Rule>
using selector = pt::selector<Rule, pt::store_content::on<
    r::number, r::expect_number, r::integer, r::expect_integer, r::true_literal, r::false_literal,
    r::string_body, r::decl_name, r::expect_decl_name, r::var_name, r::arg_name, r::param_name,
    r::expect_param_name, r::paren, r::vector_literal, r::vector_element, r::expect_vector_element,
    r::call_arg, r::expect_call_arg, r::call_args, r::index_arg, r::name_ref,
    r::expect_range_open, r::expect_range_close, r::piece, r::piecewise,
    r::expect_primary, r::expect_string, r::minus, r::pow_op, r::exponent_operand, r::power, r::signed_power, r::expect_signed_power,
    r::mul_op, r::multiplicative, r::expect_multiplicative, r::add_op, r::additive, r::expect_expr,
    r::expect_set, r::output_time, r::expect_output_time, r::output_step, r::expect_output_step,
    r::cmp_op, r::comparison, r::expect_operand,
    r::interval, r::expect_interval, r::inf_bound, r::not_op, r::eventually_op, r::always_op, r::temporal_prefix,
    r::unary_formula, r::expect_unary_formula, r::until_op, r::release_op, r::binary_temporal,
    r::until_chain, r::expect_until_chain, r::and_op, r::and_chain, r::expect_and_chain,
    r::or_op, r::or_chain, r::expect_or_chain, r::implies_op, r::implies_chain, r::formula,
    r::expect_formula,
    r::expect_bounds, r::periodic_flag, r::state_axis, r::state_block, r::param_list, r::param_def,
    r::expect_param_def, r::param_stmt, r::input_size, r::control_decl, r::disturbance_decl,
    r::equation, r::dynamics_block, r::system_stmt, r::let_stmt, r::pred_stmt, r::spec_stmt,
    r::expect_scheme_name, r::integrator, r::cfl_item, r::scheme_item, r::output_item,
    r::output_times, r::output_every, r::setting_key, r::expect_setting_value, r::setting_item, r::solve_target,
    r::solve_stmt>>;
// clang-format on

/// Turns statement trees into AST nodes, appending to one SpecFile.
class AstBuilder {
 public:
  explicit AstBuilder(ast::SpecFile& out) : out_(out) {}

  /// `node` is a system_stmt, let_stmt, pred_stmt, spec_stmt or solve_stmt.
  void statement(const Node& node);
  /// Any formula-or-expression node -> Formula (expressions become atoms).
  ast::Formula formula(const Node& node);
  /// Any formula-or-expression node -> Expr (a formula is an error).
  ast::Expr expr(const Node& node);

 private:
  ast::SpecFile& out_;
};

SourceSpan span_of(const Node& node);

}  // namespace hjc::grammar::detail
