// The Validator behind validate() (validate.hpp), shared by the files that
// hold its checks: validate_names.cpp (declarations, scopes, constants),
// validate_expressions.cpp, validate_system.cpp, validate_formulas.cpp (lets,
// preds, specs) and validate_solve.cpp. Internal to compiler/.
#pragma once
#include "compiler/build/validate.hpp"
#include "grammar/messages.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hjc::validation {

struct Signature {
  std::string_view name;
  int min_args;
  int max_args;  // -1: any number
};

/// The built-in function or shape named `name`, or nullptr.
const Signature* find_function(std::string_view name);
bool is_shape_function(std::string_view n);

using ast::Expr;
using ast::Formula;

enum class SymbolKind { state, constant_param, function_param, control, disturbance, let, pred };

struct Symbol {
  SymbolKind kind;
  std::string name;
  SourceSpan span;                 // of the declaring name
  std::size_t order = 0;           // byte offset of the definition (define-before-use)
  std::int64_t size = 0;           // inputs: vector size, 0 for a scalar
  std::size_t arity = 0;           // function params
  const Expr* value = nullptr;     // params, lets: their value (for constants)
  bool is_shape = false;           // lets holding a shape
  bool is_vector = false;          // lets holding a vector
  std::size_t vector_size = 0;
};

const char* describe(SymbolKind k);

/// What an expression is, as far as validation cares.
struct Type {
  enum class Kind { scalar, vector, points, shape, compare, error };
  Kind kind = Kind::scalar;
  std::size_t size = 0;  // vector: length; points: number of points
  bool constant = false;
  static Type scalar(bool c = false) { return {Kind::scalar, 0, c}; }
  static Type error() { return {Kind::error, 0, false}; }
};

/// Where an expression appears: which names it may use.
struct Context;
Context constant_context(const char* where);

struct Context {
  const char* where;           // "in a state bound", ...
  bool constant = false;       // only numbers, pi, constant params / lets
  bool time = false;           // may use t
  bool states = false;         // may use states
  bool inputs = false;         // may use u, d
  bool definitions = false;    // may use lets / preds
  bool preds = false;          // may use preds
  bool piecewise = false;      // may contain piecewise
  std::size_t before = std::numeric_limits<std::size_t>::max();  // lets/preds must be defined before this offset
};

class Validator {
 public:
  explicit Validator(const ast::SpecFile& file) : file_(file) {
    name_ = file.source ? file.source->name() : std::string("<spec>");
  }

  std::vector<Diagnostic> run();

 private:
  const ast::SpecFile& file_;
  std::string name_;
  std::vector<Diagnostic> out_;
  std::map<std::string, Symbol, std::less<>> symbols_;
  std::map<std::string, SourceSpan, std::less<>> spec_names_;
  std::optional<double> horizon_;  // largest interval bound over all specs
  int suggestions_ = 0;            // "did you mean" lookups so far

  // ---- reporting
  Diagnostic& error(const SourceSpan& span, std::string message) {
    Diagnostic d;
    d.file = name_;
    d.span = span;
    d.message = std::move(message);
    out_.push_back(std::move(d));
    return out_.back();
  }
  void warning(const SourceSpan& span, std::string message) {
    error(span, std::move(message)).severity = Severity::warning;
  }
  // the messages more than one check reports, each worded here once
  void undefined(const SourceSpan& span, const std::string& name) {
    error(span, say<msg::undefined_name>(name, suggestion(name)));
  }
  void duplicate(const SourceSpan& span, const std::string& name, const std::string& already, Diagnostic::Note note) {
    error(span, say<msg::duplicate_name_already>(name, already)).notes.push_back(std::move(note));
  }
  Diagnostic::Note first_defined(const SourceSpan& span, const std::string& name) {
    return {span, say<msg::first_defined_here>(name)};
  }
  void before_definition(Diagnostic& d, const SourceSpan& definition) {
    d.notes.push_back({definition, say<msg::defined_here>()});
  }
  void wrong_arity(const SourceSpan& span, const std::string& name, const std::string& expected, bool one,
                   std::size_t given) {
    error(span, say<msg::takes_argument_not>(name, expected, one ? "" : "s", given));
  }
  void earlier_piece(Diagnostic& d, const SourceSpan& span) { d.notes.push_back({span, say<msg::earlier_piece>()}); }

  // ---- declarations and names (validate_names.cpp)
  bool check_declared_name(const std::string& name, const SourceSpan& span);
  void declare(Symbol s);
  void declare_all();
  std::string suggestion(std::string_view name);
  std::optional<double> constant(const Expr& e) const;
  std::optional<double> require_constant(const Expr& e, const Context& ctx);
  const Expr& definition(const Expr& e) const;

  // ---- expressions (validate_expressions.cpp)
  Type scalar_operand(const Expr& e, const Context& ctx, const char* what);
  Type name(const Expr& e, const Context& ctx);
  Type index(const Expr& e, const Context& ctx);
  Type shape_arg(const Expr& e, const Context& ctx, const std::string& fn);
  Type vector_or_scalar(const Expr& e, const Context& ctx, const char* what);
  std::optional<std::vector<const Expr*>> ordered_args(const Expr& e);
  bool polygon_vertices(const Expr& list);
  Type call(const Expr& e, const Context& ctx);
  Type function_param_call(const Expr& e, const Symbol& s, const Context& ctx);
  Type builtin_call(const Expr& e, const std::vector<const Expr*>& args, const Context& ctx);
  Type vector(const Expr& e, const Context& ctx);
  void piecewise_pieces(const Expr& e, const Context& ctx);
  Type check(const Expr& e, const Context& ctx);
  void predicate_body(const Expr& e, const Context& ctx);

  // ---- the system block (validate_system.cpp)
  void system(const ast::System& sys);
  void forward_param_refs(const Expr& e, std::size_t at);
  void definition_cycles();
  void set_bound(const Expr& e, const ast::Input& in, const char* what);
  std::vector<double> components(const Expr& e, std::size_t n) const;
  void input(const ast::Input& in);

  // ---- definitions and specs (validate_formulas.cpp)
  void let(const ast::Definition& d);
  void pred(const ast::Definition& d);
  std::optional<double> spec_horizon() const;
  void interval(const ast::Interval& iv);
  void formula(const Formula& f, const Context& c);
  void spec(const ast::Spec& s);

  // ---- solve blocks (validate_solve.cpp)
  void solve(const ast::Solve& s);
  void unknown_scheme(const std::string& name, const SourceSpan& span);
  void unknown_integrator(const std::string& name, const SourceSpan& span);
  void setting(const ast::Setting& st);
};

}  // namespace hjc::validation
