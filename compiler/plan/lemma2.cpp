// Lemma 2: the negation of one GRA stage (see lemma2.hpp).
#include "compiler/plan/lemma2.hpp"

namespace hjc {

Tubes negate_by_lemma2(const Expr& r, const Expr& q, const Expr& l_own, const Expr& next) {
  return {-q, -min(q, r), max(-q, min({-r, -l_own, next}))};
}

}  // namespace hjc
