#pragma once
// Error messages of the grammar, keyed by rule, and the control that raises
// them (PEGTL must_if: a rule with a message is a "must" — when it fails, the
// parse stops with that message at the position where it was expected).
//
// Messages say what was expected there; err_* messages say why a recognised
// construct is rejected. Every expect_* and err_* rule of rules.hpp has one
// (must_if's RequireMessage turns a missing one into a compile error).

#include "grammar/rules.hpp"

#include <tao/pegtl.hpp>

namespace hjc::grammar {

template <typename Rule>
inline constexpr const char* error_message = nullptr;

// clang-format off
#define HJC_ERROR(rule, text) template <> inline constexpr const char* error_message<rules::rule> = text

HJC_ERROR(err_once, "past-time operator 'once' is not supported: hjc compiles future-time bounded STL (use F[a,b])");
HJC_ERROR(err_historically, "past-time operator 'historically' is not supported: hjc compiles future-time bounded STL (use G[a,b])");
HJC_ERROR(err_since, "past-time operator 'since' is not supported: hjc compiles future-time bounded STL (use U[a,b])");
HJC_ERROR(err_next, "'next' (X) is not supported: it has no meaning in continuous time; use F[a,b] or G[a,b]");
HJC_ERROR(err_prev, "past-time operator 'prev' is not supported: hjc compiles future-time bounded STL");
HJC_ERROR(err_rise_fall, "edge operators 'rise' and 'fall' are not supported: they are not robust in continuous time");
HJC_ERROR(err_half_open, "temporal intervals are closed: expected ']' (write [a, b]; only an unbounded one is written half-open, [a, inf))");
HJC_ERROR(err_equality, "equality is not a robust predicate: compare with <, <=, > or >= (e.g. 'abs(x - 1) < 0.1' instead of 'x == 1')");
HJC_ERROR(err_iff, "'<->' (equivalence) is not supported: write (a -> b) & (b -> a)");
HJC_ERROR(err_chained_comparison, "chained comparisons are not supported: write (a < x) & (x < b)");
HJC_ERROR(err_expected_statement, "expected a statement: 'system', 'let', 'pred', 'spec' or 'solve'");

HJC_ERROR(err_unterminated_comment, "unterminated comment: expected '*/' closing this '/*'");
HJC_ERROR(err_unterminated_string, "unterminated string: expected a closing '\"' on the same line");
HJC_ERROR(expect_formula, "expected an expression or formula");
HJC_ERROR(expect_expr, "expected an arithmetic expression");
HJC_ERROR(expect_rparen, "expected ')'");
HJC_ERROR(expect_rbracket, "expected ']'");
HJC_ERROR(expect_vector_element, "expected a vector element after ','");
HJC_ERROR(expect_call_arg, "expected a function argument after ','");
HJC_ERROR(expect_call_close, "expected ',' or ')' in the argument list");
HJC_ERROR(expect_index_close, "expected ']' closing the index");
HJC_ERROR(expect_range_open, "expected '[' or '(' opening the piece's range (e.g. '1 on [0, 2)')");
HJC_ERROR(expect_range_close, "expected ']' or ')' closing the piece's range");
HJC_ERROR(expect_bound_sep, "expected ',' or ':' between the two bounds");
HJC_ERROR(expect_on, "expected 'on' and a range after the piece's value (e.g. '1 on [0, 2)')");
HJC_ERROR(expect_lbrace, "expected '{'");
HJC_ERROR(expect_piecewise_close, "expected a piece 'value on [a, b)' or '}' closing 'piecewise'");
HJC_ERROR(expect_primary, "expected a number, a name or a parenthesised expression");
HJC_ERROR(expect_signed_power, "expected an operand after '*' or '/'");
HJC_ERROR(expect_multiplicative, "expected an operand after '+' or '-'");
HJC_ERROR(expect_interval_close, "expected ']' closing the interval");
HJC_ERROR(expect_unbounded_close, "expected ')' closing the unbounded interval [a, inf)");
HJC_ERROR(expect_interval, "expected a time interval '[a, b]' or '[a, inf)' after the temporal operator");
HJC_ERROR(expect_operand, "expected a formula after the prefix operator");
HJC_ERROR(expect_unary_formula, "expected a formula after the binary temporal operator");
HJC_ERROR(expect_until_chain, "expected a formula after '&'");
HJC_ERROR(expect_and_chain, "expected a formula after '|'");
HJC_ERROR(expect_or_chain, "expected a formula after '->'");
HJC_ERROR(expect_decl_name, "expected a name");
HJC_ERROR(expect_in, "expected 'in' after the name");
HJC_ERROR(expect_nodes, "expected 'nodes' and a node count after the bounds (e.g. 'x in [-1, 1] nodes 101')");
HJC_ERROR(expect_integer, "expected an integer");
HJC_ERROR(expect_bounds, "expected bounds '[lo, hi]'");
HJC_ERROR(expect_state_close, "expected a state axis 'name in [lo, hi] nodes n' or '}' closing 'state'");
HJC_ERROR(expect_param_name, "expected a parameter name");
HJC_ERROR(expect_equals, "expected '='");
HJC_ERROR(expect_param_def, "expected a parameter definition 'name = value' after 'param' or ','");
HJC_ERROR(expect_set, "expected a set: box(lo, hi), ball(center, radius) or an interval [lo, hi]");
HJC_ERROR(expect_prime, "expected ' after the state name (dynamics are written x' = expr)");
HJC_ERROR(expect_dynamics_close, "expected an equation x' = expr or '}' closing 'dynamics'");
HJC_ERROR(expect_system_close, "expected 'state', 'param', 'control', 'disturbance', 'dynamics' or '}' closing the system");
HJC_ERROR(expect_scheme_name, "expected a spatial scheme name (e.g. weno5, eno3, upwind1)");
HJC_ERROR(expect_number, "expected a number");
HJC_ERROR(expect_string, "expected a file name in double quotes");
HJC_ERROR(expect_output_time, "expected an output time");
HJC_ERROR(expect_output_step, "expected the time between snapshots after 'every' (e.g. every 0.1)");
HJC_ERROR(expect_setting_value, "expected a value for the setting");
HJC_ERROR(expect_end, "expected an operator or the end of the input");
HJC_ERROR(expect_solve_close, "expected 'scheme', 'cfl', 'output', a setting 'key value', or '}' closing 'solve'");

#undef HJC_ERROR
// clang-format on

/// The message table in the form must_if wants.
struct error_table {
  template <typename Rule>
  static constexpr const char* message = error_message<Rule>;
};

/// The control every hjc parse runs with.
template <typename Rule>
using control = tao::pegtl::must_if<error_table>::control<Rule>;

}  // namespace hjc::grammar
