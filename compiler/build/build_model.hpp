#pragma once
// build_model: ast::SpecFile -> Model.
//
// Runs validate() (compiler/build/validate.hpp) first and throws its errors: every
// user error of the spec text is reported there, once, in one wording. On a
// validated file the builder
//  - resolves and inlines `param`, `let` and `pred` definitions, hill(),
//    parameter functions of t (`omega(t)`), and lowers shapes used through
//    sdf() to signed-distance expressions (positive inside; a shape of k
//    dimensions lives on the first k state axes);
//  - splits the dynamics into f0 + G u + D d by symbolic differentiation and
//    proves them affine in u and in d: a term that is not (u*d, u^2, sin(u))
//    is a diagnostic pointing at that term;
//  - collects the times where a coefficient jumps (`piecewise` in t);
//  - puts every spec in negation normal form (!(a U b) = !a R !b,
//    !F a = G !a, De Morgan, a -> b = !a | b), each node keeping its span;
//  - reads every `solve` block into a SolveBlock (solve_block.hpp).
// The builder's own diagnostics are the two things validate() cannot see:
// dynamics that are not affine in the inputs, and a shape of more dimensions
// than the system has. Anything else validate() should have reported is an
// internal error (std::logic_error), never a second wording of a user error.
// Throws DiagnosticError carrying every error found (in source order).

#include "compiler/model/model.hpp"
#include "grammar/ast.hpp"

namespace hjc {

Model build_model(const ast::SpecFile& file);

}  // namespace hjc
