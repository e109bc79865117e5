#pragma once
// The typed model of a spec file: what build_model() produces and the planner reads.
//
// Invariants (established by build_model(), relied on by plan() and lower()):
//  - every name is resolved: an Expr contains only numbers, state axes (by
//    index), t, control / disturbance components (by flat index), named
//    wrappers (a `pred` or `let` name kept for printing) and, in plans only,
//    references to stage values; parameters, lets and hill() are inlined and
//    shapes are lowered to signed-distance expressions (positive inside);
//  - every expression is scalar (vectors were flattened by build_model());
//  - the dynamics are split as x_i' = f0_i(x, t) + sum_j G_ij(x, t) u_j +
//    sum_k D_ik(x, t) d_k, proved by symbolic differentiation: f0, G and D
//    contain no input;
//  - every spec's formula is in negation normal form: `not`, `implies` are
//    gone, negation sits on predicates only (as the negated expression);
//  - every Expr and Formula node keeps the SourceSpan it came from (invalid
//    for nodes the compiler made up, e.g. +-inf tubes).

#include "compiler/model/solve_block.hpp"
#include "grammar/source.hpp"

#include <fmt/format.h>

#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hjc {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------
// Expressions

enum class Op {
  constant,     // value
  state,        // state axis `index` (name kept in `name`)
  time,         // t
  control,      // control component `index` (flat over all control vectors)
  disturbance,  // disturbance component `index`
  stage_value,  // plans only: V of stage `index`, at time `at` (nullopt: the current t, lockstep)
  named,        // args[0], printed as `name` (a pred or let)
  neg, abs, sqrt, exp, log, sin, cos, tan,  // unary
  add, sub, mul, div, pow, atan2,           // binary
  min, max, norm,                           // n-ary (norm: Euclidean norm of the args)
  piecewise,    // pieces over args[0] (the variable, usually t); outside every piece: the nearest (piece_at)
  polygon_sdf,  // signed distance to the polygon `vertices` in the plane of states `axes`, > 0 inside
};

struct ExprNode;
using ExprRef = std::shared_ptr<const ExprNode>;

/// A scalar expression: an immutable, shared tree. Builders fold constants
/// and the identities that keep the value (x + 0, 1 * x, min(+inf, x), ...).
class Expr {
 public:
  Expr();  // the constant 0
  explicit Expr(ExprRef node) : node_(std::move(node)) {}

  const ExprNode& operator*() const { return *node_; }
  const ExprNode* operator->() const { return node_.get(); }
  const ExprRef& ref() const { return node_; }

  static Expr number(double v, SourceSpan span = {});
  static Expr inf() { return number(kInfinity); }
  static Expr neg_inf() { return number(-kInfinity); }
  static Expr state(std::size_t index, std::string name, SourceSpan span = {});
  static Expr time(SourceSpan span = {});
  static Expr control(std::size_t index, std::string name, SourceSpan span = {});
  static Expr disturbance(std::size_t index, std::string name, SourceSpan span = {});
  static Expr stage_value(std::size_t stage, std::optional<double> at);
  static Expr named(std::string name, Expr body, SourceSpan span = {});
  static Expr unary(Op op, Expr a, SourceSpan span = {});
  static Expr binary(Op op, Expr a, Expr b, SourceSpan span = {});
  static Expr nary(Op op, std::vector<Expr> args, SourceSpan span = {});
  using Piece = struct ExprPiece;
  static Expr piecewise(Expr variable, std::vector<Piece> pieces, SourceSpan span = {});
  static Expr polygon_sdf(std::vector<std::size_t> axes, std::vector<std::vector<double>> vertices,
                          SourceSpan span = {});

  bool is_constant() const;
  std::optional<double> constant() const;  // the value when is_constant()
  bool is_constant(double v) const;
  const SourceSpan& span() const;

 private:
  ExprRef node_;
};

/// `value on [lo, hi)` of a piecewise function.
struct ExprPiece {
  double lo = 0, hi = 0;
  bool lo_closed = true, hi_closed = false;
  Expr value;
};

struct ExprNode {
  Op op = Op::constant;
  double value = 0;                  // constant
  std::size_t index = 0;             // state / control / disturbance / stage_value
  std::optional<double> at;          // stage_value
  std::string name;                  // state / control / disturbance / named
  std::vector<Expr> args;
  std::vector<Expr::Piece> pieces;   // piecewise
  std::vector<std::size_t> axes;     // polygon_sdf
  std::vector<std::vector<double>> vertices;  // polygon_sdf
  SourceSpan span;
};

Expr operator+(const Expr& a, const Expr& b);
Expr operator-(const Expr& a, const Expr& b);
Expr operator*(const Expr& a, const Expr& b);
Expr operator/(const Expr& a, const Expr& b);
Expr operator-(const Expr& a);
Expr min(const Expr& a, const Expr& b);
Expr max(const Expr& a, const Expr& b);
Expr min(std::vector<Expr> args);
Expr max(std::vector<Expr> args);

/// The index of the piece that holds `v`: the first whose range contains
/// it, else (v outside every range: beyond the horizon, or rounding at its
/// ends) the nearest. The one rule of both evaluators (evaluate() here and
/// the grid evaluator of lowering); docs/language.md states it.
std::size_t piece_at(const std::vector<ExprPiece>& pieces, double v);

/// What an expression depends on.
struct ExprDeps {
  bool state = false, time = false, control = false, disturbance = false;
  bool stage_lockstep = false;   // a stage value at the current t
  bool stage_fixed = false;      // a stage value at a fixed time
  std::vector<std::size_t> stages;  // every referenced stage (sorted, unique)
  std::vector<std::size_t> states;  // every state axis it reads (sorted, unique)
};
ExprDeps deps(const Expr& e);

/// The points of t where `e` may jump: piece boundaries of piecewise
/// functions of t (sorted, unique).
std::vector<double> jump_times(const Expr& e);

/// d e / d v where v is control (`role` = Op::control) or disturbance
/// component `index`. Returns nullopt where e is not differentiable in v
/// (abs, min, max, norm, piecewise of an argument that depends on v).
std::optional<Expr> derivative(const Expr& e, Op role, std::size_t index);

/// e with every control and disturbance component replaced by 0.
Expr zero_inputs(const Expr& e);

/// e with every `named` wrapper removed (structural comparison ignores them).
Expr strip_names(const Expr& e);

/// e on the time slice (t0, t1): every piecewise function of t whose range
/// holds the slice replaced by that piece, constants refolded. After the
/// planner splits stages at jump times (Algorithm 1) this turns coefficients
/// such as `omega(t) * u[0]` into constants or fields on each slice.
Expr restrict_to_slice(const Expr& e, double t0, double t1);

/// e with every stage reference `from` -> `to(from, at)` (used when splitting
/// stages at jump times).
Expr map_stage_refs(const Expr& e, const std::function<Expr(std::size_t, std::optional<double>)>& to);

/// Readable infix text (preds by name, `u[0]`, `V3(x, 40)`).
std::string to_string(const Expr& e);
/// Text with every named wrapper expanded (the key of structural equality).
std::string structural_key(const Expr& e);

/// Evaluates e at one point (states x, time t, inputs u, d); stage values are
/// taken from `stage` (may be null: then a stage reference is NaN).
double evaluate(const Expr& e, const std::vector<double>& x, double t, const std::vector<double>& u = {},
                const std::vector<double>& d = {},
                const std::function<double(std::size_t, std::optional<double>)>* stage = nullptr);

// ---------------------------------------------------------------------------
// Formulas (negation normal form)

/// [lo, hi], or [lo, inf) when hi is +inf (unbounded(): solved to convergence).
struct Interval {
  double lo = 0, hi = 0;
  SourceSpan span;
  /// hi is the planner's far end standing for inf (plan/unbounded.hpp):
  /// printed as [lo, inf).
  bool far_end = false;
  bool unbounded() const { return hi == std::numeric_limits<double>::infinity(); }
  friend bool operator==(const Interval& a, const Interval& b) { return a.lo == b.lo && a.hi == b.hi; }
};

enum class FormulaKind { constant, pred, and_, or_, until, release, eventually, always };

struct FormulaNode;
using Formula = std::shared_ptr<const FormulaNode>;

struct FormulaNode {
  FormulaKind kind = FormulaKind::constant;
  bool value = true;          // constant
  Expr pred;                  // pred: robustness expression of (x, t)
  Interval interval;          // until, release, eventually, always
  std::vector<Formula> args;  // and/or: n-ary; until/release: {left, right}; F/G: {body}
  SourceSpan span;            // the whole subformula
  SourceSpan op_span;         // the operator token
};

namespace formula {
Formula constant(bool v, SourceSpan span = {});
Formula pred(Expr e, SourceSpan span = {});
Formula conj(std::vector<Formula> args, SourceSpan span = {});
Formula disj(std::vector<Formula> args, SourceSpan span = {});
Formula until(Formula a, Formula b, Interval i, SourceSpan span = {}, SourceSpan op = {});
Formula release(Formula a, Formula b, Interval i, SourceSpan span = {}, SourceSpan op = {});
Formula eventually(Formula a, Interval i, SourceSpan span = {}, SourceSpan op = {});
Formula always(Formula a, Interval i, SourceSpan span = {}, SourceSpan op = {});
}  // namespace formula

/// True when f contains no temporal operator (its value is its robustness).
bool is_state_formula(const Formula& f);
/// The robustness of a state formula as an expression (min/max of preds).
Expr state_expr(const Formula& f);
/// Negation, kept in NNF (De Morgan, duals of U/R and F/G, -p).
Formula negate(const Formula& f);
/// The end of the formula's horizon (sup of the times it looks at).
double horizon(const Formula& f);
std::string to_string(const Formula& f);
std::string structural_key(const Formula& f);

// ---------------------------------------------------------------------------
// The system and the model

struct StateAxisIR {
  std::string name;
  double lo = 0, hi = 1;
  std::size_t nodes = 2;
  bool periodic = false;
  SourceSpan span;
  SourceSpan nodes_span;  // the node count as written
};

/// One declared input vector (`control uA[2] in ball(0, 1)`), a factor of
/// the product set, covering flat components [offset, offset + size).
struct InputIR {
  enum class SetKind { box, ball };
  std::string name;
  bool scalar = false;  // declared without [n]
  std::size_t offset = 0, size = 1;
  SetKind set = SetKind::box;
  std::vector<double> lo, hi;  // box
  std::vector<double> center;  // ball
  double radius = 0;           // ball
  SourceSpan span;
};

struct System {
  std::string name;
  std::vector<StateAxisIR> states;
  std::vector<InputIR> controls, disturbances;
  std::size_t nu = 0, nd = 0;
  std::vector<Expr> rhs;  // x_i' as written (inlined)
  std::vector<Expr> f0;   // n
  std::vector<Expr> G;    // n * nu, row-major
  std::vector<Expr> D;    // n * nd, row-major
  std::vector<double> jump_times;  // of f0, G, D (sorted, unique)
  bool time_varying = false;       // any coefficient depends on t
  SourceSpan span;

  std::size_t dims() const { return states.size(); }
  const Expr& g(std::size_t i, std::size_t j) const { return G[i * nu + j]; }
  const Expr& dcoef(std::size_t i, std::size_t k) const { return D[i * nd + k]; }
};

struct PredicateIR {
  std::string name;
  Expr body;
  SourceSpan span;
};

struct SpecIR {
  std::string name;
  Formula formula;  // NNF
  SourceSpan span;
};

struct Model {
  std::shared_ptr<const SourceFile> source;
  System system;
  std::vector<PredicateIR> preds;
  std::vector<SpecIR> specs;
  std::vector<SolveBlock> solve_blocks;  // in file order
  std::vector<Diagnostic> warnings;      // validate()'s (e.g. an unknown solve setting)

  const SpecIR* find_spec(const std::string& name) const;
};

/// Readable multi-line text of the model (for tests and debugging).
std::string to_string(const System& s);
std::string to_string(const Model& m);

}  // namespace hjc

template <>
struct fmt::formatter<hjc::Expr> : fmt::formatter<std::string> {
  auto format(const hjc::Expr& e, format_context& ctx) const {
    return fmt::formatter<std::string>::format(hjc::to_string(e), ctx);
  }
};
template <>
struct fmt::formatter<hjc::Formula> : fmt::formatter<std::string> {
  auto format(const hjc::Formula& f, format_context& ctx) const {
    return fmt::formatter<std::string>::format(hjc::to_string(f), ctx);
  }
};
template <>
struct fmt::formatter<hjc::Model> : fmt::formatter<std::string> {
  auto format(const hjc::Model& m, format_context& ctx) const {
    return fmt::formatter<std::string>::format(hjc::to_string(m), ctx);
  }
};
