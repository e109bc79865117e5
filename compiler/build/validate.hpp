#pragma once
// validate: the semantic checks of a spec file that need no planner.
//
// Reads an ast::SpecFile as parse() produced it and reports, in source order,
// every problem it finds (several per run; one per construct, without
// cascades from an earlier error):
//  - names: undefined (with a suggestion), duplicate (with a note at the
//    first definition), declared names that are keywords or built-ins,
//    `let`/`pred` used before their definition, inputs used in predicates;
//  - shapes and sizes: `u[3]` of a 2-vector, indexing a scalar, a vector
//    where a number is needed, set bounds of the wrong size, function arity
//    and argument kinds (sdf of a shape, union of shapes), comparisons only
//    at the top of a predicate;
//  - the system: exactly one, with states; dynamics for every state exactly
//    once; bounds lo < hi; nodes >= 2 (>= 4 periodic, as the solver's grid); parameter functions of
//    `t` only, none calling itself (directly, through other functions, lets
//    or pieces: the model builder would inline it forever); piecewise pieces
//    in order, covering their range without gap or overlap (and covering
//    [0, T] of the specs);
//  - specs: intervals 0 <= a <= b < inf with constant bounds;
//  - solve blocks: known spec, scheme, integrator, cfl in (0, 1], output
//    times constant in [0, T]; unknown settings are errors, with the one
//    meant.
// An empty result (or warnings only) means build_model() may run.

#include "grammar/ast.hpp"
#include "grammar/source.hpp"

#include <optional>
#include <string_view>
#include <vector>

namespace hjc {

std::vector<Diagnostic> validate(const ast::SpecFile& file);

/// True when `diagnostics` contains an error (not only warnings).
bool has_errors(const std::vector<Diagnostic>& diagnostics);

/// The reserved words of the language (rules.hpp's `keyword`).
const std::vector<std::string_view>& keywords();
/// Predefined names (`t`, `pi`) and built-in functions and shapes.
const std::vector<std::string_view>& builtins();

}  // namespace hjc
