#pragma once
// The syntax tree of a spec file: what the parser produces and check() reads.
//
// Invariants (established by parse(), relied on by every later pass):
//  - every node has a valid SourceSpan into SpecFile::source (spans of
//    dropped parentheses are not kept: a parenthesised node's span is the
//    span of what is inside the parentheses);
//  - the tree is plain values: copying a SpecFile deep-copies it, and nodes
//    own their children (std::vector), so no pointer needs fixing up;
//  - nesting depth is bounded (kMaxNesting, kMaxTreeDepth in grammar/detail/tree.hpp), so recursive passes over
//    the tree cannot overflow the stack;
//  - arithmetic and formulas are separate: an Expr never contains a Formula
//    (a formula atom is an Expr: a name of a `pred`, a comparison, or a
//    real-valued expression meaning "expr > 0").
//  - the parser checks only syntax and the shape of constructs (a `box` set
//    has two arguments, ...); names, sizes, intervals and the rest are
//    checked by compiler/build/validate.hpp.

#include "grammar/source.hpp"

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hjc::ast {

enum class UnaryOp { neg };                          // -e
enum class BinaryOp { add, sub, mul, div, pow };     // + - * / ^
enum class CompareOp { lt, le, gt, ge };             // < <= > >=

struct Piece;

/// An arithmetic (or shape) expression.
struct Expr {
  enum class Kind {
    number,     // `number`
    name,       // `name`: a state, parameter, let, pred, input, `t`, `pi`
    index,      // name[args[0]]: `u[0]`; `name` is the vector's name
    call,       // name(args...): functions, shapes (box, ball, union, ...), parameter functions
    unary,      // unary_op args[0]
    binary,     // args[0] binary_op args[1]
    compare,    // args[0] compare_op args[1]; only at the top of a predicate / atom
    vector,     // [args...]
    piecewise,  // piecewise { pieces }
  };

  Kind kind = Kind::number;
  SourceSpan span;
  double number = 0;                   // number: its value (finite; +inf only as an interval's `inf`)
  std::string name;                    // name / index / call
  SourceSpan name_span;                // index / call: the name alone
  UnaryOp unary_op = UnaryOp::neg;     // unary
  BinaryOp binary_op = BinaryOp::add;  // binary
  CompareOp compare_op = CompareOp::lt;  // compare
  std::vector<Expr> args;              // operands, call arguments, vector elements, index
  std::vector<std::string> arg_names;  // call: one per argument, "" when positional
  std::vector<Piece> pieces;           // piecewise, in source order
};

/// `value on [lo, hi)` inside `piecewise { ... }`: `lo_closed` is '[' vs '(',
/// `hi_closed` is ']' vs ')'.
struct Piece {
  Expr value;
  Expr lo;
  Expr hi;
  bool lo_closed = true;
  bool hi_closed = false;
  SourceSpan span;
};

/// A time interval `[lo, hi]` or `[lo : hi]` of a temporal operator; bounds
/// are constant expressions (validate() checks 0 <= lo <= hi). `[lo, inf)`
/// is unbounded: hi is the number +inf, spanning the word `inf`.
struct Interval {
  Expr lo;
  Expr hi;
  SourceSpan span;
  /// `[lo, inf)`.
  bool unbounded() const { return hi.kind == Expr::Kind::number && hi.number == std::numeric_limits<double>::infinity(); }
};

/// A timed STL formula as written (not yet in negation normal form).
struct Formula {
  enum class Kind {
    atom,        // `atom`: pred name, comparison, or expression meaning > 0
    constant,    // true / false: `value`
    not_,        // !args[0]
    and_,        // args[0] & args[1]
    or_,         // args[0] | args[1]
    implies,     // args[0] -> args[1]
    until,       // args[0] U[interval] args[1]
    release,     // args[0] R[interval] args[1]
    eventually,  // F[interval] args[0]
    always,      // G[interval] args[0]
  };

  Kind kind = Kind::constant;
  SourceSpan span;
  bool value = true;        // constant
  Expr atom;                // atom
  Interval interval;        // until, release, eventually, always
  SourceSpan op_span;       // the operator token (for diagnostics about it)
  std::vector<Formula> args;
};

/// `name in [lo, hi] nodes n [periodic]` inside `state { }`.
struct StateAxis {
  std::string name;
  SourceSpan name_span;
  Expr lo;
  Expr hi;
  std::int64_t nodes = 0;
  SourceSpan nodes_span;
  bool periodic = false;
  SourceSpan span;
};

/// `param name = expr` or `param name(t) = expr` (a function of time).
struct Param {
  std::string name;
  SourceSpan name_span;
  std::vector<std::string> params;  // empty for a constant; {"t"} for a function of t
  std::vector<SourceSpan> param_spans;
  Expr value;
  SourceSpan span;
};

/// The set an input ranges over.
struct InputSet {
  enum class Kind {
    box,       // box(lo, hi)          (also box(lo = .., hi = ..))
    ball,      // ball(center, radius) (also ball(center = .., radius = ..))
    interval,  // [lo, hi]: a 1-D box
  };
  Kind kind = Kind::box;
  Expr lo;      // box, interval
  Expr hi;      // box, interval
  Expr center;  // ball
  Expr radius;  // ball
  SourceSpan span;
};

enum class InputRole { control, disturbance };

/// `control u[2] in set` / `disturbance d in set`. Several declarations of
/// one role form a product set, in declaration order.
struct Input {
  InputRole role = InputRole::control;
  std::string name;
  SourceSpan name_span;
  std::optional<std::int64_t> size;  // u[n]: n; a scalar input has none
  SourceSpan size_span;
  InputSet set;
  SourceSpan span;
};

/// `x' = expr` inside `dynamics { }`.
struct Equation {
  std::string state;
  SourceSpan state_span;
  Expr rhs;
  SourceSpan span;
};

/// `system name { ... }`; blocks of one kind may repeat and are concatenated
/// in source order.
struct System {
  std::string name;
  SourceSpan name_span;
  std::vector<StateAxis> states;
  std::vector<Param> params;
  std::vector<Input> inputs;
  std::vector<Equation> dynamics;
  SourceSpan span;
};

/// `let name = expr` (a constant, vector or shape) and `pred name = expr`.
struct Definition {
  std::string name;
  SourceSpan name_span;
  Expr value;
  SourceSpan span;
};

/// `spec name = formula`.
struct Spec {
  std::string name;
  SourceSpan name_span;
  Formula formula;
  SourceSpan span;
};

/// `output "path" [at t1, t2, ... | every dt]` inside `solve { }`.
struct Output {
  std::string path;
  SourceSpan path_span;
  std::vector<Expr> times;     // `at t1, t2, ...` (empty: not given)
  std::optional<Expr> every;   // `every dt`: the time between snapshots
  SourceSpan span;
};

/// A free-form solver setting `key value` inside `solve { }`, for keys the
/// grammar does not model itself (e.g. `threads 4`, `dissipation local`).
struct Setting {
  std::string key;
  SourceSpan key_span;
  std::string value;  // identifier, number or string text as written (strings unquoted)
  SourceSpan value_span;
  SourceSpan span;
};

/// `solve [spec_name] { scheme weno5 rk3 cfl 0.75; output "f.h5" at 0, 5 }`.
/// An empty `spec` means the block applies to every spec.
struct Solve {
  std::string spec;
  SourceSpan spec_span;
  std::string scheme;       // spatial scheme (e.g. "weno5"), "" = default
  SourceSpan scheme_span;
  std::string integrator;   // time integrator (e.g. "rk3"), "" = default
  SourceSpan integrator_span;
  std::optional<double> cfl;
  SourceSpan cfl_span;
  std::vector<Output> outputs;
  std::vector<Setting> settings;
  SourceSpan span;
};

/// One parsed spec file. `source` owns the text every span points into.
struct SpecFile {
  std::shared_ptr<const SourceFile> source;
  std::optional<System> system;  // at most one system per file
  std::vector<Definition> lets;
  std::vector<Definition> preds;
  std::vector<Spec> specs;
  std::vector<Solve> solves;
};

}  // namespace hjc::ast
