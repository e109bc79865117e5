#pragma once
// simplify: Formula (NNF) -> Formula (NNF) with the same robustness, hence the
// same value, for every trajectory. What it does, bottom-up:
//  - drops `true` from conjunctions and `false` from disjunctions; a `false`
//    conjunct (`true` disjunct) makes the whole false (true);
//  - folds temporal operators over constants: F[a,b] true = true,
//    G[a,b] false = false, S U[0,b] true = true, ... ; and point intervals:
//    F[0,0] a = G[0,0] a = a, G[a,a] S = F[a,a] S, a U[0,0] b = a & b,
//    a R[0,0] b = a | b;
//  - merges G over the same interval in a conjunction (G[I] a & G[I] b =
//    G[I] (a & b)) and F over the same interval in a disjunction;
//  - collapses G of G: G[a,b] G[c,d] f = G[a+c, b+d] f (so that `G G S`
//    and `!(F F S)` are a G of a state formula, planned exactly; F of F
//    stays a nested target, which the planner solves exactly already);
//  - shares identical subformulas: structurally equal conjuncts / disjuncts
//    are kept once (and the planner solves equal nested formulas once).
// Predicates whose expression is a constant were already folded by the
// expression builders (model.hpp).

#include "compiler/model/model.hpp"

namespace hjc {

Formula simplify(const Formula& f);

}  // namespace hjc
