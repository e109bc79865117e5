#pragma once
// The PEGTL grammar of the spec language (see docs/language.md).
//
// One grammar for arithmetic and formulas, by precedence from loose to tight:
//   implies (->, right-assoc)  <  or (|)  <  and (&)  <  until/release
//   (U/R, right-assoc)  <  prefix (! G F)  <  comparison (< <= > >=, not
//   chained)  <  + -  <  * /  <  unary -  <  ^ (right-assoc)  <  call,
//   index, primary.
// Which nodes are formulas and which arithmetic is decided afterwards, when
// the parse tree becomes an AST (build_ast.cpp), so `((0 + 0) + 0) >= 0`
// and `(a | b)` both parse without backtracking.
//
// Chains (a + b + c, !!!a, a U b U c) are flat repetitions here; the only
// recursion is through brackets (`primary`), whose depth is limited by the
// nesting guard in parse.cpp, so no input can overflow the stack.
//
// Rules named expect_* are "musts": errors.hpp gives each a message, and the
// must_if control raises it when the rule fails. They appear only where the
// construct is already committed. Rules named err_* are raised on purpose, to
// reject a recognised construct hjc does not support with a message saying so.

#include <tao/pegtl.hpp>

namespace hjc::grammar::rules {

using namespace tao::pegtl;  // NOLINT: the grammar is written in PEGTL's vocabulary

// clang-format off

// ---- reasons for rejecting recognised constructs (raised, never matched)
struct err_once : failure {};
struct err_historically : failure {};
struct err_since : failure {};
struct err_next : failure {};
struct err_prev : failure {};
struct err_rise_fall : failure {};
struct err_half_open : failure {};
struct err_equality : failure {};
struct err_iff : failure {};
struct err_chained_comparison : failure {};
struct err_expected_statement : failure {};

// ---- white space and comments; a newline is ordinary white space
struct line_comment : seq< sor< one< '#' >, string< '/', '/' > >, until< eolf > > {};
struct err_unterminated_comment : failure {};
struct block_comment : sor< seq< string< '/', '*' >, until< string< '*', '/' > > >,
                            seq< at< string< '/', '*' > >, raise< err_unterminated_comment > > > {};
struct ws_item : sor< plus< space >, line_comment, block_comment > {};
struct ws : star< ws_item > {};
/// between the items of a block: white space and any number of ';'
struct sep : star< sor< ws_item, one< ';' > > > {};

// ---- keywords
struct ident_first : ranges< 'a', 'z', 'A', 'Z', '_' > {};
struct ident_other : ranges< 'a', 'z', 'A', 'Z', '0', '9', '_' > {};
struct identifier : seq< ident_first, star< ident_other > > {};

template< char... Cs >
struct kw : seq< string< Cs... >, not_at< ident_other > > {};

struct kw_system : kw< 's','y','s','t','e','m' > {};
struct kw_state : kw< 's','t','a','t','e' > {};
struct kw_param : kw< 'p','a','r','a','m' > {};
struct kw_control : kw< 'c','o','n','t','r','o','l' > {};
struct kw_disturbance : kw< 'd','i','s','t','u','r','b','a','n','c','e' > {};
struct kw_dynamics : kw< 'd','y','n','a','m','i','c','s' > {};
struct kw_let : kw< 'l','e','t' > {};
struct kw_pred : kw< 'p','r','e','d' > {};
struct kw_spec : kw< 's','p','e','c' > {};
struct kw_solve : kw< 's','o','l','v','e' > {};
struct kw_in : kw< 'i','n' > {};
struct kw_nodes : kw< 'n','o','d','e','s' > {};
struct kw_periodic : kw< 'p','e','r','i','o','d','i','c' > {};
struct kw_piecewise : kw< 'p','i','e','c','e','w','i','s','e' > {};
struct kw_on : kw< 'o','n' > {};
struct kw_true : kw< 't','r','u','e' > {};
struct kw_false : kw< 'f','a','l','s','e' > {};
struct kw_not : kw< 'n','o','t' > {};
struct kw_and : kw< 'a','n','d' > {};
struct kw_or : kw< 'o','r' > {};
struct kw_implies : kw< 'i','m','p','l','i','e','s' > {};
struct kw_always : kw< 'a','l','w','a','y','s' > {};
struct kw_eventually : kw< 'e','v','e','n','t','u','a','l','l','y' > {};
struct kw_until : kw< 'u','n','t','i','l' > {};
struct kw_release : kw< 'r','e','l','e','a','s','e' > {};
struct kw_G : kw< 'G' > {};
struct kw_F : kw< 'F' > {};
struct kw_U : kw< 'U' > {};
struct kw_R : kw< 'R' > {};
struct kw_X : kw< 'X' > {};
struct kw_inf : kw< 'i','n','f' > {};
struct kw_once : kw< 'o','n','c','e' > {};
struct kw_historically : kw< 'h','i','s','t','o','r','i','c','a','l','l','y' > {};
struct kw_since : kw< 's','i','n','c','e' > {};
struct kw_next : kw< 'n','e','x','t' > {};
struct kw_prev : kw< 'p','r','e','v' > {};
struct kw_rise : kw< 'r','i','s','e' > {};
struct kw_fall : kw< 'f','a','l','l' > {};
struct kw_output : kw< 'o','u','t','p','u','t' > {};
struct kw_at : kw< 'a','t' > {};
struct kw_scheme : kw< 's','c','h','e','m','e' > {};
struct kw_cfl : kw< 'c','f','l' > {};

/// Every reserved word; none may be used as a name (see keywords() in parse.hpp).
struct keyword : sor< kw_system, kw_state, kw_param, kw_control, kw_disturbance, kw_dynamics,
                      kw_let, kw_pred, kw_spec, kw_solve, kw_in, kw_nodes, kw_periodic,
                      kw_piecewise, kw_on, kw_true, kw_false, kw_not, kw_and, kw_or,
                      kw_implies, kw_always, kw_eventually, kw_until, kw_release,
                      kw_G, kw_F, kw_U, kw_R, kw_X, kw_inf, kw_once, kw_historically,
                      kw_since, kw_next, kw_prev, kw_rise, kw_fall,
                      kw_output, kw_at, kw_scheme, kw_cfl > {};

// ---- literals
struct exponent : seq< one< 'e', 'E' >, opt< one< '+', '-' > >, plus< digit > > {};
struct number : seq< sor< seq< plus< digit >, opt< one< '.' >, star< digit > > >,
                          seq< one< '.' >, plus< digit > > >,
                     opt< exponent >, not_at< ident_first > > {};
struct integer : seq< plus< digit >, not_at< sor< one< '.' >, ident_first > > > {};
struct string_body : star< not_one< '"', '\n', '\r' > > {};
struct err_unterminated_string : failure {};
struct string_literal : sor< seq< one< '"' >, string_body, one< '"' > >,
                             seq< at< one< '"' > >, raise< err_unterminated_string > > > {};

/// a name declared by a statement (keywords are caught by validate(), which
/// can say which keyword it is)
struct decl_name : identifier {};
/// a name used in an expression
struct var_name : seq< not_at< keyword >, identifier > {};

// ---- expressions and formulas (one precedence grammar)
struct formula;
struct additive;
struct expect_formula : seq< formula > {};
struct expect_expr : seq< additive > {};

struct expect_rparen : one< ')' > {};
struct paren : seq< one< '(' >, ws, expect_formula, ws, expect_rparen > {};

struct expect_rbracket : one< ']' > {};
struct vector_element : seq< formula > {};
struct expect_vector_element : vector_element {};
struct vector_literal : seq< one< '[' >, ws,
                             opt< vector_element, star< ws, one< ',' >, ws, expect_vector_element > >,
                             ws, expect_rbracket > {};

struct arg_name : identifier {};
struct call_arg : sor< seq< arg_name, ws, one< '=' >, not_at< one< '=' > >, ws, expect_formula >, formula > {};
struct expect_call_arg : call_arg {};
struct expect_call_close : one< ')' > {};
struct call_args : seq< one< '(' >, ws,
                        opt< call_arg, star< ws, one< ',' >, ws, expect_call_arg > >,
                        ws, expect_call_close > {};
struct expect_index_close : one< ']' > {};
struct index_arg : seq< one< '[' >, ws, expect_formula, ws, expect_index_close > {};
/// `name`, `name(args)` or `name[i]` (no space before '(' or '[')
struct name_ref : seq< var_name, opt< sor< call_args, index_arg > > > {};

struct range_open : one< '[', '(' > {};
struct range_close : one< ']', ')' > {};
struct expect_range_open : range_open {};
struct expect_range_close : range_close {};
struct expect_bound_sep : one< ',', ':' > {};
struct expect_on : kw_on {};
struct piece_range : seq< expect_range_open, ws, expect_expr, ws, expect_bound_sep, ws, expect_expr, ws, expect_range_close > {};
struct piece : seq< additive, ws, expect_on, ws, piece_range > {};
struct expect_lbrace : one< '{' > {};
struct expect_piecewise_close : one< '}' > {};
struct piecewise : seq< kw_piecewise, ws, expect_lbrace, sep, star< piece, sep >, expect_piecewise_close > {};

struct true_literal : kw_true {};
struct false_literal : kw_false {};

/// the only recursion point; its nesting depth is limited (parse.cpp)
struct primary : sor< number, true_literal, false_literal, piecewise, name_ref, paren, vector_literal > {};
struct expect_primary : primary {};

struct minus : seq< one< '-' >, not_at< one< '>' > > > {};
struct pow_op : one< '^' > {};
/// the exponent of '^': a^-b^c is a^(-(b^c)) (build_ast.cpp folds it so)
struct exponent_operand : seq< star< minus, ws >, expect_primary > {};
struct power : seq< primary, star< ws, pow_op, ws, exponent_operand > > {};
struct signed_power : seq< star< minus, ws >, power > {};
struct expect_signed_power : signed_power {};
struct mul_op : one< '*', '/' > {};
struct multiplicative : seq< signed_power, star< ws, mul_op, ws, expect_signed_power > > {};
struct expect_multiplicative : multiplicative {};
struct add_op : sor< one< '+' >, seq< one< '-' >, not_at< one< '>' > > > > {};
struct additive : seq< multiplicative, star< ws, add_op, ws, expect_multiplicative > > {};

struct cmp_op : sor< string< '<', '=' >, string< '>', '=' >, one< '<' >, one< '>' > > {};
struct cmp_unsupported : sor< seq< at< string< '<', '-', '>' > >, raise< err_iff > >,
                              seq< at< sor< string< '=', '=' >, string< '!', '=' >, seq< one< '=' >, not_at< one< '>' > > > > >, raise< err_equality > > > {};
struct comparison : seq< additive,
                         opt< ws, sor< cmp_unsupported,
                                       seq< cmp_op, ws, expect_expr,
                                            opt< ws, at< cmp_op >, raise< err_chained_comparison > > > > > > {};

struct expect_interval_close : sor< one< ']' >, seq< at< one< ')' > >, raise< err_half_open > > > {};
// `[a, inf)` (or `[a, inf]`): an unbounded window, solved to convergence.
struct inf_bound : kw_inf {};
struct unbounded_close : sor< one< ')' >, one< ']' > > {};
struct expect_unbounded_close : unbounded_close {};
struct interval_end : sor< seq< inf_bound, ws, expect_unbounded_close >, seq< expect_expr, ws, expect_interval_close > > {};
struct interval : seq< one< '[' >, ws, expect_expr, ws, expect_bound_sep, ws, interval_end > {};
struct expect_interval : interval {};

struct not_op : sor< seq< one< '!' >, not_at< one< '=' > > >, kw_not > {};
struct eventually_op : sor< kw_eventually, kw_F > {};
struct always_op : sor< kw_always, kw_G > {};
struct temporal_prefix : seq< sor< eventually_op, always_op >, ws, expect_interval > {};
struct unsupported_prefix : sor< seq< at< kw_once >, raise< err_once > >,
                                 seq< at< kw_historically >, raise< err_historically > >,
                                 seq< at< sor< kw_next, kw_X > >, raise< err_next > >,
                                 seq< at< kw_prev >, raise< err_prev > >,
                                 seq< at< sor< kw_rise, kw_fall > >, raise< err_rise_fall > > > {};
struct prefix : sor< not_op, temporal_prefix, unsupported_prefix > {};
struct expect_operand : comparison {};
struct unary_formula : sor< seq< plus< prefix, ws >, expect_operand >, comparison > {};
struct expect_unary_formula : unary_formula {};

struct until_op : sor< kw_until, kw_U > {};
struct release_op : sor< kw_release, kw_R > {};
struct binary_temporal : seq< sor< until_op, release_op >, ws, expect_interval > {};
struct since_unsupported : seq< at< kw_since >, raise< err_since > > {};
struct until_chain : seq< unary_formula, star< ws, sor< since_unsupported, seq< binary_temporal, ws, expect_unary_formula > > > > {};
struct expect_until_chain : until_chain {};

struct and_op : sor< string< '&', '&' >, one< '&' >, kw_and > {};
struct and_chain : seq< until_chain, star< ws, and_op, ws, expect_until_chain > > {};
struct expect_and_chain : and_chain {};
struct or_op : sor< string< '|', '|' >, one< '|' >, kw_or > {};
struct or_chain : seq< and_chain, star< ws, or_op, ws, expect_and_chain > > {};
struct expect_or_chain : or_chain {};
struct implies_op : sor< string< '-', '>' >, kw_implies > {};
struct iff_unsupported : seq< at< string< '<', '-', '>' > >, raise< err_iff > > {};
struct implies_chain : seq< or_chain, star< ws, sor< iff_unsupported, seq< implies_op, ws, expect_or_chain > > > > {};
struct formula : implies_chain {};

// ---- system block
struct expect_decl_name : decl_name {};
struct expect_in : kw_in {};
struct expect_nodes : kw_nodes {};
struct expect_integer : integer {};
struct bounds : seq< one< '[' >, ws, expect_expr, ws, expect_bound_sep, ws, expect_expr, ws, expect_rbracket > {};
struct expect_bounds : bounds {};
struct periodic_flag : kw_periodic {};
struct state_axis : seq< decl_name, ws, expect_in, ws, expect_bounds, ws, expect_nodes, ws, expect_integer,
                         opt< ws, periodic_flag > > {};
struct expect_state_close : one< '}' > {};
struct state_block : seq< kw_state, ws, expect_lbrace, sep, star< state_axis, sep >, expect_state_close > {};

struct param_name : identifier {};
struct expect_param_name : param_name {};
struct param_list : seq< one< '(' >, ws, opt< expect_param_name, star< ws, one< ',' >, ws, expect_param_name > >, ws, expect_rparen > {};
struct expect_equals : one< '=' > {};
struct param_def : seq< decl_name, opt< param_list >, ws, expect_equals, ws, expect_formula > {};
struct expect_param_def : param_def {};
struct param_stmt : seq< kw_param, ws, expect_param_def, star< ws, one< ',' >, ws, expect_param_def > > {};

struct input_size : seq< one< '[' >, ws, expect_integer, ws, expect_rbracket > {};
struct expect_set : additive {};
struct control_decl : seq< kw_control, ws, expect_decl_name, opt< ws, input_size >, ws, expect_in, ws, expect_set > {};
struct disturbance_decl : seq< kw_disturbance, ws, expect_decl_name, opt< ws, input_size >, ws, expect_in, ws, expect_set > {};

struct expect_prime : one< '\'' > {};
struct equation : seq< decl_name, ws, expect_prime, ws, expect_equals, ws, expect_formula > {};
struct expect_dynamics_close : one< '}' > {};
struct dynamics_block : seq< kw_dynamics, ws, expect_lbrace, sep, star< equation, sep >, expect_dynamics_close > {};

struct system_item : sor< state_block, param_stmt, control_decl, disturbance_decl, dynamics_block > {};
struct expect_system_close : one< '}' > {};
struct system_stmt : seq< kw_system, ws, expect_decl_name, ws, expect_lbrace, sep, star< system_item, sep >, expect_system_close > {};

// ---- definitions and specs
struct let_stmt : seq< kw_let, ws, expect_decl_name, ws, expect_equals, ws, expect_formula > {};
struct pred_stmt : seq< kw_pred, ws, expect_decl_name, ws, expect_equals, ws, expect_formula > {};
struct spec_stmt : seq< kw_spec, ws, expect_decl_name, ws, expect_equals, ws, expect_formula > {};

// ---- solve block
struct scheme_name : identifier {};
struct expect_scheme_name : scheme_name {};
struct integrator_name : seq< sor< string< 't','v','d','_','r','k' >, string< 'r','k' > >, plus< digit >, not_at< ident_other > > {};
struct euler_name : kw< 'e','u','l','e','r' > {};
struct integrator : sor< integrator_name, euler_name > {};
struct expect_number : number {};
struct cfl_item : seq< kw_cfl, ws, expect_number > {};
struct scheme_item : seq< kw_scheme, ws, expect_scheme_name, opt< ws, integrator >, opt< ws, cfl_item > > {};
struct expect_string : string_literal {};
struct output_time : additive {};
struct expect_output_time : output_time {};
struct output_times : seq< kw_at, ws, expect_output_time, star< ws, one< ',' >, ws, expect_output_time > > {};
/// `every` is not reserved: it is a word only after an output's file name.
struct kw_every : kw< 'e','v','e','r','y' > {};
struct output_step : additive {};
struct expect_output_step : output_step {};
struct output_every : seq< kw_every, ws, expect_output_step > {};
struct output_item : seq< kw_output, ws, expect_string, opt< ws, sor< output_times, output_every > > > {};
struct setting_key : seq< not_at< keyword >, identifier > {};
struct setting_value : sor< string_literal, number, identifier > {};
struct expect_setting_value : setting_value {};
struct setting_item : seq< setting_key, ws, expect_setting_value > {};
struct solve_item : sor< scheme_item, cfl_item, output_item, setting_item > {};
struct solve_target : identifier {};
struct expect_solve_close : one< '}' > {};
struct solve_stmt : seq< kw_solve, ws, opt< not_at< one< '{' > >, solve_target, ws >, expect_lbrace, sep,
                         star< solve_item, sep >, expect_solve_close > {};

// ---- a file: statements separated by white space or ';'
struct statement : sor< system_stmt, let_stmt, pred_stmt, spec_stmt, solve_stmt,
                        raise< err_expected_statement > > {};
/// what parse.cpp parses repeatedly (it recovers from errors between statements)
struct one_statement : seq< statement > {};
/// the whole language, for analyze() and for parsers without recovery
struct file : seq< sep, star< not_at< eof >, statement, sep >, eof > {};
/// a formula or expression on its own (tests, tools)
struct expect_end : eof {};
struct formula_only : seq< ws, formula, ws, expect_end > {};

// clang-format on

}  // namespace hjc::grammar::rules
