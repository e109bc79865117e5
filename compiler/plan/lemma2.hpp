#pragma once
// Lemma 2 (pathwise negation of a GRA): the one place the planner negates a
// stage. A stage that computes the GRA value of phi on a slice with target
// r, constraint q, own terminal l_own and the next stage's value `next`
// (V_next(x, t1); +inf when there is none) becomes the stage of !phi:
//   r~ = -q,  q~ = -min(q, r),  l~ = max(-q, min(-r, -l_own, V~_next)).
// The release rule negates the dual until's slices with it, and a formula
// whose negation is a chain (planner.hpp's last row) negates that chain.

#include "compiler/model/model.hpp"

namespace hjc {

/// The three tubes of one stage.
struct Tubes {
  Expr target;
  Expr constraint;
  Expr terminal;
};

/// The negated stage of (r, q, l_own, next) by Lemma 2 (see above).
Tubes negate_by_lemma2(const Expr& r, const Expr& q, const Expr& l_own, const Expr& next);

}  // namespace hjc
