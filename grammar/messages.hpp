#pragma once
// Every message the front end (grammar, validate, build_model) and the
// planner can produce, one entry each: an id and its one wording (a fmt
// format string). A message is constructed only through say<msg::id>(args),
// which checks the arguments against the wording at compile time; the
// parser's "expected ..." messages are keyed by grammar rule in
// grammar/errors.hpp instead. tests/grammar/test_messages.cpp checks that
// every id here is used in exactly one place, that no two entries share a
// wording, and that no sentence-like literal of the front end or planner
// bypasses this table.
//
// Quoting: names the user wrote are in single quotes ('x'); formulas and
// expressions as hjc prints them in backquotes (`c U[0,2] p`).

#include <fmt/format.h>

#include <string>
#include <utility>

namespace hjc::msg {

struct Message {
  const char* id;
  const char* text;  // fmt format string
};

#define HJC_MESSAGE(name, text) inline constexpr Message name{#name, text}

// ---- validate (compiler/validate*.cpp): the spec text
HJC_MESSAGE(spec_file_needs_system, "a spec file needs a 'system' block (states, inputs and dynamics)");
HJC_MESSAGE(keyword_cannot_used_name, "'{}' is a keyword and cannot be used as a name");
HJC_MESSAGE(predefined_cannot_redefined, "'{}' is predefined and cannot be redefined");
HJC_MESSAGE(duplicate_name_already, "duplicate name '{}': already {}");
HJC_MESSAGE(first_defined_here, "'{}' is first defined here");
HJC_MESSAGE(spec_defined_here, "the spec is defined here");
HJC_MESSAGE(expected_number, "expected a number {}");
HJC_MESSAGE(expected_constant_numbers_pi, "expected a constant {} (numbers, pi and constant parameters)");
HJC_MESSAGE(not_finite_number, "{} {} is not a finite number");
HJC_MESSAGE(comparison_predicate_not_number, "a comparison is a predicate, not a number: it cannot be used {}");
HJC_MESSAGE(shape_cannot_used_use, "a shape cannot be used {}; use sdf(shape) for its signed distance");
HJC_MESSAGE(vector_use_components_0, "'{}' is a {}-vector: use its components {}[0] .. {}[{}] {}");
HJC_MESSAGE(expected_number_found_vector, "expected a number {}, found a vector");
HJC_MESSAGE(time_t_cannot_used, "time 't' cannot be used {}");
HJC_MESSAGE(function_call, "'{}' is a function: call it as {}(...)");
HJC_MESSAGE(spec_formula_refer_predicates, "'{}' is a spec; a formula can refer to predicates, not to other specs");
HJC_MESSAGE(undefined_name, "undefined name '{}'{}");
HJC_MESSAGE(state_cannot_used, "state '{}' cannot be used {}");
HJC_MESSAGE(function_t_write_t, "'{}' is a function of t: write {}(t)");
HJC_MESSAGE(cannot_used_inputs_appear, "{} '{}' cannot be used {}: inputs appear only in dynamics");
HJC_MESSAGE(cannot_used, "{} '{}' cannot be used {}");
HJC_MESSAGE(used_before_definition, "'{}' is used before its definition");
HJC_MESSAGE(defined_here, "defined here");
HJC_MESSAGE(not_constant_expected_constant, "'{}' is not a constant; expected a constant {}");
HJC_MESSAGE(only_control_disturbance_vectors, "'{}' is {}; only control and disturbance vectors can be indexed");
HJC_MESSAGE(input_cannot_used_inputs, "input '{}' cannot be used {}: inputs appear only in dynamics");
HJC_MESSAGE(scalar_input_cannot_indexed, "'{}' is a scalar input; it cannot be indexed (write {})");
HJC_MESSAGE(index_must_integer_literal, "an index of '{}' must be an integer literal 0..{}");
HJC_MESSAGE(index_out_range_vector, "index {} is out of range: '{}' is a {}-vector (valid indices 0..{})");
HJC_MESSAGE(takes_shapes_box_ball, "'{}' takes shapes (box, ball, halfspace, polygon, union, ...) as arguments");
HJC_MESSAGE(expected_number_vector, "expected a number or a vector {}");
HJC_MESSAGE(named_arguments_box_lo,
            "named arguments are for box(lo = .., hi = ..), ball(center = .., radius = ..) and halfspace(normal "
            "= .., offset = ..), not for '{}'");
HJC_MESSAGE(takes_two_arguments, "'{}' takes two arguments: {}({}, {})");
HJC_MESSAGE(has_no_argument_expected, "'{}' has no argument '{}' (expected {} and {})");
HJC_MESSAGE(given_twice, "'{}' is given twice");
HJC_MESSAGE(polygon_vertex_not_2d, "a polygon's vertices are 2-D points [x, y], not {}-D");
HJC_MESSAGE(polygon_vertices_constant, "a polygon's vertices are constant (numbers, pi and constant parameters)");
HJC_MESSAGE(not_function, "'{}' is {}, not a function");
HJC_MESSAGE(takes_argument_not, "'{}' takes {} argument{}, not {}");
HJC_MESSAGE(function_time_expected_constant, "'{}' is a function of time; expected a constant {}");
HJC_MESSAGE(unknown_function, "unknown function '{}'{}");
HJC_MESSAGE(arity_at_least, "at least {}");
HJC_MESSAGE(arity_between, "{} to {}");
HJC_MESSAGE(box_corners_have_different, "box corners have different sizes ({} and {})");
HJC_MESSAGE(polygon_takes_list_2, "polygon takes a list of 2-D points: polygon([[x0, y0], [x1, y1], [x2, y2], ...])");
HJC_MESSAGE(polygon_needs_least_3, "a polygon needs at least 3 vertices, not {}");
HJC_MESSAGE(empty_vector_has_no, "an empty vector '[]' has no meaning here");
HJC_MESSAGE(points_different_sizes, "points of different sizes ({} and {})");
HJC_MESSAGE(vector_elements_numbers, "a vector's elements are numbers (or points of a polygon)");
HJC_MESSAGE(vector_mixes_numbers_points, "a vector mixes numbers and points");
HJC_MESSAGE(piecewise_function_needs_least, "a piecewise function needs at least one piece 'value on [a, b)'");
HJC_MESSAGE(empty_piece_range_needs, "empty piece: its range needs lo < hi, got [{}, {}]");
HJC_MESSAGE(pieces_overlap_t_write,
            "pieces overlap at t = {}: write the earlier piece's range open ')' or this one's open '('");
HJC_MESSAGE(earlier_piece, "the earlier piece");
HJC_MESSAGE(gap_between_pieces_nothing, "gap between pieces: nothing covers ({}, {})");
HJC_MESSAGE(gap_between_pieces_t, "gap between pieces: t = {} is in neither range");
HJC_MESSAGE(pieces_do_not_cover, "the pieces do not cover t = 0 (the first range starts at {}{})");
HJC_MESSAGE(pieces_end_t_but, "the pieces end at t = {} but the specs run to t = {}");
HJC_MESSAGE(comparison_only_whole_predicate,
            "a comparison can only be a whole predicate, not part of an expression {}");
HJC_MESSAGE(piecewise_function_time_define,
            "piecewise is a function of time: define it as 'param name(t) = piecewise {{ ... }}'");
HJC_MESSAGE(system_has_no_states, "system '{}' has no states: add 'state {{ x in [lo, hi] nodes n }}'");
HJC_MESSAGE(empty_range_state_needs, "empty range for state '{}': needs lo < hi, got [{}, {}]");
HJC_MESSAGE(on_periodic_axis, " on a periodic axis");
HJC_MESSAGE(state_needs_least_nodes, "state '{}' needs at least {} nodes{}, not {}");
HJC_MESSAGE(parameter_function_time_only, "a parameter can be a function of time only: write 'param {}(t) = ...'");
HJC_MESSAGE(not_state_system, "'{}' is not a state of system '{}'{}");
HJC_MESSAGE(second_equation_state_each, "second equation for state '{}': each state has exactly one");
HJC_MESSAGE(first_equation, "the first equation");
HJC_MESSAGE(right_hand_side_must, "the right-hand side of {}' must be a number");
HJC_MESSAGE(no_dynamics_state_add, "no dynamics for state '{}': add \"{}' = ...\" to 'dynamics'");
HJC_MESSAGE(function_calls_itself, "parameter function '{}' calls itself: {}");
HJC_MESSAGE(refers_to_here, "'{}' refers to '{}' here");
HJC_MESSAGE(parameter_used_before_definition, "parameter '{}' is used before its definition");
HJC_MESSAGE(scalar_input_vector_set, "'{}' is a scalar but its set's {} is a {}-vector");
HJC_MESSAGE(vector_input_set_size, "'{}' is a {}-vector but its set's {} has {} component{}");
HJC_MESSAGE(expected_constant_set, "expected a constant in a set");
HJC_MESSAGE(expected_number_vector_set, "expected a number or a vector as the set's {}");
HJC_MESSAGE(expected_constant_set_numbers, "expected a constant in a set (numbers, pi and constant parameters)");
HJC_MESSAGE(needs_size_least_1, "'{}' needs a size of at least 1, not {}");
HJC_MESSAGE(interval_set_of_vector, "an interval [lo, hi] is a 1-D set, but '{}' is a {}-vector: use box(lo, hi)");
HJC_MESSAGE(empty_set_lower_bound, "empty set for '{}': lower bound {} exceeds upper bound {}");
HJC_MESSAGE(ball_radius_negative, "a ball's radius cannot be negative ({})");
HJC_MESSAGE(interval_start_negative, "an interval starts at a time >= 0, not {}");
HJC_MESSAGE(empty_interval_needs_b, "empty interval [{}, {}]: needs a <= b");
HJC_MESSAGE(solve_no_spec_named, "'solve {}': no spec named '{}'{}");
HJC_MESSAGE(cfl_outside_range, "cfl {} is outside (0, 1]");
HJC_MESSAGE(output_needs_file_name, "an output needs a file name");
HJC_MESSAGE(output_time_negative, "an output time is >= 0, not {}");
HJC_MESSAGE(output_step_not_positive, "the time between snapshots (every) is > 0, not {}");
HJC_MESSAGE(unknown_scheme_expected_weno5, "unknown scheme '{}': expected weno5, eno3, eno2 or upwind1");
HJC_MESSAGE(unknown_time_integrator_expected, "unknown time integrator '{}': expected rk1, rk2 or rk3");
HJC_MESSAGE(unknown_solve_setting,
            "unknown solve setting '{}'{}; the settings are scheme, cfl, output, threads, dissipation, rk, store, "
            "precision and error");
HJC_MESSAGE(every_follows_output,
            "unknown solve setting '{}'{}: the time between snapshots follows an output's file name (output \"v.h5\" "
            "every 0.1)");
HJC_MESSAGE(threads_must_positive_integer, "threads must be a positive integer, not '{}'");
HJC_MESSAGE(threads_over_limit,
            "threads {} is more than the {} threads hjc starts (this machine has {} cores; the values do not depend on "
            "the count)");
HJC_MESSAGE(dissipation_global_local_not, "dissipation is 'global' or 'local', not '{}'");
HJC_MESSAGE(store_single_or_double, "store is 'single' (float32 values in the file) or 'double', not '{}'");
HJC_MESSAGE(precision_single_or_double, "precision is 'single' (V computed in float32) or 'double', not '{}'");
HJC_MESSAGE(converge_setting_positive,
            "'{}' takes a number > 0 (the largest change of V over one window for `converge`, seconds of solve "
            "time for `converge_window` and `converge_max_time`, a value of |V| for `converge_band`), not '{}'");
HJC_MESSAGE(error_estimate_or_none,
            "error is 'estimate' (solve on a coarser grid too and store each node's error estimate) or 'none', not "
            "'{}'");

// ---- build_model (compiler/build_model*.cpp)
HJC_MESSAGE(internal_error_model_builder, "internal error: the model builder met {}, which validate() accepted");
HJC_MESSAGE(affine_form,
            "x' = f0(x, t) + G(x, t) u + D(x, t) d: each input enters linearly, with a coefficient that "
            "depends on no input (no u*d, u^2, sin(u), abs(d) terms)");
HJC_MESSAGE(dynamics_must_affine_control,
            "the dynamics must be affine in the control and in the disturbance, but `{}` is not (in the equation "
            "of `{}`)");
HJC_MESSAGE(shape_dimension_system_state, "a shape of {} dimension{} in a system of {} state{}");

// ---- the planner's reasons (compiler/plan/reasons.cpp)
HJC_MESSAGE(not_exactly_decomposable_into, "`{}` is not exactly decomposable into GRA stages: {}");
HJC_MESSAGE(rule_tried, "rule tried: {}");
HJC_MESSAGE(bound_under_not_a_disjunction,
            "--bound under does not apply here: it plans a disjunction of reach tasks as the under-approximation "
            "max(V1, V2), and what fails here is not such a disjunction");
HJC_MESSAGE(always_of_temporal,
            "G needs a state formula inside, but `{}` is temporal: it must hold again from every start time in "
            "{}, and the controller's strategy for it depends on when it started, which a value function on the "
            "original state cannot remember, nor a finite memory of achieved tasks (it needs a clock)");
HJC_MESSAGE(suggestion_g_stronger_formula,
            "suggestion: `G[{},{}] {}` is a stronger formula (it implies this one) that compiles exactly");
HJC_MESSAGE(recurrence_late_start,
            "a recurrence is solved from its first window on, and this one starts at {} > 0; only G[0,inf) F[0,T] S "
            "is planned through the clock");
HJC_MESSAGE(recurrence_body,
            "inside G[0,inf) the clock rule needs F[0,T] S with S a state formula and 0 < T < inf (the clock c, the "
            "time since S last held, must stay at most T), but it is `{}`");
HJC_MESSAGE(recurrence_beside,
            "beside a recurrence only state formulas and G[0,inf) S (S a state formula: the constraint of every "
            "period) are planned, but `{}` is neither: the rest of the task would depend on the time, not on the "
            "clock alone");
HJC_MESSAGE(recurrence_beside_finite,
            "beside a recurrence over a finite window G[0,H] only state formulas are planned, but `{}` is not one "
            "(G[0,inf) F[0,T] p takes G[0,inf) S beside it)");
HJC_MESSAGE(recurrence_horizon_steps,
            "the recurrence's window end H = {:g} is no whole number of clock steps T / K for any K up to 64 times "
            "--clock-samples (T = {:g}): the clock's nodes could not land on it");
HJC_MESSAGE(recurrence_two,
            "two recurrences `{}` and `{}` need a clock each, and their product is not planned (one value function "
            "over one clock axis)");
HJC_MESSAGE(suggestion_equivalent_g_which, "suggestion: this is equivalent to `G[{},{}] {}`, which compiles exactly");
HJC_MESSAGE(until_constraint_temporal,
            "the constraint (left of U) must be a state formula, but `{}` is temporal: a constraint tube must be "
            "a function of (x, t)");
HJC_MESSAGE(release_temporal,
            "both sides of R must be state formulas (Lemma 2 negates a GRA whose tubes are functions of (x, t))");
HJC_MESSAGE(disjuncts_differ_in_constraint,
            "`{}` has constraint `{}` but `{}` has constraint `{}`; the value of a disjunction is not the max of "
            "the values (V[max(J1,J2)] >= max(V[J1],V[J2]), often strictly), and one GRA stage has one "
            "constraint tube");
HJC_MESSAGE(suggestion_give_every_until,
            "suggestion: give every until the same constraint, or pass `--bound under` to plan the sound "
            "under-approximation max(V1, V2) (marked as a bound)");
HJC_MESSAGE(disjunct_not_reach,
            "`{}` is not an until, eventually or G[0,b] that could share a constraint with the other disjuncts, "
            "and the value of a disjunction is not the max of the values");
HJC_MESSAGE(suggestion_pass_bound_under,
            "suggestion: pass `--bound under` to plan the sound under-approximation max(V1, V2) (marked as a "
            "bound)");
HJC_MESSAGE(conjunction_of_reaches,
            "a conjunction of {} reach tasks is planned through a memory of which tasks were achieved, one value "
            "function per set of them: 2^{} = {} value functions, more than the limit of {} tasks ({} value "
            "functions), and min of the tasks' values is not the value (it over-approximates it)");
HJC_MESSAGE(suggestion_raise_memory_limit,
            "suggestion: raise the limit with --max-memory-tasks {} (memory and time grow as 2^k), or merge tasks "
            "that may share a visit into one disjunction");
HJC_MESSAGE(memory_temporal_target,
            "in a conjunction of reach tasks every task's target must be a state formula, but the target `{}` of "
            "`{}` is temporal: once it is reached at a time s its own windows run from s, and a finite memory of "
            "the achieved tasks cannot track s (that needs a clock)");
HJC_MESSAGE(suggestion_memory_flat_tasks,
            "suggestion: give each part its own task with windows from the spec's start (`F[a,b] p & F[c,d] q`), "
            "or keep the nested target as the only reach task of its conjunction");
HJC_MESSAGE(memory_dnf_shared,
            "a disjunction of conjunctions of reach tasks is planned through one memory when all its tasks share "
            "one constraint and no disjunct has a G part, but `{}` does not (`--bound under` plans the max of the "
            "disjuncts' values instead)");
HJC_MESSAGE(internal_memory_no_start, "internal error: the memory construction has no stage for the empty set at t = 0");
HJC_MESSAGE(suggestion_if_order_acceptable,
            "suggestion: if an order is acceptable, a sequenced spec such as `F{} ({} & F[0,{}] {})` compiles "
            "exactly (nested target)");
HJC_MESSAGE(conjunction_member,
            "in a conjunction with other temporal formulas only G[a,b] S (S a state formula) and reach tasks "
            "(untils / eventually; several through a memory of the tasks achieved) are exact, but `{}` is neither");
HJC_MESSAGE(nested_time_varying,
            "the target `{}` is temporal and {}: its value W(x, s) is a different array for every start time s, "
            "so the target tube needs one solve per start time");
HJC_MESSAGE(suggestion_make_dynamics_predicates,
            "suggestion: make the dynamics and the predicates of the inner formula time-invariant, or move the "
            "inner formula's time dependence into the outer constraint");

// ---- the planner (compiler/plan/planner.cpp)
HJC_MESSAGE(handover_clock,
            "hand-over clock in `{}`: what remains of its G conjuncts depends on when `{}` is reached in [{}, {}]; "
            "that part of the window is cut into {} steps of {:.6g} s, each carrying into the nested target the G "
            "windows of any hand-over in the step: V is from below there, by at most the change of the remaining G "
            "over one step (--clock-samples)");
HJC_MESSAGE(planned_under_approximation_max,
            "`{}` is planned as the under-approximation max of its disjuncts' values (--bound under): {}");
HJC_MESSAGE(unbounded_needs_time_invariance,
            "{} on t here, but an unbounded window [a, inf) needs a time-invariant problem: its value is the limit "
            "of V as the time left grows, which is solved to convergence, and that limit is a function of x alone "
            "only when nothing depends on t");
HJC_MESSAGE(unbounded_window_here, "the unbounded window of `{}`");
HJC_MESSAGE(unbounded_stage_not_converging,
            "its plan has a stage {} on [{:g}, {:g}] that {}, so it cannot be solved to convergence");
HJC_MESSAGE(unbounded_stage_reads_t, "reads t (`{}`)");
HJC_MESSAGE(unbounded_stage_cut,
            "cuts the unbounded part of the window (past t = {:g}, where the finite windows end): its value would "
            "be that of a truncated window, not the limit");
HJC_MESSAGE(dynamics_jump_t, "the dynamics jump in t (at {})");
HJC_MESSAGE(internal_error_plan_violates, "internal error: the plan of '{}' violates its invariants: {}");
HJC_MESSAGE(no_spec_named_file, "no spec named '{}' (the file has: {})");
HJC_MESSAGE(bound_under_exact,
            "--bound under does not apply to '{}': it is exactly decomposable, so its plan is exact");

// ---- the syntax tree (grammar/build_ast.cpp)
HJC_MESSAGE(expression_nested_too_deeply,
            "expression nested too deeply (more than {} levels): split it with 'let' or 'pred'");
HJC_MESSAGE(formula_cannot_used_expected,
            "a formula cannot be used {}: expected an arithmetic expression (logical and temporal operators "
            "belong in 'spec')");
HJC_MESSAGE(number_out_range, "number '{}' is out of range");
HJC_MESSAGE(integer_out_range, "integer '{}' is out of range");
HJC_MESSAGE(internal_error_unexpected_parse, "internal error: unexpected parse-tree node '{}'");
HJC_MESSAGE(nesting_too_deep_in_expression, "nesting too deep");
HJC_MESSAGE(interval_set_has_two, "an interval set has two bounds [lo, hi], not {}");
HJC_MESSAGE(spec_file_describes_one, "a spec file describes one system; '{}' is already defined at line {}");
HJC_MESSAGE(internal_error_unexpected_statement, "internal error: unexpected statement node '{}'");

// ---- the parser (grammar/parse.cpp)
HJC_MESSAGE(nesting_too_deep_more, "nesting too deep: more than {} levels of brackets");
HJC_MESSAGE(index_not_interval,
            "'{}[' starts an index, which takes one number; a time interval '[a, b]' follows a temporal operator "
            "(G, F, U, R, always, eventually, until, release)");
HJC_MESSAGE(unknown_temporal_operator_did, "unknown temporal operator '{}' (did you mean '{}'?)");
HJC_MESSAGE(percent_not_comment,
            "'%' is neither an operator nor a comment: comments start with '#' (or '//', or '/*' and end with '*/')");
HJC_MESSAGE(node_count_not_integer,
            "expected an integer node count, not '{}': 'nodes' is how many grid nodes the axis has, not their "
            "spacing (e.g. nodes 101)");

// ---- before a solve (compiler/lower/preflight.cpp): time steps, predicates, stencils
HJC_MESSAGE(steps_over_limit,
            "the interval [{:g}, {:g}] needs at least {:.3g} time steps on this grid (a CFL step of at most {:.3g} s), "
            "more than the {:.0e} a solve may take: shorten the interval, or coarsen the grid (fewer nodes, --nodes)");
HJC_MESSAGE(steps_over_limit_clock,
            "the recurrence's clock steps of {:.3g} s (T = {:g} over --clock-samples {}) need at least {:.3g} time "
            "steps before the solve may stop, more than the {:.0e} a solve may take: lengthen the window T, or take "
            "fewer clock steps (--clock-samples)");
HJC_MESSAGE(predicate_not_finite_everywhere,
            "predicate '{}' is {} at every node of the grid{}: a predicate's value (its robustness) must be a finite "
            "number");
HJC_MESSAGE(predicate_not_finite_at,
            "predicate '{}' is {} at {}{} ({} of the grid's {} nodes): a predicate's value (its robustness) must be a "
            "finite number");
HJC_MESSAGE(stencil_needs_nodes,
            "state '{}' has {} nodes, fewer than the {} the {} scheme reads around a node ({} on each side): every "
            "node's derivative reads values extrapolated beyond the grid's ends, so V is not meaningful; use at least "
            "{} nodes{}");
HJC_MESSAGE(stencil_narrower_schemes, ", or a scheme that reads fewer: {}");
HJC_MESSAGE(estimate_stencil_needs_nodes,
            "state '{}' has {} nodes on the error estimate's coarser grid ({} here, (n + 1) / 2 there), fewer than "
            "the {} the {} scheme reads around a node: the coarser grid's V is not meaningful, and so is the error "
            "bar e computed from it; use at least {} nodes for --error-estimate");

// ---- solve blocks (compiler/model/solve_block.cpp)
HJC_MESSAGE(internal_error_unvalidated_solve, "internal error: unvalidated {} '{}' in a solve block");

#undef HJC_MESSAGE

}  // namespace hjc::msg

namespace hjc {

/// The message `M` with its arguments (checked against its wording at compile time).
template <const msg::Message& M, typename... Args>
std::string say(Args&&... args) {
  return fmt::format(M.text, std::forward<Args>(args)...);
}

}  // namespace hjc
