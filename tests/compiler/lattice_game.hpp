#pragma once
// lattice_game: an independent reference value of a timed STL formula for
// the deterministic systems x' = u, |u| <= 1 (1-D) and x' = u1, y' = u2,
// |u1|, |u2| <= 1 (2-D), used by the exactness checker
// (test_exactness_checker.cpp). Nothing here uses the project's planner,
// monitor or formula tree: the formula is this file's own tree, printed as
// spec text for the planner.
//
// The game: time step h, moves u in {-1, 0, +1} per axis (3 or 9 moves),
// so a path stays on the lattice x0 + h Z^n. The discrete-time robustness
// rho(f, path, k) is the textbook recursion (robustness()); V_lattice(x0) =
// max over all paths of rho(f, path, 0). Two ways to get that maximum, which
// the checker's tests hold equal:
//  - max_over_paths(): enumerates every path (3^N or 9^N), literally;
//  - LatticeGame::value(): the same maximum without enumerating. rho(path)
//    is always one of the literal values l(x_k) on the path (min, max and
//    negation only pick among them), and rho >= theta holds exactly when the
//    path satisfies the Boolean formula whose literal l is "l(x) >= theta"
//    (negation normal form). So V = the largest candidate theta for which
//    some path satisfies that Boolean formula, found by bisection over the
//    sorted candidates; existence is a depth-first search over (position,
//    residual formula) with the residual obtained by formula progression,
//    memoised. Progression is an equivalence (the residual at step k+1 holds
//    of the suffix iff the formula held at step k), so nothing is
//    approximated: the search answers the same question as enumerating.
//
// Unbounded windows [a, inf) (hi = kOpen) have no lattice value of their
// own: truncate_open() ends each at a horizon (a later one for those that
// ask of every time of the window), and the checker takes the value at two
// horizons (test_exactness_checker.cpp, Checker::check_open). horizon()
// and LatticeGame refuse a formula with an open window.
//
// A lattice confined to a box (LatticeGame's `box`): for predicates that
// depend on the state only through clamp(x, -R, R) (and clamp(y, -R, R)),
// flat beyond the box |x|, |y| <= R, clamping a path to the box per axis
// changes none of its predicate values, and a clamped lattice path is a
// lattice path (a clamped move is a move or a stay). So the maximum over
// paths confined to the box, each move that would leave it replaced by
// staying at its edge, equals the maximum over all paths, for every
// formula: confining the search is exact (and the checker's test compares
// it with the unconfined enumeration).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

namespace hjc::test::lattice {

/// Window ends are integer multiples of this many time units.
inline constexpr double kTick = 0.125;

/// The `hi` of an unbounded window [lo, inf), in ticks: far past any finite
/// window, so that a formula used untruncated by mistake has a horizon no
/// lattice or grid here accepts (and divisible by every stride).
inline constexpr int kOpen = 1 << 20;

enum class Op { pred, neg, conj, disj, ev, alw, until, release };

struct Node;
using Phi = std::shared_ptr<const Node>;

/// A formula: `pred` is an index into the predicate table; windows [lo, hi]
/// in ticks; `l` the operand (left operand of U/R), `r` the right operand.
struct Node {
  Op op = Op::pred;
  int pred = -1;
  int lo = 0, hi = 0;
  Phi l, r;
};

inline Phi atom(int pred) { return std::make_shared<Node>(Node{Op::pred, pred, 0, 0, nullptr, nullptr}); }
inline Phi neg(Phi f) { return std::make_shared<Node>(Node{Op::neg, -1, 0, 0, std::move(f), nullptr}); }
inline Phi conj(Phi a, Phi b) { return std::make_shared<Node>(Node{Op::conj, -1, 0, 0, std::move(a), std::move(b)}); }
inline Phi disj(Phi a, Phi b) { return std::make_shared<Node>(Node{Op::disj, -1, 0, 0, std::move(a), std::move(b)}); }
inline Phi ev(int lo, int hi, Phi f) { return std::make_shared<Node>(Node{Op::ev, -1, lo, hi, std::move(f), nullptr}); }
inline Phi alw(int lo, int hi, Phi f) { return std::make_shared<Node>(Node{Op::alw, -1, lo, hi, std::move(f), nullptr}); }
inline Phi until(int lo, int hi, Phi a, Phi b) {
  return std::make_shared<Node>(Node{Op::until, -1, lo, hi, std::move(a), std::move(b)});
}
inline Phi release(int lo, int hi, Phi a, Phi b) {
  return std::make_shared<Node>(Node{Op::release, -1, lo, hi, std::move(a), std::move(b)});
}

inline bool temporal_op(Op op) { return op == Op::ev || op == Op::alw || op == Op::until || op == Op::release; }

/// Whether `f` is a temporal operator over [lo, inf).
inline bool open_window(const Phi& f) { return temporal_op(f->op) && f->hi == kOpen; }

/// Whether some window of `f` is [a, inf).
inline bool has_open(const Phi& f) {
  if (f->op == Op::pred) return false;
  return open_window(f) || has_open(f->l) || (f->r && has_open(f->r));
}

/// Unbounded windows [a, inf) nested in one another on the deepest root-to-leaf path.
inline int open_depth(const Phi& f) {
  if (f->op == Op::pred) return 0;
  const int below = std::max(open_depth(f->l), f->r ? open_depth(f->r) : 0);
  return below + (open_window(f) ? 1 : 0);
}

/// `f` with every window [a, inf) replaced by [a, end] (ticks, in the
/// window's own time, as the planner's far end), `end` = `exists` for an
/// operator that asks for some time of its window (F or U, or G or R under
/// a negation) and `every` for one that asks of every time (G or R, or F
/// or U under a negation). With `every` >= (open windows on a root-to-leaf
/// path) * `exists` + the finite part, every "some time" ends before any
/// "every time" does: a truncation never lets a path put a reach off until
/// a safety window has closed, which no unbounded window allows (cutting
/// both at one end would: in G[0,inf) obs & F[1,inf) q a path could wait
/// for G's end and cross obs within the second F has left).
inline Phi truncate_open(const Phi& f, int exists, int every, bool negated = false) {
  if (!has_open(f)) return f;
  Node n = *f;
  const bool under = f->op == Op::neg ? !negated : negated;
  n.l = truncate_open(f->l, exists, every, under);
  if (f->r) n.r = truncate_open(f->r, exists, every, under);
  if (open_window(f)) {
    const bool some_time = (f->op == Op::ev || f->op == Op::until) != negated;
    n.hi = some_time ? exists : every;
    if (n.hi < n.lo) throw std::invalid_argument("truncate_open: an end before the window's start");
  }
  return std::make_shared<Node>(std::move(n));
}

/// Ticks of the future the value at time 0 depends on, an unbounded window
/// [a, inf) counted as a (the planner's finite breakpoints); horizon() for a
/// formula without one.
inline int finite_horizon(const Phi& f) {
  switch (f->op) {
    case Op::pred: return 0;
    case Op::neg: return finite_horizon(f->l);
    case Op::conj:
    case Op::disj: return std::max(finite_horizon(f->l), finite_horizon(f->r));
    case Op::ev:
    case Op::alw: return (open_window(f) ? f->lo : f->hi) + finite_horizon(f->l);
    case Op::until:
    case Op::release: return (open_window(f) ? f->lo : f->hi) + std::max(finite_horizon(f->l), finite_horizon(f->r));
  }
  return 0;
}

/// Ticks of the future the value at time 0 depends on (throws for an
/// unbounded window: truncate it first).
inline int horizon(const Phi& f) {
  if (has_open(f)) throw std::invalid_argument("lattice game: an unbounded window has no horizon (truncate_open)");
  switch (f->op) {
    case Op::pred: return 0;
    case Op::neg: return horizon(f->l);
    case Op::conj:
    case Op::disj: return std::max(horizon(f->l), horizon(f->r));
    case Op::ev:
    case Op::alw: return f->hi + horizon(f->l);
    case Op::until:
    case Op::release: return f->hi + std::max(horizon(f->l), horizon(f->r));
  }
  return 0;
}

/// The longest window of any temporal operator, in ticks.
inline int longest_window(const Phi& f) {
  if (f->op == Op::pred) return 0;
  const int below = std::max(longest_window(f->l), f->r ? longest_window(f->r) : 0);
  return temporal_op(f->op) ? std::max(below, f->hi - f->lo) : below;
}

/// Temporal operators on the deepest root-to-leaf path (the margin grows with it).
inline int temporal_depth(const Phi& f) {
  if (f->op == Op::pred) return 0;
  const int below = std::max(temporal_depth(f->l), f->r ? temporal_depth(f->r) : 0);
  return below + (temporal_op(f->op) ? 1 : 0);
}

/// Whether every window end is a multiple of `stride` ticks.
inline bool windows_divisible(const Phi& f, int stride) {
  if (f->op == Op::pred) return true;
  if (temporal_op(f->op) && (f->lo % stride != 0 || f->hi % stride != 0)) return false;
  return windows_divisible(f->l, stride) && (!f->r || windows_divisible(f->r, stride));
}

/// Spec text, every operand parenthesized (the grammar's precedence plays no part).
inline std::string to_text(const Phi& f, const std::vector<std::string>& names) {
  auto win = [&](const char* op) {
    return open_window(f) ? fmt::format("{}[{},inf)", op, f->lo * kTick)
                          : fmt::format("{}[{},{}]", op, f->lo * kTick, f->hi * kTick);
  };
  auto par = [&](const Phi& g) {
    return g->op == Op::pred ? to_text(g, names) : fmt::format("({})", to_text(g, names));
  };
  switch (f->op) {
    case Op::pred: return names.at(static_cast<std::size_t>(f->pred));
    case Op::neg: return fmt::format("!{}", par(f->l));
    case Op::conj: return fmt::format("{} & {}", par(f->l), par(f->r));
    case Op::disj: return fmt::format("{} | {}", par(f->l), par(f->r));
    case Op::ev: return fmt::format("{} {}", win("F"), par(f->l));
    case Op::alw: return fmt::format("{} {}", win("G"), par(f->l));
    case Op::until: return fmt::format("{} {} {}", par(f->l), win("U"), par(f->r));
    case Op::release: return fmt::format("{} {} {}", par(f->l), win("R"), par(f->r));
  }
  return "?";
}

/// Value of predicate `pred` at step `k` of the path.
using PathValue = std::function<double(int pred, int k)>;

/// rho(f, path, k), the discrete-time robustness, literally; `stride`:
/// ticks per time step (a window [lo, hi] covers steps k + lo/stride ..
/// k + hi/stride).
inline double robustness(const Phi& f, const PathValue& value, int k, int stride) {
  auto rho = [&](const Phi& g, int j) { return robustness(g, value, j, stride); };
  const int first = k + f->lo / stride, last = k + f->hi / stride;
  switch (f->op) {
    case Op::pred: return value(f->pred, k);
    case Op::neg: return -rho(f->l, k);
    case Op::conj: return std::min(rho(f->l, k), rho(f->r, k));
    case Op::disj: return std::max(rho(f->l, k), rho(f->r, k));
    case Op::ev: {
      double best = -HUGE_VAL;
      for (int j = first; j <= last; ++j) best = std::max(best, rho(f->l, j));
      return best;
    }
    case Op::alw: {
      double worst = HUGE_VAL;
      for (int j = first; j <= last; ++j) worst = std::min(worst, rho(f->l, j));
      return worst;
    }
    case Op::until: {  // max_j min(rho(r, j), min_{i in [k, j]} rho(l, i))
      double best = -HUGE_VAL;
      for (int j = first; j <= last; ++j) {
        double held = HUGE_VAL;
        for (int i = k; i <= j; ++i) held = std::min(held, rho(f->l, i));
        best = std::max(best, std::min(rho(f->r, j), held));
      }
      return best;
    }
    case Op::release: {  // min_j max(rho(r, j), max_{i in [k, j]} rho(l, i))
      double worst = HUGE_VAL;
      for (int j = first; j <= last; ++j) {
        double released = -HUGE_VAL;
        for (int i = k; i <= j; ++i) released = std::max(released, rho(f->l, i));
        worst = std::min(worst, std::max(rho(f->r, j), released));
      }
      return worst;
    }
  }
  return 0;
}

/// A predicate of the state (y is 0 in 1-D): spec name, spec expression, and its value.
struct Predicate {
  std::string name;
  std::string expr;
  std::function<double(double x, double y)> at;
};

/// A node of the lattice: offsets from the origin in steps h.
struct Site {
  int i = 0, j = 0;
};

/// The moves of one step: 3 in 1-D, 9 in 2-D.
inline std::vector<Site> moves(int dims) {
  std::vector<Site> out;
  for (int di = -1; di <= 1; ++di)
    for (int dj = -1; dj <= 1; ++dj)
      if (dims == 2 || dj == 0) out.push_back({di, dj});
  return out;
}

/// max over all lattice paths from (x0, y0) of N = horizon / h steps (3^N or
/// 9^N of them) of rho(f, path, 0): the literal definition, for small N.
inline double max_over_paths(const Phi& f, const std::vector<Predicate>& preds, int stride, int dims, double x0,
                             double y0 = 0) {
  const int n = horizon(f) / stride;
  const double h = stride * kTick;
  const std::vector<Site> step = moves(dims);
  std::vector<Site> path(static_cast<std::size_t>(n) + 1);  // offsets from the start
  const PathValue value = [&](int p, int k) {
    const Site& s = path[static_cast<std::size_t>(k)];
    return preds[static_cast<std::size_t>(p)].at(x0 + h * s.i, y0 + h * s.j);
  };
  double best = -HUGE_VAL;
  std::function<void(int)> extend = [&](int k) {
    if (k == n) {
      best = std::max(best, robustness(f, value, 0, stride));
      return;
    }
    for (const Site& m : step) {
      const Site& s = path[static_cast<std::size_t>(k)];
      path[static_cast<std::size_t>(k) + 1] = {s.i + m.i, s.j + m.j};
      extend(k + 1);
    }
  };
  extend(0);
  return best;
}

/// Thrown when the search would hold more residual formulas or states than allowed.
struct BudgetExceeded : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// V_lattice by bisection over theta and a memoised search over formula
/// progression (see the file comment). One instance per (formula, stride).
class LatticeGame {
 public:
  /// `stride`: ticks per step (h = stride kTick); `budget`: the most residual
  /// formulas, and search states, it may hold; `box` > 0: paths confined to
  /// |x|, |y| <= box, a multiple of h (exact only for predicates flat beyond
  /// it: the file comment).
  LatticeGame(const Phi& f, const std::vector<Predicate>& preds, int stride, int dims,
              std::size_t budget = 4'000'000, double box = 0)
      : preds_(preds), h_(stride * kTick), steps_(horizon(f) / stride), moves_(moves(dims)), budget_(budget),
        box_(box > 0 ? node(box) : 0) {
    if (preds.size() > 16) throw std::invalid_argument("lattice game: at most 16 predicates (a 32-bit literal mask)");
    intern({Kind::f, 0, 0, 0, {}});  // id 0: false
    intern({Kind::t, 0, 0, 0, {}});  // id 1: true
    root_ = nnf(f, false, stride);
  }

  /// max over paths from (x0, y0) of rho(f, path, 0).
  double value(double x0, double y0 = 0) {
    const Site s0{node(x0), node(y0)};
    if (box_ > 0 && (std::abs(s0.i) > box_ || std::abs(s0.j) > box_))
      throw std::invalid_argument("lattice game: start point outside the box");
    const std::vector<double> thetas = candidates(s0);
    std::size_t lo = 0, hi = thetas.size() - 1;  // sat(thetas[lo]) holds: every path scores >= the least literal value
    while (lo < hi) {
      const std::size_t mid = (lo + hi + 1) / 2;
      if (satisfiable(s0, thetas[mid])) lo = mid;
      else hi = mid - 1;
    }
    return thetas[lo];
  }


 private:
  enum class Kind { f, t, lit, conj, disj, ev, alw, until, release };
  // A residual formula in negation normal form, interned (one id per
  // distinct formula): windows in steps, literal 2 p (+1 when negated), kids
  // (ids) sorted for conj/disj.
  struct R {
    Kind kind;
    int lit = 0, lo = 0, hi = 0;
    std::vector<int> kids;
    bool operator<(const R& o) const {
      return std::tie(kind, lit, lo, hi, kids) < std::tie(o.kind, o.lit, o.lo, o.hi, o.kids);
    }
  };
  static constexpr int kFalse = 0, kTrue = 1;

  int intern(R r) {
    auto [it, added] = ids_.emplace(r, static_cast<int>(nodes_.size()));
    if (added) {
      if (nodes_.size() >= budget_) throw BudgetExceeded("lattice game: too many residual formulas");
      nodes_.push_back(std::move(r));
    }
    return it->second;
  }

  int nnf(const Phi& f, bool negated, int stride) {
    auto sub = [&](const Phi& g, bool n) { return nnf(g, n, stride); };
    const int lo = f->lo / stride, hi = f->hi / stride;
    switch (f->op) {
      case Op::pred: return intern({Kind::lit, 2 * f->pred + (negated ? 1 : 0), 0, 0, {}});
      case Op::neg: return sub(f->l, !negated);
      case Op::conj:
      case Op::disj: {
        const bool is_and = (f->op == Op::conj) != negated;
        const int a = sub(f->l, negated), b = sub(f->r, negated);
        return is_and ? mk_and({a, b}) : mk_or({a, b});
      }
      case Op::ev:
      case Op::alw: {
        const bool is_ev = (f->op == Op::ev) != negated;
        return temporal(is_ev ? Kind::ev : Kind::alw, lo, hi, {sub(f->l, negated)});
      }
      case Op::until:
      case Op::release: {
        const bool is_until = (f->op == Op::until) != negated;
        return temporal(is_until ? Kind::until : Kind::release, lo, hi, {sub(f->l, negated), sub(f->r, negated)});
      }
    }
    throw std::logic_error("nnf: unknown operator");
  }

  int temporal(Kind k, int lo, int hi, std::vector<int> kids) { return intern({k, 0, lo, hi, std::move(kids)}); }

  // Conjunction: flattened, constants absorbed, and windows of one operand
  // merged where that is an equivalence over integer steps. G and R demand
  // something of every step of their window, so G[I] g & G[J] g = G[I u J] g
  // when I u J is a window; F and U of some step, so F[I] g & F[J] g = F[I] g
  // when I lies inside J (the same for U, R over the same two operands).
  // mk_or is the dual.
  int mk_and(std::vector<int> kids) { return mk_junction(std::move(kids), true); }
  int mk_or(std::vector<int> kids) { return mk_junction(std::move(kids), false); }

  static bool every_step(Kind k) { return k == Kind::alw || k == Kind::release; }
  static bool some_step(Kind k) { return k == Kind::ev || k == Kind::until; }

  int mk_junction(std::vector<int> kids, bool is_and) {
    const Kind self = is_and ? Kind::conj : Kind::disj;
    const int unit = is_and ? kTrue : kFalse, zero = is_and ? kFalse : kTrue;
    std::vector<int> flat;
    for (int k : kids) {
      if (k == zero) return zero;
      if (k == unit) continue;
      const R& n = nodes_[static_cast<std::size_t>(k)];
      if (n.kind == self) flat.insert(flat.end(), n.kids.begin(), n.kids.end());
      else flat.push_back(k);
    }
    flat = merge_windows(std::move(flat), is_and);
    std::sort(flat.begin(), flat.end());
    flat.erase(std::unique(flat.begin(), flat.end()), flat.end());
    if (flat.empty()) return unit;
    if (flat.size() == 1) return flat[0];
    return intern({self, 0, 0, 0, std::move(flat)});
  }

  std::vector<int> merge_windows(std::vector<int> kids, bool is_and) {
    std::map<std::pair<Kind, std::vector<int>>, std::vector<std::pair<int, int>>> windows;  // (op, operands) -> windows
    std::vector<int> rest;
    for (int k : kids) {
      const R& n = nodes_[static_cast<std::size_t>(k)];
      if (every_step(n.kind) || some_step(n.kind)) windows[{n.kind, n.kids}].push_back({n.lo, n.hi});
      else rest.push_back(k);
    }
    for (auto& [key, ws] : windows) {
      std::sort(ws.begin(), ws.end());
      ws.erase(std::unique(ws.begin(), ws.end()), ws.end());
      std::vector<std::pair<int, int>> kept;
      if (every_step(key.first) == is_and) {  // the union of touching windows
        for (const auto& w : ws) {
          if (!kept.empty() && w.first <= kept.back().second + 1) kept.back().second = std::max(kept.back().second, w.second);
          else kept.push_back(w);
        }
      } else {  // a window holding another one is redundant beside it
        for (const auto& w : ws)
          if (std::none_of(ws.begin(), ws.end(), [&](const auto& k) {
                return k != w && k.first >= w.first && k.second <= w.second;
              }))
            kept.push_back(w);
      }
      for (const auto& w : kept) rest.push_back(temporal(key.first, w.first, w.second, key.second));
    }
    return rest;
  }

  // The residual that must hold from the next step, given the literals that
  // hold now (bit l of `mask`).
  int progress(int id, std::uint32_t mask) {
    const std::uint64_t key = (static_cast<std::uint64_t>(id) << 32) | mask;
    if (auto it = progressed_.find(key); it != progressed_.end()) return it->second;
    const R n = nodes_[static_cast<std::size_t>(id)];  // a copy: interning may reallocate
    auto now = [&](int k) { return progress(k, mask); };
    auto later = [&](Kind k, const std::vector<int>& kids) { return temporal(k, n.lo - 1, n.hi - 1, kids); };
    int out = kFalse;
    switch (n.kind) {
      case Kind::f:
      case Kind::t: out = id; break;
      case Kind::lit: out = (mask >> n.lit) & 1u ? kTrue : kFalse; break;
      case Kind::conj:
      case Kind::disj: {
        std::vector<int> kids;
        for (int k : n.kids) kids.push_back(now(k));
        out = n.kind == Kind::conj ? mk_and(std::move(kids)) : mk_or(std::move(kids));
        break;
      }
      case Kind::ev:  // F[0,b] g = g now, or F[0,b-1] g from the next step
        if (n.lo > 0) out = later(Kind::ev, n.kids);
        else out = mk_or({now(n.kids[0]), n.hi > 0 ? temporal(Kind::ev, 0, n.hi - 1, n.kids) : kFalse});
        break;
      case Kind::alw:
        if (n.lo > 0) out = later(Kind::alw, n.kids);
        else out = mk_and({now(n.kids[0]), n.hi > 0 ? temporal(Kind::alw, 0, n.hi - 1, n.kids) : kTrue});
        break;
      case Kind::until: {  // a U[0,b] g = a now, and (g now, or a U[0,b-1] g from the next step)
        const int a = now(n.kids[0]);
        if (n.lo > 0) out = mk_and({a, later(Kind::until, n.kids)});
        else
          out = mk_and({a, mk_or({now(n.kids[1]), n.hi > 0 ? temporal(Kind::until, 0, n.hi - 1, n.kids) : kFalse})});
        break;
      }
      case Kind::release: {  // a R[0,b] g = a now, or (g now, and a R[0,b-1] g from the next step)
        const int a = now(n.kids[0]);
        if (n.lo > 0) out = mk_or({a, later(Kind::release, n.kids)});
        else
          out = mk_or({a, mk_and({now(n.kids[1]), n.hi > 0 ? temporal(Kind::release, 0, n.hi - 1, n.kids) : kTrue})});
        break;
      }
    }
    progressed_.emplace(key, out);
    return out;
  }

  int node(double x) const {
    const int i = static_cast<int>(std::lround(x / h_));
    if (std::fabs(i * h_ - x) > 1e-9) throw std::invalid_argument("start point off the lattice");
    return i;
  }

  double at(const Predicate& p, const Site& s) const { return p.at(s.i * h_, s.j * h_); }

  std::uint32_t literals_at(const Site& s, double theta) const {
    std::uint32_t mask = 0;
    for (std::size_t p = 0; p < preds_.size(); ++p) {
      const double v = at(preds_[p], s);
      if (v >= theta) mask |= 1u << (2 * p);
      if (-v >= theta) mask |= 1u << (2 * p + 1);
    }
    return mask;
  }

  // Whether some path from s0 satisfies the formula at threshold theta.
  bool satisfiable(const Site& s0, double theta) {
    auto& seen = memo_[theta];
    auto key_of = [](const Site& s, int id) {
      return (static_cast<std::uint64_t>(static_cast<std::uint16_t>(s.i)) << 48) |
             (static_cast<std::uint64_t>(static_cast<std::uint16_t>(s.j)) << 32) | static_cast<std::uint32_t>(id);
    };
    std::function<bool(const Site&, int, int)> sat = [&](const Site& s, int id, int k) {
      const std::uint64_t key = key_of(s, id);
      if (auto it = seen.find(key); it != seen.end()) return it->second;
      const int next = progress(id, literals_at(s, theta));
      bool ok = next == kTrue;
      if (next != kTrue && next != kFalse) {
        if (k >= steps_) throw std::logic_error("lattice game: formula unresolved after its horizon");
        ok = std::any_of(moves_.begin(), moves_.end(),
                         [&](const Site& m) { return sat(confined({s.i + m.i, s.j + m.j}), next, k + 1); });
      }
      if (++states_ > budget_) throw BudgetExceeded("lattice game: too many search states");
      seen.emplace(key, ok);
      return ok;
    };
    return sat(s0, root_, 0);
  }

  // A site moved back into the box (the nearest node on its edge), or as it is without one.
  Site confined(Site s) const {
    if (box_ > 0) {
      s.i = std::clamp(s.i, -box_, box_);
      s.j = std::clamp(s.j, -box_, box_);
    }
    return s;
  }

  // Every literal value at the nodes a path from s0 can visit, sorted.
  std::vector<double> candidates(const Site& s0) const {
    const int reach_j = moves_.size() > 3 ? steps_ : 0;
    std::vector<double> out;
    for (int i = s0.i - steps_; i <= s0.i + steps_; ++i)
      for (int j = s0.j - reach_j; j <= s0.j + reach_j; ++j) {
        const Site s = confined({i, j});
        if (s.i != i || s.j != j) continue;  // outside the box: its edge node is listed on its own
        for (const auto& p : preds_) {
          out.push_back(at(p, s));
          out.push_back(-at(p, s));
        }
      }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  const std::vector<Predicate>& preds_;
  double h_;
  int steps_;
  std::vector<Site> moves_;
  std::size_t budget_;
  int box_;  // in steps; 0: no box
  std::vector<R> nodes_;
  std::map<R, int> ids_;
  std::unordered_map<std::uint64_t, int> progressed_;
  std::map<double, std::unordered_map<std::uint64_t, bool>> memo_;  // theta -> (node, residual) -> satisfiable
  std::size_t states_ = 0;
  int root_ = 0;
};

}  // namespace hjc::test::lattice
