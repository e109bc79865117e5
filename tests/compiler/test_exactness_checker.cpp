// A differential exactness checker, independent of the planner.
//
// Random formulas of the fragment plan() accepts (and shapes near its edges)
// are planned and solved on a fine grid for x' = u, |u| <= 1 (1-D; and
// x' = u1, y' = u2 in a box, 2-D), and V(x0, 0) is compared with
// V_lattice(x0), the brute-force value of the same spec on a lattice game
// (lattice_game.hpp): time step h, moves u in {-1, 0, 1} per axis, the
// discrete-time robustness maximised over every path. Nothing of the
// project's planner, monitor or formula tree enters the lattice value.
//
// The margin. Every predicate is 1-Lipschitz in the max-norm and the speed
// is at most 1 in it, so along any path rho(f, t) is 1-Lipschitz in t, and
// each temporal operator whose window ends are multiples of h moves by at
// most h/2 when its window is sampled at the multiples of h (every time lies
// within h/2 of a sample; an until samples both its window and its
// constraint's span, each within h/2; min and max do not add). By induction
// |rho_c - rho_d| <= d h/2 on any path, d = the temporal nesting depth. A
// lattice path is an admissible continuous path, so V >= V_lattice - d h/2;
// a continuous path, rounded to the lattice at the sample times, is a
// lattice path (|x(t+h) - x(t)| <= h moves the rounding by at most one node
// per axis) within h/2 of it, so V_lattice >= V - (d + 1) h/2. With the
// grid solver's error (about two cells):
//     margin(f) = (d + 1) h/2 + 2 dx      (h = 0.125 or 0.25; dx = 0.025, 2-D 0.05).
// A start point disagrees when |V_lattice| > margin and the signs of V_grid
// and V_lattice differ. One allowance more, on one side: a plan with a
// hand-over clock (Plan::clock_samples > 0) is documented to be low by at
// most the change of a G over one clock step (docs/exactness.md), a step no
// longer than the formula's longest window over clock_samples, so there a
// start point counts as decisive on the positive side only where
// V_lattice > margin + that step. For a plan marked `bound` (--bound under,
// V_grid <= V up to the grid): V_grid > margin implies V > (d + 1) h/2,
// hence V_lattice > 0; a bound plan disagrees when V_grid > margin and
// V_lattice <= 0. Also counted and reported, not asserted: exact-plan points
// where V_grid - V_lattice is outside [-(margin + clock step), margin],
// which the same bounds exclude too.
//
// Paths never leave the grid: start points |x0| <= 3 (2-D: 1.5), and the
// grid spans |x| <= that + horizon + 0.5 (the value at x0 depends only on
// states within the horizon of x0).
//
// Unbounded windows [a, inf) (Checker::check_open): the plan is solved to
// convergence, the lattice value is that of the formula truncated at a
// horizon, taken only where two horizons agree, and the worlds are flat
// beyond a box so that no state outside the grid matters however long the
// solve runs; the same margin and criterion.
//
// No disturbance: the rounding argument above has no counterpart in a
// discrete game against a continuous disturbance (its net push over a step,
// added to the rounding error so far, can round to a move the discrete
// disturbance cannot make), so this checker has no derived margin for one;
// test_exact_rules.cpp's augmented DP covers disturbances.
#include "compiler/lower/solve_plan.hpp"
#include "helpers.hpp"
#include "lattice_game.hpp"
#include "runtime/solve_error.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <random>

namespace hjc::test {
namespace {

namespace lg = lattice;
using lg::Phi;

// ---- the systems and their predicates (each 1-Lipschitz in the max-norm,
// in which the box control's speed is at most 1)

/// A predicate literal: a predicate of the world, maybe negated.
struct Literal {
  int pred;
  bool negated = false;
};

/// A system, its predicates, where the checker starts paths and how fine it solves.
struct World {
  std::string name;
  int dims;
  std::string system;  // spec text of the system block
  std::vector<lg::Predicate> preds;
  std::vector<Literal> targets, constraints;  // what the generator reaches for / keeps (the blocker first)
  double dx;                                  // grid spacing
  double start_radius, start_step;            // start points: |x0|, |y0| <= radius, every step
  int max_steps;                              // lattice steps N = horizon / h
  double flat = 0;  // > 0: every predicate reads the state only through clamp(., -flat, flat) (unbounded windows)
};

// 1-D: x' = u on a line; two small targets A, B at -2 and 2, obs keeps out of (-1, 1).
enum P1 : int { A, B, obs, arena, c, p, r, q };

const World& line() {
  static const World w{
      "1-D",
      1,
      "system line {\n  state { x in [-4, 4] nodes 321 }\n  control u in [-1, 1]\n  dynamics { x' = u }\n}\n",
      {
          {"A", "0.25 - abs(x + 2)", [](double x, double) { return 0.25 - std::fabs(x + 2); }},
          {"B", "0.25 - abs(x - 2)", [](double x, double) { return 0.25 - std::fabs(x - 2); }},
          {"obs", "abs(x) - 1", [](double x, double) { return std::fabs(x) - 1; }},
          {"arena", "3.5 - abs(x)", [](double x, double) { return 3.5 - std::fabs(x); }},
          {"c", "1.5 - abs(x)", [](double x, double) { return 1.5 - std::fabs(x); }},
          {"p", "0.5 - abs(x - 1)", [](double x, double) { return 0.5 - std::fabs(x - 1); }},
          {"r", "0.5 - abs(x + 1)", [](double x, double) { return 0.5 - std::fabs(x + 1); }},
          {"q", "x - 0.5", [](double x, double) { return x - 0.5; }},
      },
      {{A}, {B}, {p}, {r}, {q}, {obs, true}},
      {{obs}, {arena}, {c}, {p, true}, {r, true}},
      0.025,
      3,
      0.25,
      32,
      0,
  };
  return w;
}

// 2-D: x' = u1, y' = u2 in a box; boxes a, b left and right, a wall between
// them (|x| < 0.5, -1 < y < 2) that a path can go round below.
enum P2 : int { a, b, wall, room, g, k };

const World& plane() {
  static const World w{
      "2-D",
      2,
      "system plane {\n  state { x in [-4, 4] nodes 161; y in [-4, 4] nodes 161 }\n"
      "  control u[2] in box(-1, 1)\n  dynamics { x' = u[0]; y' = u[1] }\n}\n",
      {
          {"a", "0.5 - max(abs(x + 1.5), abs(y))",
           [](double x, double y) { return 0.5 - std::max(std::fabs(x + 1.5), std::fabs(y)); }},
          {"b", "0.5 - max(abs(x - 1.5), abs(y))",
           [](double x, double y) { return 0.5 - std::max(std::fabs(x - 1.5), std::fabs(y)); }},
          {"wall", "max(abs(x) - 0.5, abs(y - 0.5) - 1.5)",
           [](double x, double y) { return std::max(std::fabs(x) - 0.5, std::fabs(y - 0.5) - 1.5); }},
          {"room", "2.5 - max(abs(x), abs(y))",
           [](double x, double y) { return 2.5 - std::max(std::fabs(x), std::fabs(y)); }},
          {"g", "0.5 - max(abs(x), abs(y + 1.5))",
           [](double x, double y) { return 0.5 - std::max(std::fabs(x), std::fabs(y + 1.5)); }},
          {"k", "y + 0.5", [](double, double y) { return y + 0.5; }},
      },
      {{a}, {b}, {g}, {k}},
      {{wall}, {room}, {g, true}},
      0.05,
      1.5,
      0.5,
      16,
      0,
  };
  return w;
}

// 1-D for unbounded windows: line()'s predicates of X = clamp(x, -3.5, 3.5),
// the same inside |x| <= 3.5 and flat beyond it (see "Unbounded windows"
// below: why then no state beyond the box matters, for any horizon).
const World& flat_line() {
  auto X = [](double x) { return std::clamp(x, -3.5, 3.5); };
  static const World w{
      "1-D flat beyond 3.5",
      1,
      "system line {\n  state { x in [-8, 8] nodes 641 }\n  control u in [-1, 1]\n  dynamics { x' = u }\n}\n",
      {
          {"A", "0.25 - abs(min(max(x, -3.5), 3.5) + 2)", [X](double x, double) { return 0.25 - std::fabs(X(x) + 2); }},
          {"B", "0.25 - abs(min(max(x, -3.5), 3.5) - 2)", [X](double x, double) { return 0.25 - std::fabs(X(x) - 2); }},
          {"obs", "abs(min(max(x, -3.5), 3.5)) - 1", [X](double x, double) { return std::fabs(X(x)) - 1; }},
          {"arena", "3.5 - abs(min(max(x, -3.5), 3.5))", [X](double x, double) { return 3.5 - std::fabs(X(x)); }},
          {"c", "1.5 - abs(min(max(x, -3.5), 3.5))", [X](double x, double) { return 1.5 - std::fabs(X(x)); }},
          {"p", "0.5 - abs(min(max(x, -3.5), 3.5) - 1)", [X](double x, double) { return 0.5 - std::fabs(X(x) - 1); }},
          {"r", "0.5 - abs(min(max(x, -3.5), 3.5) + 1)", [X](double x, double) { return 0.5 - std::fabs(X(x) + 1); }},
          {"q", "min(max(x, -3.5), 3.5) - 0.5", [X](double x, double) { return X(x) - 0.5; }},
      },
      {{A}, {B}, {p}, {r}, {q}, {obs, true}},
      {{obs}, {arena}, {c}, {p, true}, {r, true}},
      0.025,
      3,
      0.25,
      32,
      3.5,
  };
  return w;
}

// 2-D for unbounded windows: plane()'s predicates of (clamp(x, -2.5, 2.5), clamp(y, -2.5, 2.5)).
const World& flat_plane() {
  auto C = [](double v) { return std::clamp(v, -2.5, 2.5); };
  const std::string X = "min(max(x, -2.5), 2.5)", Y = "min(max(y, -2.5), 2.5)";
  static const World w{
      "2-D flat beyond 2.5",
      2,
      "system plane {\n  state { x in [-6, 6] nodes 241; y in [-6, 6] nodes 241 }\n"
      "  control u[2] in box(-1, 1)\n  dynamics { x' = u[0]; y' = u[1] }\n}\n",
      {
          {"a", fmt::format("0.5 - max(abs({} + 1.5), abs({}))", X, Y),
           [C](double x, double y) { return 0.5 - std::max(std::fabs(C(x) + 1.5), std::fabs(C(y))); }},
          {"b", fmt::format("0.5 - max(abs({} - 1.5), abs({}))", X, Y),
           [C](double x, double y) { return 0.5 - std::max(std::fabs(C(x) - 1.5), std::fabs(C(y))); }},
          {"wall", fmt::format("max(abs({}) - 0.5, abs({} - 0.5) - 1.5)", X, Y),
           [C](double x, double y) { return std::max(std::fabs(C(x)) - 0.5, std::fabs(C(y) - 0.5) - 1.5); }},
          {"room", fmt::format("2.5 - max(abs({}), abs({}))", X, Y),
           [C](double x, double y) { return 2.5 - std::max(std::fabs(C(x)), std::fabs(C(y))); }},
          {"g", fmt::format("0.5 - max(abs({}), abs({} + 1.5))", X, Y),
           [C](double x, double y) { return 0.5 - std::max(std::fabs(C(x)), std::fabs(C(y) + 1.5)); }},
          {"k", fmt::format("{} + 0.5", Y), [C](double, double y) { return C(y) + 0.5; }},
      },
      {{a}, {b}, {g}, {k}},
      {{wall}, {room}, {g, true}},
      0.05,
      1.5,
      0.5,
      16,
      2.5,
  };
  return w;
}

std::vector<std::string> predicate_names(const World& w) {
  std::vector<std::string> names;
  for (const auto& pr : w.preds) names.push_back(pr.name);
  return names;
}

std::string formula_text(const World& w, const Phi& f) { return lg::to_text(f, predicate_names(w)); }

std::string spec_text(const World& w, const Phi& f) {
  std::string text = w.system;
  for (const auto& pr : w.preds) text += fmt::format("pred {} = {}\n", pr.name, pr.expr);
  return text + "spec s = " + formula_text(w, f) + "\n";
}

// ---- the random formula generator

// The shapes the generator aims at (each drawn equally often).
enum class Shape {
  plain,             // any operators, depth <= 3
  nested,            // F[a,b] (S & F[c,d] T) and kin
  nested_under_g,    // G[..] C & a nested target: the G ends before / inside / after the hand-over window
  point_window,      // windows [a, a]
  always_mixed,      // G beside F / U / R in other windows, the GRA form
  memory,            // conjunctions of several reach tasks
  disjunction,       // of the shapes above
  negation,          // of the shapes above
  count
};

const char* shape_name(Shape s) {
  static const char* names[] = {"plain",  "nested",      "nested-under-G", "point-window", "G-mixed",
                                "memory", "disjunction", "negation"};
  return names[static_cast<int>(s)];
}

struct Window {
  int lo, hi;  // ticks
};

// Every draw is sequenced by a statement of its own (the order in which a
// call's arguments are evaluated is unspecified), and pick() and chance()
// use the engine's output directly (the distributions' algorithms are not
// specified): the same seed gives the same formulas on every compiler.
class FormulaGenerator {
 public:
  /// Formulas over `world`'s predicates, horizon at most `max_horizon` ticks,
  /// window ends whole multiples of `unit` ticks (2: 0.25 time units);
  /// `open` > 0: a window that is not a point is [a, inf) with that chance
  /// (its finite part counted in the horizon, lg::finite_horizon). With
  /// `open` = 0 no draw is spent on it: the formulas of a seed stay those
  /// of the checker before unbounded windows.
  FormulaGenerator(const World& world, std::uint32_t seed, int max_horizon, int unit = 2, double open = 0)
      : world_(world), rng_(seed), max_horizon_(max_horizon), unit_(unit), open_(open) {}

  std::pair<Shape, Phi> next() {
    const auto shape = static_cast<Shape>(pick(static_cast<int>(Shape::count)));
    return {shape, of_shape(shape)};
  }

  /// A formula with at least one window [a, inf) (drawn again until it has one).
  std::pair<Shape, Phi> next_open() {
    for (;;) {
      auto [shape, f] = next();
      if (lg::has_open(f) && lg::open_depth(f) <= 2) return {shape, f};
    }
  }

  /// A recurrence (docs/recurrence.md): G[0,inf) F[0,T] S, maybe with G[0,inf)
  /// S' beside it, or the finite G[0,H] F[0,T] S; maybe beside a state formula.
  Phi recurrence() {
    const int T = units(1, 4);
    Phi body = lg::ev(0, T, state());
    Phi f;
    if (chance(0.3)) {
      const int H = units(1, 6);
      f = lg::alw(0, H, body);
    } else {
      f = lg::alw(0, lg::kOpen, body);
      if (chance(0.5)) {
        Phi q = state();
        f = lg::conj(lg::alw(0, lg::kOpen, q), f);
      }
    }
    if (chance(0.3)) {
      Phi s = state();
      f = lg::conj(s, f);
    }
    return f;
  }

  /// A formula of `shape` within the horizon (drawn again until it fits).
  Phi of_shape(Shape shape) {
    for (;;) {
      Phi f = make(shape);
      if (lg::finite_horizon(f) <= max_horizon_) return f;
    }
  }

 private:
  int pick(int n) { return static_cast<int>(rng_() % static_cast<std::uint32_t>(n)); }
  bool chance(double prob) { return rng_() < prob * 4294967296.0; }
  // ticks of a whole number in [lo, hi] of window units
  int units(int lo, int hi) { return unit_ * (lo + pick(hi - lo + 1)); }
  bool draw_open() { return open_ > 0 && chance(open_); }
  static bool is_open(const Window& w) { return w.hi == lg::kOpen; }

  Window window() {
    if (chance(0.2)) {
      const int a = units(0, 8);
      return {a, a};
    }
    const int a = chance(0.5) ? 0 : units(1, 4);
    if (draw_open()) return {a, lg::kOpen};
    return {a, a + units(1, 8)};
  }

  Phi one_of(const std::vector<Literal>& pool) {
    const Literal& l = pool[static_cast<std::size_t>(pick(static_cast<int>(pool.size())))];
    return l.negated ? lg::neg(lg::atom(l.pred)) : lg::atom(l.pred);
  }
  Phi literal() {
    Phi a = lg::atom(pick(static_cast<int>(world_.preds.size())));
    return chance(0.2) ? lg::neg(a) : a;
  }
  Phi state() {
    if (chance(0.55)) return literal();
    const bool both = chance(0.5);
    Phi l = literal();
    Phi r = literal();
    return both ? lg::conj(l, r) : lg::disj(l, r);
  }
  Phi target() { return chance(0.3) ? state() : one_of(world_.targets); }
  Phi constraint() { return chance(0.3) ? state() : one_of(world_.constraints); }

  // Operators over freshly drawn windows and operands, drawn left to right.
  Phi ev(Phi f) {
    const Window w = window();
    return lg::ev(w.lo, w.hi, std::move(f));
  }
  Phi alw(Phi f) {
    const Window w = window();
    return lg::alw(w.lo, w.hi, std::move(f));
  }
  Phi ev(Window w, Phi f) { return lg::ev(w.lo, w.hi, std::move(f)); }
  Phi alw(Window w, Phi f) { return lg::alw(w.lo, w.hi, std::move(f)); }
  Phi until(Window w, Phi a, Phi b) { return lg::until(w.lo, w.hi, std::move(a), std::move(b)); }
  Phi conj_maybe_swapped(Phi a, Phi b) {
    return chance(0.5) ? lg::conj(std::move(a), std::move(b)) : lg::conj(std::move(b), std::move(a));
  }
  Phi ev_target() { return ev(target()); }
  Phi kept() { return alw(constraint()); }
  Phi until_target() {
    const Window w = window();
    Phi k = constraint();
    return until(w, k, target());
  }
  Phi reach() { return chance(0.5) ? ev_target() : until_target(); }
  Phi state_and(Phi f) { return lg::conj(state(), std::move(f)); }
  Phi target_and(Phi f) { return lg::conj(target(), std::move(f)); }

  /// A nested target whose outermost window is `w`.
  Phi nested(Window w) {
    switch (pick(8)) {
      case 0: return ev(w, state_and(ev_target()));
      case 1: return ev(w, ev_target());
      case 2: return ev(w, state_and(ev(kept())));
      case 3: return ev(w, until_target());
      case 4: {
        Phi k = constraint();
        return until(w, k, state_and(ev_target()));
      }
      case 5: return ev(w, target_and(kept()));
      case 6: {
        Phi k = constraint();
        return until(w, k, ev_target());
      }
      default: return ev(w, target_and(until_target()));
    }
  }

  /// A G window ending before, inside or after the hand-over window w
  /// (after an unbounded w: unbounded too).
  Window always_beside(Window w) {
    int hi = 0;
    switch (pick(3)) {
      case 0: hi = w.lo > 0 ? unit_ * pick(w.lo / unit_) : 0; break;  // before (at 0 when w starts at 0)
      case 1: hi = is_open(w) ? w.lo + units(0, 8) : w.lo + unit_ * pick((w.hi - w.lo) / unit_ + 1); break;
      default: hi = is_open(w) ? lg::kOpen : w.hi + units(1, 4); break;
    }
    const int lo = chance(0.6) ? 0 : unit_ * pick((hi == lg::kOpen ? w.lo + units(0, 4) : hi) / unit_ + 1);
    return {lo, hi};
  }

  // Half the time the G keeps the world's blocker (its first constraint), which
  // stands between targets: where a min of separate values goes wrong.
  Phi nested_under_g() {
    const Window w = window();
    const Window g = always_beside(w);
    Phi k = chance(0.5) ? one_of({world_.constraints.front()}) : constraint();
    Phi inner = nested(w);
    Phi f = conj_maybe_swapped(alw(g, k), inner);
    if (chance(0.25)) {
      const Window g2 = always_beside(w);
      f = lg::conj(alw(g2, constraint()), f);
    }
    return f;
  }

  Phi point_window() {
    const int a = units(0, 8);
    const Window pt{a, a};
    switch (pick(6)) {
      case 0: {
        const Window g{0, units(1, 16)};
        Phi k = constraint();
        return lg::conj(alw(g, k), ev(pt, ev_target()));
      }
      case 1: return ev(pt, state_and(ev_target()));
      case 2: {
        Phi g = kept();
        return conj_maybe_swapped(g, ev(pt, target()));
      }
      case 3: {
        Phi k = constraint();
        return until(pt, k, target());
      }
      case 4: {
        Phi k = constraint();
        return lg::conj(alw(pt, k), reach());
      }
      default: {
        Phi t = target();
        return lg::disj(ev(pt, t), reach());
      }
    }
  }

  Phi always_mixed() {
    switch (pick(6)) {
      case 0: {
        Phi g = kept();
        return conj_maybe_swapped(g, ev_target());
      }
      case 1: {
        Phi g = kept();
        return conj_maybe_swapped(g, until_target());
      }
      case 2: {
        Phi g1 = kept();
        Phi g2 = kept();
        return lg::conj(g1, lg::conj(g2, reach()));
      }
      case 3: {
        Phi g = kept();
        const Window w = window();
        Phi k = constraint();
        return lg::conj(g, lg::release(w.lo, w.hi, k, target()));
      }
      case 4: {  // the GRA form (S1 U[0,b] S2) | G[0,b] S1 (b = inf: the weak until)
        Phi k = constraint();
        Window w{0, units(1, 12)};
        if (draw_open()) w.hi = lg::kOpen;
        return lg::disj(until(w, k, target()), alw(w, k));
      }
      default: {
        Phi s = state();
        Phi g = kept();
        return lg::conj(s, conj_maybe_swapped(g, reach()));
      }
    }
  }

  Phi memory() {
    Phi f = reach();
    f = lg::conj(f, reach());
    if (chance(0.4)) f = lg::conj(f, reach());
    if (chance(0.4)) f = conj_maybe_swapped(kept(), f);
    if (chance(0.2)) f = lg::conj(state(), f);
    return f;
  }

  Phi shared_constraint_disjunction() {
    Phi k = constraint();
    auto until_k = [&] {
      const Window w = window();
      return until(w, k, target());
    };
    Phi f = until_k();
    f = lg::disj(f, until_k());
    if (chance(0.3)) {
      Window g{0, units(1, 8)};
      if (draw_open()) g.hi = lg::kOpen;
      f = lg::disj(f, alw(g, k));
    }
    return f;
  }

  // One of the structured shapes, for disjunctions and negations.
  Phi any_structured() {
    switch (pick(6)) {
      case 0: return nested(window());
      case 1: return nested_under_g();
      case 2: return point_window();
      case 3: return always_mixed();
      case 4: return memory();
      default: return reach();
    }
  }

  Phi plain(int depth) {
    if (depth == 0 || chance(0.15)) return literal();
    const Window w = window();
    const int op = pick(7);
    Phi a = plain(depth - 1);
    switch (op) {
      case 0: return lg::neg(a);
      case 3: return ev(w, a);
      case 4: return alw(w, a);
      default: break;
    }
    Phi b = plain(depth - 1);
    switch (op) {
      case 1: return lg::conj(a, b);
      case 2: return lg::disj(a, b);
      case 5: return until(w, a, b);
      default: return lg::release(w.lo, w.hi, a, b);
    }
  }

  Phi make(Shape shape) {
    switch (shape) {
      case Shape::plain: return plain(3);
      case Shape::nested: return nested(window());
      case Shape::nested_under_g: return nested_under_g();
      case Shape::point_window: return point_window();
      case Shape::always_mixed: return always_mixed();
      case Shape::memory: return memory();
      case Shape::disjunction: {
        if (chance(0.3)) return shared_constraint_disjunction();
        Phi f = any_structured();
        return lg::disj(f, any_structured());
      }
      case Shape::negation: return lg::neg(chance(0.3) ? shared_constraint_disjunction() : any_structured());
      case Shape::count: break;
    }
    throw std::logic_error("generator: unknown shape");
  }

  const World& world_;
  std::mt19937 rng_;
  int max_horizon_;
  int unit_;
  double open_;
};

// ---- the checker

/// One start point of one formula.
struct Comparison {
  std::string formula;
  Shape shape;
  bool bound;
  double x0, y0, grid, lattice, margin;
  double below = 0;  // the further allowance for V_grid below V_lattice (the hand-over clock's step)
};

struct Tally {
  int generated = 0, refused = 0, bound = 0, exact = 0, compared = 0;
  int lattice_budget = 0;                // too long a horizon, or too many residual formulas
  // formulas with a window [a, inf): generated (also counted above), and
  // skipped as having no finite-horizon reference (the lattice values at
  // the two truncations differ) or as not converging on the grid
  int open = 0, open_unsettled = 0, open_unconverged = 0;
  int recurrences = 0;  // compared plans with a recurrence stage (the clock rule, docs/recurrence.md)
  double converged_after_max = 0;        // the longest a converge stage took (solve time)
  std::vector<std::string> unsettled;    // the first few open_unsettled: formula, and where L and 2L differ
  std::vector<std::string> unconverged;  // the first few open_unconverged: formula, and the solver's message
  long points = 0, decisive = 0;         // start points compared; those where the sign is decisive
  long value_outside = 0;                // exact plans: V_grid - V_lattice beyond the margin
  double worst_excess = -HUGE_VAL;       // exact plans: how far beyond (negative: inside)
  std::string worst_formula;
  std::map<std::string, int> refusals;   // "shape | rule tried" -> count
  std::map<std::string, std::string> refusal_example;
  std::vector<Comparison> disagreements;
  std::vector<Comparison> outside;       // the first value_outside points
  std::map<Shape, int> compared_by_shape;
  double lattice_seconds = 0, solve_seconds = 0, slowest_seconds = 0;
  std::string slowest_formula;  // the longest lattice game + solve
};

std::string first_line(const DiagnosticError& e) {
  const std::string m = e.diagnostics().empty() ? e.what() : e.diagnostics().front().message;
  return m.substr(0, m.find('\n'));
}

/// What the tally groups refusals by: the rule the planner tried.
std::string refusal_reason(const DiagnosticError& e) {
  if (!e.diagnostics().empty())
    for (const auto& n : e.diagnostics().front().notes)
      if (n.message.rfind("rule tried: ", 0) == 0) return n.message.substr(12);
  return first_line(e);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// How the checker takes a formula with unbounded windows (see "Unbounded windows" at Checker::check_open).
struct OpenSettings {
  int length = 48;    // L, ticks: the lattice's [a, inf) ends at E = finite horizon + L (3E: "every time" ones) ...
  int longer = 96;    // ... and again at E = finite horizon + 2L; a case counts only where the two agree
  int max_steps = 320;          // the most lattice steps of the longer truncation
  int finest_stride = 2;        // ticks per lattice step, at least (1: h = 0.125 where max_steps allows)
  std::size_t lattice_budget = 4'000'000;  // LatticeGame's budget (over it: skipped, lattice_budget)
  double max_time = 24;         // DriverOptions::converge.max_time of the grid solve
  bool drop_converge = false;   // negative control: solve the plan's far end as a real end
};

class Checker {
 public:
  explicit Checker(const World& world, PlanOptions options = {}, OpenSettings open = {})
      : world_(world), options_(options), open_(open) {}

  void check(Shape shape, const Phi& f) {
    if (lg::has_open(f)) {
      check_open(shape, f);
      return;
    }
    ++tally_.generated;
    const int stride = lattice_stride(f);
    if (stride == 0) {
      ++tally_.lattice_budget;
      return;
    }
    const std::string text = formula_text(world_, f);
    Model model = model_of(spec_text(world_, f));
    const std::optional<Plan> plan = plan_of(model, shape, text);
    if (!plan) return;
    const std::vector<std::array<double, 2>> starts = start_points();
    const auto t0 = std::chrono::steady_clock::now();
    const std::optional<std::vector<double>> lattice = lattice_values(f, stride, starts);
    if (!lattice) return;
    const auto t1 = std::chrono::steady_clock::now();
    const std::optional<std::vector<double>> grid = grid_values(model, *plan, f, starts);
    if (!grid) return;
    note_times(text, *plan, t0, t1);
    ++tally_.compared;
    ++tally_.compared_by_shape[shape];
    if (std::any_of(plan->stages.begin(), plan->stages.end(), [](const PlanStage& st) { return st.recur; }))
      ++tally_.recurrences;
    const double m = margin(f, stride);
    const double below = plan->clock_samples > 0
                             ? lg::longest_window(f) * lg::kTick / static_cast<double>(plan->clock_samples)
                             : 0.0;
    for (std::size_t i = 0; i < starts.size(); ++i)
      compare({text, shape, plan->bound, starts[i][0], starts[i][1], (*grid)[i], (*lattice)[i], m, below});
  }

  // Unbounded windows. The plan of a formula with windows [a, inf) is solved
  // to convergence (docs/convergence.md) and its V(x0, 0) compared with the
  // lattice value of the formula truncated at a horizon H: every [a, inf)
  // that asks for some time of its window (F, U) becomes [a, E], every one
  // that asks it of every time (G, R; polarity counted) [a, 3E], E = the
  // finite horizon + L (lg::truncate_open: no reach can be put off until a
  // safety window has closed). The value is taken only where it equals the
  // value at E = finite horizon + 2L at every start point; else the case
  // has no finite-horizon reference and is skipped and counted
  // (open_unsettled).
  //  - Equal means equal: a lattice value is one of the literal values at
  //    the lattice nodes, and these (the predicates' slopes are 0 or 1,
  //    their offsets multiples of 0.25, the nodes multiples of h = 0.125 or
  //    0.25) are multiples of 0.125: two that differ do so by 0.125 at
  //    least, and the tolerance 1e-9 only absorbs rounding.
  //  - What agreement shows: the truncations at L and 2L (L = 6 s: about
  //    the reach of the predicates' features, |x| <= 3.5, from the start
  //    points |x0| <= 3; the far end of the flat region is 6.5 s from the
  //    farthest start, so a few reach cases there differ and are skipped)
  //    have the same lattice value. Taken as the value of the unbounded
  //    windows: a convergence check of the reference's own, independent of
  //    the solver's criterion and of the planner's truncation (one far end
  //    for every window). Not a proof: a value could stay put from L to 2L
  //    and move later, though on the confined lattice (below) every
  //    feature is within 2L of every start. The margin is that of the
  //    truncated formula (the file comment: its window ends are multiples
  //    of h).
  //  - The grid. The solver integrates a converge stage for up to
  //    converge_max_time (open_.max_time), far past what a box sized by
  //    reach (start + horizon + 0.5) could hold at moderate cost, and a
  //    reach value converges on the box only once its front has crossed
  //    it. So the worlds for unbounded windows (flat_line(), flat_plane())
  //    read the state only through clamp(x, -R, R): clamping a path to the
  //    box |x| <= W (W >= R, per axis) changes none of its predicate values
  //    and leaves it admissible (clamping is 1-Lipschitz), so for every
  //    formula and horizon the value on the whole space equals that of
  //    paths kept in the box. No state beyond the box matters, however long
  //    the solve; W = max(R, start + finite horizon) + 0.5 keeps the finite
  //    stages off the edges as before (what is left is the solver's edge
  //    rule at W, a numerical matter, on data flat there). The lattice game
  //    is confined to the box |x| <= R the same way (exact by the same
  //    argument, and tested).
  //  - A grid solve that has not converged within open_.max_time (rt::
  //    SolveError "has not converged") is skipped and counted,
  //    open_unconverged.
  void check_open(Shape shape, const Phi& f) {
    ++tally_.generated;
    ++tally_.open;
    if (world_.flat <= 0) throw std::logic_error("unbounded windows need a world flat beyond a box");
    if (lg::open_depth(f) > 2) throw std::logic_error("truncate_open's ends are chosen for open windows nested <= 2 deep");
    const int fh = lg::finite_horizon(f);
    const Phi f1 = lg::truncate_open(f, fh + open_.length, 3 * (fh + open_.length));
    const Phi f2 = lg::truncate_open(f, fh + open_.longer, 3 * (fh + open_.longer));
    int stride = 0;
    for (int s : {1, 2})
      if (!stride && s >= open_.finest_stride && lg::windows_divisible(f2, s) && lg::horizon(f2) / s <= open_.max_steps)
        stride = s;
    if (stride == 0) {
      ++tally_.lattice_budget;
      return;
    }
    const std::string text = formula_text(world_, f);
    Model model = model_of(spec_text(world_, f));
    std::optional<Plan> plan = plan_of(model, shape, text);
    if (!plan) return;
    if (open_.drop_converge)
      for (auto& st : plan->stages) st.converge = false;
    const std::vector<std::array<double, 2>> starts = start_points();
    const auto t0 = std::chrono::steady_clock::now();
    const std::optional<std::vector<double>> lattice = lattice_values(f1, stride, starts, open_.lattice_budget);
    if (!lattice) return;
    const std::optional<std::vector<double>> longer = lattice_values(f2, stride, starts, open_.lattice_budget);
    if (!longer) return;
    for (std::size_t i = 0; i < starts.size(); ++i)
      if (std::fabs((*lattice)[i] - (*longer)[i]) > 1e-9) {
        if (++tally_.open_unsettled <= 5)
          tally_.unsettled.push_back(fmt::format("{}  at ({}, {}): {} at L, {} at 2L", text, starts[i][0],
                                                 starts[i][1], (*lattice)[i], (*longer)[i]));
        return;
      }
    const auto t1 = std::chrono::steady_clock::now();
    const std::optional<std::vector<double>> grid = grid_values(model, *plan, f, starts);
    if (!grid) return;
    note_times(text, *plan, t0, t1);
    ++tally_.compared;
    ++tally_.compared_by_shape[shape];
    if (std::any_of(plan->stages.begin(), plan->stages.end(), [](const PlanStage& st) { return st.recur; }))
      ++tally_.recurrences;
    const double m = margin(f, stride);
    // the hand-over clock's step, over the window as the planner truncates it (to at most the finite horizon + 1)
    const double below =
        plan->clock_samples > 0
            ? lg::longest_window(lg::truncate_open(f, fh + 8, fh + 8)) * lg::kTick /
                  static_cast<double>(plan->clock_samples)
            : 0.0;
    for (std::size_t i = 0; i < starts.size(); ++i)
      compare({text, shape, plan->bound, starts[i][0], starts[i][1], (*grid)[i], (*lattice)[i], m, below});
  }

  const Tally& tally() const { return tally_; }

  void report(const std::string& title, double seconds) const {
    const Tally& t = tally_;
    fmt::print("{}, {} ({:.1f} s): {} formulas, {} refused, {} planned exactly, {} as a bound; {} compared "
               "({} skipped: lattice budget); {} start points, {} decisive\n",
               title, world_.name, seconds, t.generated, t.refused, t.exact, t.bound, t.compared, t.lattice_budget,
               t.points, t.decisive);
    if (t.open > 0)
      fmt::print("  unbounded windows: {} formulas; skipped: {} lattice values unsettled (L = {} vs 2L = {}), {} not "
                 "converged on the grid (max time {}){}; longest convergence {:.2f} s; {} recurrences compared\n",
                 t.open, t.open_unsettled, open_.length * lg::kTick, open_.longer * lg::kTick, t.open_unconverged,
                 open_.max_time, open_.drop_converge ? " [negative control: converge dropped]" : "",
                 t.converged_after_max, t.recurrences);
    for (const auto& u : t.unsettled) fmt::print("    unsettled: {}\n", u);
    for (const auto& u : t.unconverged) fmt::print("    not converged: {}\n", u);
    std::string shapes;
    for (const auto& [s, n] : t.compared_by_shape) shapes += fmt::format(" {} {},", shape_name(s), n);
    fmt::print("  compared by shape:{}\n", shapes);
    fmt::print("  lattice games {:.1f} s, grid solves {:.1f} s; slowest {:.2f} s: {}\n", t.lattice_seconds,
               t.solve_seconds, t.slowest_seconds, t.slowest_formula);
    for (const auto& [why, n] : t.refusals)
      fmt::print("  refused {:4} x  {}\n                 e.g. {}\n", n, why, t.refusal_example.at(why));
    fmt::print("  exact plans: V_grid - V_lattice at most {:.4f} beyond the margin ({}); {} points beyond it\n",
               t.worst_excess, t.worst_formula, t.value_outside);
    for (const auto& d : t.outside) fmt::print("    value beyond the margin: {}\n", describe(d));
    fmt::print("  sign disagreements: {}\n", t.disagreements.size());
    for (const auto& d : t.disagreements) fmt::print("    {}\n", describe(d));
  }

 private:
  std::string describe(const Comparison& d) const {
    const std::string at = world_.dims == 1 ? fmt::format("x0 = {:5.2f}", d.x0)
                                            : fmt::format("(x0, y0) = ({:5.2f}, {:5.2f})", d.x0, d.y0);
    const std::string clock = d.below > 0 ? fmt::format(" (+{:.3f} below: clock)", d.below) : "";
    return fmt::format("[{}{}] {}  {}  V_grid = {:8.4f}  V_lattice = {:8.4f}  margin {:.3f}{}", shape_name(d.shape),
                       d.bound ? ", bound" : "", d.formula, at, d.grid, d.lattice, d.margin, clock);
  }

  // Ticks per lattice step: the finer of 1 and 2 that keeps N within the world's; 0 if neither does.
  int lattice_stride(const Phi& f) const {
    for (int s : {1, 2})
      if (lg::windows_divisible(f, s) && lg::horizon(f) / s <= world_.max_steps) return s;
    return 0;
  }

  std::vector<std::array<double, 2>> start_points() const {
    const int n = static_cast<int>(std::lround(world_.start_radius / world_.start_step));
    std::vector<std::array<double, 2>> out;
    for (int i = -n; i <= n; ++i)
      for (int j = world_.dims == 2 ? -n : 0; j <= (world_.dims == 2 ? n : 0); ++j)
        out.push_back({i * world_.start_step, j * world_.start_step});
    return out;
  }

  // The plan, or with --bound under where that plans it; nullopt (tallied) when refused.
  std::optional<Plan> plan_of(const Model& model, Shape shape, const std::string& text) {
    try {
      Plan pl = plan(model, "s", options_);
      ++(pl.bound ? tally_.bound : tally_.exact);
      return pl;
    } catch (const DiagnosticError& e) {
      const std::string why = fmt::format("{:14} | {}", shape_name(shape), refusal_reason(e));
      PlanOptions bounded = options_;
      bounded.bound_under = true;
      try {
        Plan pl = plan(model, "s", bounded);
        ++tally_.bound;
        return pl;
      } catch (const DiagnosticError&) {
        ++tally_.refused;
        if (++tally_.refusals[why] == 1) tally_.refusal_example[why] = text + "\n                   " + first_line(e);
        return std::nullopt;
      }
    }
  }

  // (d + 1) h/2 + 2 dx: the lattice's sampling and rounding, and the grid (file comment).
  double margin(const Phi& f, int stride) const {
    return (lg::temporal_depth(f) + 1) * stride * lg::kTick / 2 + 2 * world_.dx;
  }

  // V_lattice at the start points; nullopt (tallied) when the search is over its budget.
  std::optional<std::vector<double>> lattice_values(const Phi& f, int stride,
                                                    const std::vector<std::array<double, 2>>& starts,
                                                    std::size_t budget = 4'000'000) {
    try {
      lg::LatticeGame game(f, world_.preds, stride, world_.dims, budget, world_.flat);
      std::vector<double> out;
      for (const auto& s : starts) out.push_back(game.value(s[0], s[1]));
      return out;
    } catch (const lg::BudgetExceeded&) {
      ++tally_.lattice_budget;
      return std::nullopt;
    }
  }

  // V(x0, 0) from the plan solved on a grid wide enough that no start point
  // sees its edge within the horizon (unbounded windows: within the finite
  // horizon, on a world flat beyond a box the grid holds: check_open); the
  // start points are grid nodes.
  std::optional<std::vector<double>> grid_values(const Model& model, const Plan& pl, const Phi& f,
                                                 const std::vector<std::array<double, 2>>& starts) {
    const bool open = lg::has_open(f);
    const double horizon = (open ? lg::finite_horizon(f) : lg::horizon(f)) * lg::kTick;
    double half = std::ceil((world_.start_radius + horizon + 0.5) * 4) / 4;
    if (open) half = std::max(half, std::ceil((world_.flat + 0.5) * 4) / 4);
    const auto nodes = static_cast<std::size_t>(std::lround(2 * half / world_.dx)) + 1;
    std::vector<rt::Axis> axes{{"x", -half, half, nodes, false}};
    if (world_.dims == 2) axes.push_back({"y", -half, half, nodes, false});
    DriverOptions opts;
    opts.solver.threads = 1;
    opts.converge.max_time = open_.max_time;
    std::vector<double> answer;
    try {
      const PlanSolution sol = solve_plan(model, pl, opts, axes);
      answer = sol.answer;
      for (const auto& st : sol.stages)
        if (st.convergence) tally_.converged_after_max = std::max(tally_.converged_after_max, st.convergence->time);
    } catch (const rt::SolveError& e) {
      if (open && std::string(e.what()).find("has not converged") != std::string::npos) {
        if (++tally_.open_unconverged <= 5) tally_.unconverged.push_back(formula_text(world_, f) + "\n      " + e.what());
        return std::nullopt;
      }
      ADD_FAILURE() << "solve failed for " << formula_text(world_, f) << ": " << e.what();
      return std::nullopt;
    }
    auto node = [&](double x) {
      const auto i = static_cast<std::size_t>(std::lround((x + half) / world_.dx));
      EXPECT_NEAR(-half + static_cast<double>(i) * world_.dx, x, 1e-9) << "start point off the grid";
      return i;
    };
    std::vector<double> out;
    for (const auto& s : starts) out.push_back(answer[world_.dims == 1 ? node(s[0]) : node(s[0]) * nodes + node(s[1])]);
    return out;
  }

  void note_times(const std::string& text, const Plan& pl, std::chrono::steady_clock::time_point t0,
                  std::chrono::steady_clock::time_point t1) {
    tally_.lattice_seconds += std::chrono::duration<double>(t1 - t0).count();
    tally_.solve_seconds += seconds_since(t1);
    if (seconds_since(t0) > tally_.slowest_seconds) {
      tally_.slowest_seconds = seconds_since(t0);
      tally_.slowest_formula = fmt::format("{} ({} stages)", text, pl.stages.size());
    }
  }

  void compare(const Comparison& d) {
    ++tally_.points;
    if (!d.bound) {
      const double diff = d.grid - d.lattice;
      const double excess = diff >= 0 ? diff - d.margin : -diff - d.margin - d.below;
      if (excess > tally_.worst_excess) {
        tally_.worst_excess = excess;
        tally_.worst_formula = d.formula;
      }
      if (excess > 0 && ++tally_.value_outside <= 20) tally_.outside.push_back(d);
    }
    // exact: the lattice value decides the sign; a bound: V_grid > margin says V_lattice > 0
    const bool decisive = d.bound ? d.grid > d.margin : d.lattice > d.margin + d.below || d.lattice < -d.margin;
    if (!decisive) return;
    ++tally_.decisive;
    const bool disagrees = d.bound ? d.lattice <= 0 : (d.grid > 0) != (d.lattice > 0);
    if (disagrees) tally_.disagreements.push_back(d);
  }

  const World& world_;
  PlanOptions options_;
  OpenSettings open_;
  Tally tally_;
};

/// The checker over `count` generated formulas with a window [a, inf)
/// each (FormulaGenerator::next_open; `open`: the chance of a window being one).
Checker run_generated_open(const World& world, std::uint32_t seed, int count, int max_horizon, const std::string& title,
                           OpenSettings settings = {}, double open = 0.35) {
  const auto t0 = std::chrono::steady_clock::now();
  FormulaGenerator gen(world, seed, max_horizon, 2, open);
  Checker checker(world, {}, settings);
  for (int i = 0; i < count; ++i) {
    auto [shape, f] = gen.next_open();
    checker.check(shape, f);
  }
  checker.report(title, seconds_since(t0));
  return checker;
}

/// The checker over `count` generated formulas (see FormulaGenerator).
Checker run_generated(const World& world, std::uint32_t seed, int count, int max_horizon, const std::string& title,
                      PlanOptions options = {}, int unit = 2) {
  const auto t0 = std::chrono::steady_clock::now();
  FormulaGenerator gen(world, seed, max_horizon, unit);
  Checker checker(world, options);
  for (int i = 0; i < count; ++i) {
    auto [shape, f] = gen.next();
    checker.check(shape, f);
  }
  checker.report(title, seconds_since(t0));
  return checker;
}

#ifndef HJC_CHECKER_SLOW

// ---- fixed formulas, written in time units

int ticks(double t) { return static_cast<int>(std::lround(t / lg::kTick)); }
Phi at(int pred) { return lg::atom(pred); }
Phi Not(Phi f) { return lg::neg(std::move(f)); }
Phi And(Phi f, Phi g) { return lg::conj(std::move(f), std::move(g)); }
Phi Or(Phi f, Phi g) { return lg::disj(std::move(f), std::move(g)); }
Phi F(double lo, double hi, Phi f) { return lg::ev(ticks(lo), ticks(hi), std::move(f)); }
Phi G(double lo, double hi, Phi f) { return lg::alw(ticks(lo), ticks(hi), std::move(f)); }
Phi U(Phi f, double lo, double hi, Phi g) { return lg::until(ticks(lo), ticks(hi), std::move(f), std::move(g)); }
// [lo, inf)
Phi Finf(double lo, Phi f) { return lg::ev(ticks(lo), lg::kOpen, std::move(f)); }
Phi Ginf(double lo, Phi f) { return lg::alw(ticks(lo), lg::kOpen, std::move(f)); }
Phi Uinf(Phi f, double lo, Phi g) { return lg::until(ticks(lo), lg::kOpen, std::move(f), std::move(g)); }
Phi Rinf(Phi f, double lo, Phi g) { return lg::release(ticks(lo), lg::kOpen, std::move(f), std::move(g)); }

/// G[0,8] keep & F[0,4] (A & F[0,4] B): A first, then B within 4 s, `keep` throughout.
Phi a_then_b(int keep) { return And(G(0, 8, at(keep)), F(0, 4, And(at(A), F(0, 4, at(B))))); }

/// The shapes the planner must get right, one formula each, 1-D.
std::vector<std::pair<Shape, Phi>> fixed_line_formulas() {
  return {
      {Shape::nested, F(0, 2, And(at(A), F(0, 2, at(B))))},
      {Shape::nested, U(at(c), 0, 2, And(at(r), F(0, 1.5, at(p))))},
      {Shape::nested, F(0, 1, And(at(r), F(0, 1, G(0, 1, at(p)))))},
      {Shape::nested_under_g, a_then_b(obs)},
      {Shape::nested_under_g, a_then_b(arena)},
      {Shape::nested_under_g, And(G(0, 1, at(obs)), F(0, 2, And(at(r), F(0, 2, at(p)))))},      // G ends inside
      {Shape::nested_under_g, And(G(0, 0.5, at(obs)), F(1, 2, And(at(r), F(0, 2, at(p)))))},    // before
      {Shape::nested_under_g, And(G(0, 3, at(c)), F(1, 2, And(at(p), F(0, 1, at(r)))))},        // after
      {Shape::nested_under_g, And(G(1, 2, at(obs)), F(0, 2, And(at(p), F(0, 1, at(B)))))},      // a > 0
      {Shape::nested_under_g, And(G(0, 3, at(obs)), U(Not(at(p)), 0, 2, And(at(r), F(0, 1, at(q)))))},
      {Shape::point_window, And(G(0, 4, at(obs)), F(2, 2, F(0, 2, at(B))))},
      {Shape::point_window, And(G(0, 2, at(obs)), F(0, 1, F(0, 1, Not(at(obs)))))},
      {Shape::point_window, F(1, 1, And(at(p), F(1, 1, at(r))))},
      {Shape::always_mixed, And(G(0, 3, at(c)), F(1, 2, at(p)))},
      {Shape::always_mixed, Or(U(at(c), 0, 2, at(p)), G(0, 2, at(c)))},
      {Shape::memory, And(G(0, 4, at(arena)), And(F(0, 3, at(A)), F(0, 3, at(r))))},
      {Shape::memory, And(F(0, 2, at(p)), F(1, 3, at(r)))},
      {Shape::disjunction, Or(F(0, 2, And(at(A), F(0, 1, at(r)))), And(G(0, 2, at(obs)), F(0, 2, at(B))))},
      {Shape::negation, Not(Or(U(at(c), 0, 2, at(p)), G(0, 2, at(c))))},
      {Shape::negation, Not(U(at(c), 1, 2, at(p)))},
      {Shape::plain, G(0, 2, F(0, 1, at(p)))},                     // a finite recurrence (the clock, H + T)
      {Shape::plain, G(0, 1.5, F(0, 0.5, at(r)))},
      {Shape::plain, G(0, 2, F(0, 2, at(A)))},
  };
}

/// 2-D: round the wall from a to b, and kin.
std::vector<std::pair<Shape, Phi>> fixed_plane_formulas() {
  return {
      {Shape::nested_under_g, And(G(0, 2, at(wall)), F(0, 1, And(at(g), F(0, 1, at(b)))))},
      {Shape::nested, F(0, 1, And(at(g), F(0, 1, at(a))))},
      {Shape::memory, And(F(0, 2, at(a)), F(0, 2, at(b)))},
      {Shape::always_mixed, And(G(0, 2, at(wall)), F(0, 2, at(b)))},
  };
}

/// G[0,inf) obs & F[0,4] (A & F[0,4] B): A and B lie on either side of the
/// obstacle |x| < 1, so what remains of the G after reaching A forbids B.
Phi obstacle_forever() { return And(Ginf(0, at(obs)), F(0, 4, And(at(A), F(0, 4, at(B))))); }

/// Unbounded windows through each rule, 1-D (flat_line()).
std::vector<std::pair<Shape, Phi>> fixed_open_formulas() {
  return {
      {Shape::plain, Finf(0, at(A))},                                          // reach, from as far as 5 s
      {Shape::plain, Ginf(0, at(c))},                                          // avoid: stay put
      {Shape::plain, Uinf(at(c), 0, at(p))},                                   // reach-avoid
      {Shape::plain, Rinf(at(r), 0, at(arena))},                               // release
      {Shape::plain, Finf(1, at(p))},                                          // a later start
      {Shape::always_mixed, And(Ginf(0, at(obs)), Finf(0, at(B)))},            // reach-always-avoid, blocked from A
      {Shape::always_mixed, And(G(0, 2, at(obs)), Finf(0, at(B)))},            // a finite G beside
      {Shape::always_mixed, Or(Uinf(at(c), 0, at(p)), Ginf(0, at(c)))},        // the weak until
      {Shape::nested, Finf(0, And(at(A), Finf(0, at(B))))},                    // A, then B, whenever
      {Shape::nested, Finf(0, And(at(r), F(0, 1, at(p))))},                    // a finite window inside
      {Shape::nested, F(0, 2, And(at(A), Finf(0, at(B))))},                    // ... and outside
      {Shape::memory, And(Finf(0, at(A)), Finf(0, at(B)))},                    // both, in either order
      {Shape::memory, And(Ginf(0, at(arena)), And(Finf(0, at(r)), F(0, 3, at(p))))},
      {Shape::negation, Not(Finf(0, at(A)))},                                  // Lemma 2
      {Shape::negation, Not(Or(Uinf(at(c), 0, at(p)), Ginf(0, at(c))))},
      {Shape::nested_under_g, obstacle_forever()},                             // beside an unbounded G: obs forever
      {Shape::nested_under_g, And(Ginf(0, at(arena)), F(0, 2, And(at(r), F(0, 2, at(p)))))},
      {Shape::nested_under_g, And(Ginf(1, at(c)), F(0, 2, And(at(q), F(0, 1, at(p)))))},  // a G that starts later
      {Shape::plain, Ginf(0, F(0, 2, at(A)))},                                 // recurrence: A every 2 s (clock)
      {Shape::plain, Ginf(0, F(0, 1, at(p)))},                                 // ... p every second
      {Shape::always_mixed, And(Ginf(0, at(arena)), Ginf(0, F(0, 1, at(r))))}, // ... within the arena
  };
}

Checker run_fixed(const World& world, const std::vector<std::pair<Shape, Phi>>& formulas, const std::string& title,
                  PlanOptions options = {}, OpenSettings open = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  Checker checker(world, options, open);
  for (const auto& [shape, f] : formulas) checker.check(shape, f);
  checker.report(title, seconds_since(t0));
  return checker;
}

double lattice_value(const Phi& f, double x0, int stride) {
  lg::LatticeGame game(f, line().preds, stride, 1);
  return game.value(x0);
}

// Values known by hand, from the literal enumeration and from the search.
TEST(LatticeGame, KnownValues) {
  const auto& preds = line().preds;
  // F[0,2] p from x = 0, 1 from p's centre: there at t = 1, 0.5.
  EXPECT_DOUBLE_EQ(lg::max_over_paths(F(0, 2, at(p)), preds, 2, 1, 0), 0.5);
  EXPECT_DOUBLE_EQ(lattice_value(F(0, 2, at(p)), 0, 1), 0.5);
  // A now, B at t = 4: 0.25 ...
  EXPECT_DOUBLE_EQ(lattice_value(a_then_b(arena), -2, 2), 0.25);
  // ... but obs = |x| - 1 blocks the way from A to B: crossing x = 0 costs -1.
  EXPECT_DOUBLE_EQ(lattice_value(a_then_b(obs), -2, 2), -1);
  // G[0,2] obs & F[0,1] F[0,1] !obs: both at once only on |x| = 1, 0 at best.
  const Phi both = And(G(0, 2, at(obs)), F(0, 1, F(0, 1, Not(at(obs)))));
  EXPECT_DOUBLE_EQ(lg::max_over_paths(both, preds, 2, 1, 1.5), 0);
  EXPECT_DOUBLE_EQ(lattice_value(both, 1.5, 1), 0);
  // c U[1,2] p from x = -1: c up to the reach of p's centre at t = 2, 0.5 all along.
  EXPECT_DOUBLE_EQ(lattice_value(U(at(c), 1, 2, at(p)), -1, 1), 0.5);
  // 2-D: from a's centre to b's, 0.5 clear of the wall, goes round its lower
  // end by (-1, -1.5) and (1, -1.5): 1.5 + 2 + 1.5 s in the max-norm. The
  // lattice sees the wall only at the sample times and cuts each of the two
  // corners by a diagonal step (h = 0.25): 4.5 s suffice there, 4 do not.
  auto round_the_wall = [](double T) {
    return lg::LatticeGame(And(G(0, T, at(wall)), F(0, T, at(b))), plane().preds, 2, 2).value(-1.5, 0);
  };
  EXPECT_DOUBLE_EQ(round_the_wall(5), 0.5);
  EXPECT_DOUBLE_EQ(round_the_wall(4.5), 0.5);
  EXPECT_LT(round_the_wall(4), 0.5);
}

// The search over formula progression equals the literal enumeration of all
// paths, exactly, on generated formulas of every shape: 1-D with N <= 8,
// 2-D with N <= 4.
TEST(LatticeGame, SearchEqualsPathEnumeration) {
  int compared = 0;
  auto agree = [&](const World& w, int max_horizon, int count, const std::vector<std::array<double, 2>>& starts) {
    FormulaGenerator gen(w, 20240601u, max_horizon);
    for (int i = 0; i < count; ++i) {
      auto [shape, f] = gen.next();
      lg::LatticeGame game(f, w.preds, 2, w.dims);
      for (const auto& s : starts) {
        ASSERT_EQ(game.value(s[0], s[1]), lg::max_over_paths(f, w.preds, 2, w.dims, s[0], s[1]))
            << w.name << " " << shape_name(shape) << ": " << formula_text(w, f) << " at " << s[0] << ", " << s[1];
        ++compared;
      }
    }
  };
  agree(line(), 16, 240, {{-2.5, 0}, {-1, 0}, {0, 0}, {0.5, 0}, {2, 0}});
  agree(plane(), 8, 60, {{-1.5, 0}, {0, -1}, {0.5, 0.5}});
  fmt::print("  {} (formula, start) pairs: search == enumeration\n", compared);
}

// The search confined to the box of a world flat beyond it (the lattice the
// unbounded windows use) equals the literal enumeration of all paths,
// unconfined: generated formulas with windows [a, inf), truncated 0.25 and
// 0.5 past their finite horizon, from start points whose paths leave the box.
TEST(LatticeGame, ConfinedSearchEqualsPathEnumeration) {
  int compared = 0, confined = 0;
  auto agree = [&](const World& w, int max_steps, int count, const std::vector<std::array<double, 2>>& starts) {
    FormulaGenerator gen(w, 20240602u, max_steps / 2, 2, 0.4);
    for (int i = 0; i < count;) {
      auto [shape, open] = gen.next_open();
      const int fh = lg::finite_horizon(open);
      const Phi f = lg::truncate_open(open, fh + 2, fh + 4);
      if (lg::horizon(f) > 2 * max_steps) continue;
      ++i;
      lg::LatticeGame game(f, w.preds, 2, w.dims, 4'000'000, w.flat);
      for (const auto& s : starts) {
        ASSERT_EQ(game.value(s[0], s[1]), lg::max_over_paths(f, w.preds, 2, w.dims, s[0], s[1]))
            << w.name << " " << shape_name(shape) << ": " << formula_text(w, f) << " at " << s[0] << ", " << s[1];
        ++compared;
        confined += std::max(std::fabs(s[0]), std::fabs(s[1])) + lg::horizon(f) * lg::kTick > w.flat;
      }
    }
  };
  agree(flat_line(), 8, 160, {{-3, 0}, {-2, 0}, {0.5, 0}, {2.75, 0}, {3, 0}});
  agree(flat_plane(), 4, 40, {{-2.25, 1.5}, {2, -2}, {0, 0}});
  fmt::print("  {} (formula, start) pairs: confined search == enumeration ({} with paths leaving the box)\n",
             compared, confined);
  EXPECT_GT(confined, compared / 4);
}

// The seeded default run: the fixed shapes and generated formulas agree in
// sign wherever the lattice value is decisive, and bound plans stay below.
TEST(ExactnessChecker, FixedShapesAgree) {
  const Tally line_tally = run_fixed(line(), fixed_line_formulas(), "fixed shapes").tally();
  EXPECT_EQ(line_tally.refused, 0);
  EXPECT_EQ(line_tally.disagreements.size(), 0u) << "see the report above";
  const Tally plane_tally = run_fixed(plane(), fixed_plane_formulas(), "fixed shapes").tally();
  EXPECT_EQ(plane_tally.refused, 0);
  EXPECT_EQ(plane_tally.disagreements.size(), 0u) << "see the report above";
}

TEST(ExactnessChecker, GeneratedFormulasAgree) {
  const Tally t = run_generated(line(), 7u, 1200, line().max_steps, "generated").tally();
  EXPECT_GT(t.compared, 900);
  EXPECT_GT(t.decisive, 15000);
  EXPECT_EQ(t.disagreements.size(), 0u) << "see the report above";
}

// The checker has teeth: with the old rule for a nested target beside an
// outer G (a min of separately solved values) it disagrees, on the fixed
// blocked A-to-B formula (V(-2) = -1, the min of values +0.23) and on
// generated formulas of that shape.
TEST(ExactnessChecker, NegativeControlNestedMin) {
  PlanOptions old_rule;
  old_rule.negative_control_nested_min = true;
  const Tally fixed = run_fixed(line(), {{Shape::nested_under_g, a_then_b(obs)}}, "negative control", old_rule).tally();
  EXPECT_GE(fixed.disagreements.size(), 1u);
  const auto t0 = std::chrono::steady_clock::now();
  FormulaGenerator gen(line(), 11u, line().max_steps);
  Checker checker(line(), old_rule);
  for (int i = 0; i < 300; ++i) checker.check(Shape::nested_under_g, gen.of_shape(Shape::nested_under_g));
  checker.report("negative control, generated nested-under-G", seconds_since(t0));
  EXPECT_GE(checker.tally().disagreements.size(), 1u);
  // beside an unbounded G too: the nested target without G[0,inf) obs carried in crosses the obstacle
  OpenSettings fine;
  fine.finest_stride = 1;
  const Tally open = run_fixed(flat_line(), {{Shape::nested_under_g, obstacle_forever()}},
                               "negative control, beside an unbounded G", old_rule, fine).tally();
  EXPECT_GE(open.disagreements.size(), 1u);
}

// Recurrences through the clock (docs/recurrence.md), generated: unbounded
// (solved to convergence, against the lattice truncated at two horizons)
// and finite (H + T). The worlds let the controller stand still, so the
// value is mostly the first window's; tests/e2e/test_recurrence.cpp has the
// forced motion where it is not.
TEST(ExactnessChecker, RecurrencesAgree) {
  const auto t0 = std::chrono::steady_clock::now();
  FormulaGenerator gen(flat_line(), 53u, 16, 2, 0.35);
  Checker checker(flat_line(), {}, {});
  for (int i = 0; i < 120; ++i) checker.check(Shape::plain, gen.recurrence());
  checker.report("generated recurrences", seconds_since(t0));
  const Tally& t = checker.tally();
  EXPECT_EQ(t.disagreements.size(), 0u) << "see the report above";
  EXPECT_GE(t.compared, 90);
  EXPECT_GE(t.recurrences, 60);
}

// Unbounded windows [a, inf) (Checker::check_open): the fixed shapes, and
// generated formulas (a window not a point is [a, inf) with chance 0.35,
// at least one per formula, at most two nested) through every shape the
// generator has: reach-avoid, reach-always-avoid, nested targets, Lemma 2
// negations, memory conjunctions, nested targets beside an unbounded G,
// recurrences. Refusals are counted (a temporal target in a memory, a
// recurrence that starts later, ...); so are the cases with no
// finite-horizon reference (lattice values at L and 2L differ) and the grid
// solves that do not converge. Enough cases must be decided that the test
// cannot pass vacuously.
// The default run takes h = 0.25 for the generated ones (h = 0.125, and
// twice the steps, costs several times as much; the slow run takes it).
TEST(ExactnessChecker, UnboundedWindowsAgree) {
  OpenSettings fine;
  fine.finest_stride = 1;
  const Tally fixed = run_fixed(flat_line(), fixed_open_formulas(), "fixed unbounded shapes", {}, fine).tally();
  EXPECT_EQ(fixed.disagreements.size(), 0u) << "see the report above";
  EXPECT_GE(fixed.compared, 12);
  EXPECT_GE(fixed.recurrences, 3);  // G[0,inf) F[0,T] S through the clock
  const Tally t = run_generated_open(flat_line(), 31u, 2000, 16, "generated, unbounded windows").tally();
  EXPECT_EQ(t.disagreements.size(), 0u) << "see the report above";
  EXPECT_GE(t.recurrences, 1);
  EXPECT_GE(t.compared, 1500);
  EXPECT_GE(t.decisive, 20000);
  OpenSettings planar;  // 2-D: a shorter L (the box is 5 s across), a shorter longest solve
  planar.length = 32;
  planar.longer = 64;
  planar.max_steps = 200;
  planar.max_time = 16;
  const Tally p = run_generated_open(flat_plane(), 41u, 16, 8, "generated, unbounded windows", planar).tally();
  EXPECT_EQ(p.disagreements.size(), 0u) << "see the report above";
  EXPECT_GE(p.compared, 8);
}

// The checker has teeth for unbounded windows: the same plans solved with
// the planner's far end (finite horizon + 1) as a real end, not to
// convergence (what a solver that ignored PlanStage::converge would give),
// disagree with the lattice's converged values: on F[0,inf) A from x0 = 3
// (V = 0.25; cut at 1 s: 0.25 - 4) and on generated formulas.
TEST(ExactnessChecker, NegativeControlUnboundedCut) {
  OpenSettings cut;
  cut.drop_converge = true;
  cut.finest_stride = 1;  // h = 0.125: the margin 0.175 leaves V = 0.25 decisive
  const Tally fixed = run_fixed(flat_line(), {{Shape::plain, Finf(0, at(A))}}, "negative control", {}, cut).tally();
  cut.finest_stride = 2;
  EXPECT_GE(fixed.disagreements.size(), 1u);
  const Tally t = run_generated_open(flat_line(), 37u, 60, 16, "negative control, generated unbounded", cut).tally();
  EXPECT_GE(t.disagreements.size(), 1u);
}

#else

// 20,000 formulas of horizon <= 4 (h = 0.125), 5,000 with windows in half
// seconds and horizon <= 8 (h = 0.25 where needed), 600 in 2-D.
TEST(ExactnessCheckerSlow, GeneratedFormulasAgree) {
  const int n = line().max_steps;
  const Tally short_h = run_generated(line(), 1009u, 20000, n, "generated, horizon <= 4").tally();
  EXPECT_EQ(short_h.disagreements.size(), 0u) << "see the report above";
  const Tally long_h = run_generated(line(), 2027u, 5000, 2 * n, "generated, half seconds, horizon <= 8", {}, 4).tally();
  EXPECT_EQ(long_h.disagreements.size(), 0u) << "see the report above";
  const Tally planar = run_generated(plane(), 3001u, 600, 2 * plane().max_steps, "generated").tally();
  EXPECT_EQ(planar.disagreements.size(), 0u) << "see the report above";
}

// Unbounded windows: 1,500 1-D formulas with finite parts up to 4 s at
// h = 0.125 where the lattice allows it, 6,000 up to 2 s at h = 0.25, and
// 60 2-D ones.
TEST(ExactnessCheckerSlow, UnboundedWindowsAgree) {
  OpenSettings fine;
  fine.finest_stride = 1;
  const Tally t = run_generated_open(flat_line(), 4001u, 1500, 32, "generated, unbounded windows", fine).tally();
  EXPECT_EQ(t.disagreements.size(), 0u) << "see the report above";
  EXPECT_GE(t.compared, 1000);
  const Tally many = run_generated_open(flat_line(), 4507u, 6000, 16, "generated, unbounded windows").tally();
  EXPECT_EQ(many.disagreements.size(), 0u) << "see the report above";
  EXPECT_GE(many.compared, 4500);
  OpenSettings planar;
  planar.length = 32;
  planar.longer = 64;
  planar.max_steps = 200;
  planar.max_time = 16;
  const Tally p = run_generated_open(flat_plane(), 5003u, 60, 8, "generated, unbounded windows", planar).tally();
  EXPECT_EQ(p.disagreements.size(), 0u) << "see the report above";
}

#endif

}  // namespace
}  // namespace hjc::test
