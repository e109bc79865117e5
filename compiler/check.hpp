#pragma once
// check: ast::SpecFile -> Model.
//
// Runs the semantic validation of the syntax tree first (names, sizes,
// intervals: compiler/validate.hpp, when present), then
//  - resolves and inlines `param`, `let` and `pred` definitions, hill(),
//    parameter functions of t (`omega(t)`), and lowers shapes used through
//    sdf() to signed-distance expressions (positive inside; a shape of k
//    dimensions lives on the first k state axes);
//  - splits the dynamics into f0 + G u + D d by symbolic differentiation and
//    proves them affine in u and in d: a term that is not (u*d, u^2, sin(u))
//    is a diagnostic pointing at that term;
//  - collects the times where a coefficient jumps (`piecewise` in t);
//  - puts every spec in negation normal form (!(a U b) = !a R !b,
//    !F a = G !a, De Morgan, a -> b = !a | b), each node keeping its span.
// Throws DiagnosticError carrying every error found (in source order).

#include "compiler/model.hpp"
#include "grammar/ast.hpp"

namespace hjc {

Model check(const ast::SpecFile& file);

}  // namespace hjc
