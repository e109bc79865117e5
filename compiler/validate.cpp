// validate(): semantic checks over the syntax tree (see validate.hpp).
// One Validator walks the file once; expression checks return a small Type so
// that an error is reported once, where it happens, and not again by every
// enclosing node (Type::error silences the enclosing checks).
#include "compiler/validate.hpp"
#include "grammar/messages.hpp"
#include "grammar/arguments.hpp"

#include "compiler/constant.hpp"
#include "compiler/solve_block.hpp"
#include "grammar/suggest.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>

namespace hjc {

const std::vector<std::string_view>& keywords() {
  static const std::vector<std::string_view> k = {
      "system", "state", "param", "control", "disturbance", "dynamics", "let", "pred", "spec", "solve",
      "in", "nodes", "periodic", "piecewise", "on", "true", "false", "not", "and", "or", "implies",
      "always", "eventually", "until", "release", "G", "F", "U", "R", "X", "inf", "once", "historically",
      "since", "next", "prev", "rise", "fall", "output", "at", "scheme", "cfl"};
  return k;
}

namespace {

struct Signature {
  std::string_view name;
  int min_args;
  int max_args;  // -1: any number
};

// Built-in functions and shapes with their arities.
constexpr Signature kFunctions[] = {
    {"abs", 1, 1},  {"sqrt", 1, 1},      {"exp", 1, 1},   {"log", 1, 1},     {"sin", 1, 1},
    {"cos", 1, 1},  {"tan", 1, 1},       {"atan2", 2, 2}, {"min", 2, -1},    {"max", 2, -1},
    {"norm", 1, -1}, {"hill", 3, 3},     {"sdf", 1, 1},   {"box", 2, 2},     {"ball", 2, 2},
    {"halfspace", 2, 2}, {"polygon", 1, 1}, {"union", 2, -1}, {"intersect", 2, -1}, {"complement", 1, 1},
};

const Signature* find_function(std::string_view name) {
  for (const auto& s : kFunctions) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

bool is_shape_function(std::string_view n) {
  return n == "box" || n == "ball" || n == "halfspace" || n == "polygon" || n == "union" || n == "intersect" ||
         n == "complement";
}

}  // namespace

const std::vector<std::string_view>& builtins() {
  static const std::vector<std::string_view> b = [] {
    std::vector<std::string_view> v = {"t", "pi"};
    for (const auto& s : kFunctions) v.push_back(s.name);
    return v;
  }();
  return b;
}

bool has_errors(const std::vector<Diagnostic>& diagnostics) {
  return std::any_of(diagnostics.begin(), diagnostics.end(),
                     [](const Diagnostic& d) { return d.severity == Severity::error; });
}

namespace {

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

const char* describe(SymbolKind k) {
  switch (k) {
    case SymbolKind::state: return "a state";
    case SymbolKind::constant_param: return "a parameter";
    case SymbolKind::function_param: return "a parameter function";
    case SymbolKind::control: return "a control input";
    case SymbolKind::disturbance: return "a disturbance input";
    case SymbolKind::let: return "a 'let' definition";
    case SymbolKind::pred: return "a predicate";
  }
  return "a name";
}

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

Context constant_context(const char* where) {
  Context c{where};
  c.constant = true;
  c.definitions = true;
  return c;
}

class Validator {
 public:
  explicit Validator(const ast::SpecFile& file) : file_(file) {
    name_ = file.source ? file.source->name() : std::string("<spec>");
  }

  std::vector<Diagnostic> run() {
    declare_all();
    horizon_ = spec_horizon();
    if (file_.system) {
      system(*file_.system);
    } else {
      error({}, say<msg::spec_file_needs_system>());
    }
    for (const auto& d : file_.lets) let(d);
    for (const auto& d : file_.preds) pred(d);
    for (const auto& s : file_.specs) spec(s);
    for (const auto& s : file_.solves) solve(s);
    std::stable_sort(out_.begin(), out_.end(), [](const Diagnostic& a, const Diagnostic& b) {
      bool av = a.span.valid(), bv = b.span.valid();
      if (av != bv) return !av;  // file-level messages first
      return a.span.begin < b.span.begin;
    });
    return std::move(out_);
  }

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

  // ---- declarations
  bool check_declared_name(const std::string& name, const SourceSpan& span) {
    if (std::find(keywords().begin(), keywords().end(), name) != keywords().end()) {
      error(span, say<msg::keyword_cannot_used_name>(name));
      return false;
    }
    if (std::find(builtins().begin(), builtins().end(), name) != builtins().end()) {
      error(span, say<msg::predefined_cannot_redefined>(name));
      return false;
    }
    return true;
  }

  void declare(Symbol s) {
    if (!check_declared_name(s.name, s.span)) return;
    auto it = symbols_.find(s.name);
    if (it != symbols_.end()) {
      duplicate(s.span, s.name, describe(it->second.kind), first_defined(it->second.span, s.name));
      return;
    }
    auto sit = spec_names_.find(s.name);
    if (sit != spec_names_.end()) {
      duplicate(s.span, s.name, "a spec", {sit->second, say<msg::spec_defined_here>()});
      return;
    }
    symbols_.emplace(s.name, std::move(s));
  }

  void declare_all() {
    if (file_.system) {
      const auto& sys = *file_.system;
      check_declared_name(sys.name, sys.name_span);
      for (const auto& a : sys.states) declare({SymbolKind::state, a.name, a.name_span, 0});
      for (const auto& p : sys.params) {
        Symbol s{p.params.empty() ? SymbolKind::constant_param : SymbolKind::function_param, p.name, p.name_span,
                 p.span.begin};
        s.arity = p.params.size();
        s.value = &p.value;
        declare(std::move(s));
      }
      for (const auto& in : sys.inputs) {
        Symbol s{in.role == ast::InputRole::control ? SymbolKind::control : SymbolKind::disturbance, in.name,
                 in.name_span, 0};
        s.size = in.size.value_or(0);
        declare(std::move(s));
      }
    }
    for (const auto& d : file_.lets) {
      Symbol s{SymbolKind::let, d.name, d.name_span, d.span.begin};
      s.value = &d.value;
      s.is_shape = d.value.kind == Expr::Kind::call && is_shape_function(d.value.name);
      s.is_vector = d.value.kind == Expr::Kind::vector;
      s.vector_size = d.value.args.size();
      declare(std::move(s));
    }
    for (const auto& d : file_.preds) declare({SymbolKind::pred, d.name, d.name_span, d.span.begin});
    for (const auto& s : file_.specs) {
      if (!check_declared_name(s.name, s.name_span)) continue;
      auto it = symbols_.find(s.name);
      auto sit = spec_names_.find(s.name);
      if (it != symbols_.end() || sit != spec_names_.end()) {
        duplicate(s.name_span, s.name, it != symbols_.end() ? describe(it->second.kind) : "a spec",
                  first_defined(it != symbols_.end() ? it->second.span : sit->second, s.name));
        continue;
      }
      spec_names_.emplace(s.name, s.name_span);
    }
  }

  std::string suggestion(std::string_view name) {
    // Bounded work: a file with thousands of undefined names stays fast.
    if (++suggestions_ > 100) return {};
    std::vector<std::string_view> candidates;
    for (const auto& [n, s] : symbols_) candidates.push_back(n);
    for (auto b : builtins()) candidates.push_back(b);
    return did_you_mean(name, candidates);
  }

  // ---- constants
  std::optional<double> constant(const Expr& e) const {
    return fold_constant(e, [this](std::string_view n) -> const Expr* {
      auto it = symbols_.find(n);
      if (it == symbols_.end()) return nullptr;
      const Symbol& s = it->second;
      return s.kind == SymbolKind::constant_param || s.kind == SymbolKind::let ? s.value : nullptr;
    });
  }

  /// Checks `e` in `ctx` and returns its constant value; reports when it is
  /// not a finite constant.
  std::optional<double> require_constant(const Expr& e, const Context& ctx) {
    Type t = check(e, ctx);
    if (t.kind == Type::Kind::error) return std::nullopt;
    if (t.kind != Type::Kind::scalar) {
      error(e.span, say<msg::expected_number>(ctx.where));
      return std::nullopt;
    }
    auto v = constant(e);
    if (!v) {
      error(e.span, say<msg::expected_constant_numbers_pi>(ctx.where));
      return std::nullopt;
    }
    if (!std::isfinite(*v)) {
      error(e.span, say<msg::not_finite_number>(ctx.where, *v));
      return std::nullopt;
    }
    return v;
  }

  // ---- expressions
  Type scalar_operand(const Expr& e, const Context& ctx, const char* what) {
    Type t = check(e, ctx);
    switch (t.kind) {
      case Type::Kind::scalar:
      case Type::Kind::error: return t;
      case Type::Kind::compare:
        error(e.span, say<msg::comparison_predicate_not_number>(what));
        return Type::error();
      case Type::Kind::shape:
        error(e.span, say<msg::shape_cannot_used_use>(what));
        return Type::error();
      default:
        if (e.kind == Expr::Kind::name) {
          error(e.span, say<msg::vector_use_components_0>(e.name, t.size,
                                    e.name, e.name, t.size == 0 ? 0 : t.size - 1, what));
        } else {
          error(e.span, say<msg::expected_number_found_vector>(what));
        }
        return Type::error();
    }
  }

  Type name(const Expr& e, const Context& ctx) {
    if (e.name == "pi") return Type::scalar(true);
    if (e.name == "t") {
      if (!ctx.time) {
        error(e.span, say<msg::time_t_cannot_used>(ctx.where));
        return Type::error();
      }
      return Type::scalar();
    }
    auto it = symbols_.find(e.name);
    if (it == symbols_.end()) {
      if (find_function(e.name)) {
        error(e.span, say<msg::function_call>(e.name, e.name));
      } else if (spec_names_.count(e.name)) {
        error(e.span, say<msg::spec_formula_refer_predicates>(e.name));
      } else {
        undefined(e.span, e.name);
      }
      return Type::error();
    }
    const Symbol& s = it->second;
    switch (s.kind) {
      case SymbolKind::state:
        if (!ctx.states) {
          error(e.span, say<msg::state_cannot_used>(e.name, ctx.where));
          return Type::error();
        }
        return Type::scalar();
      case SymbolKind::constant_param: return Type::scalar(true);
      case SymbolKind::function_param:
        error(e.span, say<msg::function_t_write_t>(e.name, e.name));
        return Type::error();
      case SymbolKind::control:
      case SymbolKind::disturbance:
        if (!ctx.inputs) {
          error(e.span, say<msg::cannot_used_inputs_appear>(s.kind == SymbolKind::control ? "control" : "disturbance",
                                                           e.name, ctx.where));
          return Type::error();
        }
        if (s.size > 0) return Type{Type::Kind::vector, static_cast<std::size_t>(s.size), false};
        return Type::scalar();
      case SymbolKind::let:
      case SymbolKind::pred: {
        bool is_pred = s.kind == SymbolKind::pred;
        if (!ctx.definitions || (is_pred && !ctx.preds)) {
          error(e.span, say<msg::cannot_used>(is_pred ? "predicate" : "definition", e.name,
                                    ctx.where));
          return Type::error();
        }
        if (s.order >= ctx.before) {
          before_definition(error(e.span, say<msg::used_before_definition>(e.name)), s.span);
          return Type::error();
        }
        if (s.is_shape) return Type{Type::Kind::shape, 0, false};
        if (s.is_vector) return Type{Type::Kind::vector, s.vector_size, constant(*s.value).has_value()};
        bool c = !is_pred && constant(*s.value).has_value();
        if (ctx.constant && !c) {
          error(e.span, say<msg::not_constant_expected_constant>(e.name, ctx.where));
          return Type::error();
        }
        return Type::scalar(c);
      }
    }
    return Type::error();
  }

  Type index(const Expr& e, const Context& ctx) {
    auto it = symbols_.find(e.name);
    if (it == symbols_.end()) {
      undefined(e.name_span, e.name);
      return Type::error();
    }
    const Symbol& s = it->second;
    if (s.kind != SymbolKind::control && s.kind != SymbolKind::disturbance) {
      error(e.name_span, say<msg::only_control_disturbance_vectors>(e.name,
                                     describe(s.kind)));
      return Type::error();
    }
    if (!ctx.inputs) {
      error(e.span, say<msg::input_cannot_used_inputs>(e.name, ctx.where));
      return Type::error();
    }
    if (s.size == 0) {
      error(e.span, say<msg::scalar_input_cannot_indexed>(e.name, e.name));
      return Type::error();
    }
    const Expr& ix = e.args.at(0);
    auto v = constant(ix);
    if (ix.kind != Expr::Kind::number || !v || *v != std::floor(*v)) {
      error(ix.span, say<msg::index_must_integer_literal>(e.name, s.size - 1));
      return Type::error();
    }
    if (*v < 0 || *v >= static_cast<double>(s.size)) {
      error(ix.span, say<msg::index_out_range_vector>(*v, e.name,
                                 s.size, s.size - 1));
      return Type::error();
    }
    return Type::scalar();
  }

  Type shape_arg(const Expr& e, const Context& ctx, const std::string& fn) {
    Type t = check(e, ctx);
    if (t.kind == Type::Kind::error || t.kind == Type::Kind::shape) return t;
    error(e.span, say<msg::takes_shapes_box_ball>(fn));
    return Type::error();
  }

  Type vector_or_scalar(const Expr& e, const Context& ctx, const char* what) {
    Type t = check(e, ctx);
    if (t.kind == Type::Kind::error || t.kind == Type::Kind::scalar || t.kind == Type::Kind::vector) return t;
    error(e.span, say<msg::expected_number_vector>(what));
    return Type::error();
  }

  /// Named arguments are for the shapes that double as sets: box(lo, hi),
  /// ball(center, radius), halfspace(normal, offset). Returns the arguments
  /// in positional order, or nullopt after reporting a bad name.
  std::optional<std::vector<const Expr*>> ordered_args(const Expr& e) {
    std::vector<const Expr*> out;
    for (const auto& a : e.args) out.push_back(&a);
    bool named = std::any_of(e.arg_names.begin(), e.arg_names.end(), [](const std::string& n) { return !n.empty(); });
    if (!named) return out;
    const auto names = grammar::argument_names(e.name);
    if (!names) {
      for (std::size_t i = 0; i < e.args.size(); ++i) {
        if (!e.arg_names[i].empty()) {
          error(e.args[i].span, say<msg::named_arguments_box_lo>(e.name));
          return std::nullopt;
        }
      }
      return std::nullopt;
    }
    const auto& [first, second] = *names;
    std::vector<const Expr*> slots(2, nullptr);
    for (std::size_t i = 0; i < e.args.size(); ++i) {
      const std::string& n = e.arg_names[i];
      std::size_t slot = n.empty() ? i : n == first ? 0 : n == second ? 1 : 2;
      if (slot >= 2) {
        error(e.args[i].span, n.empty() ? grammar::two_arguments_expected(e.name)
                                        : grammar::no_such_argument(e.name, n));
        return std::nullopt;
      }
      if (slots[slot] != nullptr) {
        error(e.args[i].span, say<msg::given_twice>(slot == 0 ? first : second));
        return std::nullopt;
      }
      slots[slot] = &e.args[i];
    }
    if (slots[0] == nullptr || slots[1] == nullptr) {
      error(e.span, grammar::two_arguments_expected(e.name));
      return std::nullopt;
    }
    return slots;
  }

  /// The definition a let names (a list of points, say), else `e`.
  const Expr& definition(const Expr& e) const {
    if (e.kind != Expr::Kind::name) return e;
    auto it = symbols_.find(e.name);
    return it != symbols_.end() && it->second.kind == SymbolKind::let ? definition(*it->second.value) : e;
  }

  /// A polygon's vertices are constant 2-D points.
  bool polygon_vertices(const Expr& list) {
    for (const auto& v : definition(list).args) {
      const Expr& point = definition(v);
      if (point.args.size() != 2) {
        error(v.span, say<msg::polygon_vertex_not_2d>(point.args.size()));
        return false;
      }
      for (const auto& c : point.args)
        if (!constant(c)) {
          error(c.span, say<msg::polygon_vertices_constant>());
          return false;
        }
    }
    return true;
  }

  Type call(const Expr& e, const Context& ctx) {
    auto ordered = ordered_args(e);
    if (!ordered) return Type::error();
    const std::vector<const Expr*>& args = *ordered;
    auto sit = symbols_.find(e.name);
    if (sit != symbols_.end()) {
      const Symbol& s = sit->second;
      if (s.kind != SymbolKind::function_param) {
        error(e.name_span, say<msg::not_function>(e.name, describe(s.kind)));
        return Type::error();
      }
      if (e.args.size() != s.arity) {
        wrong_arity(e.span, e.name, fmt::format("{}", s.arity), s.arity == 1, e.args.size());
        return Type::error();
      }
      if (ctx.constant) {
        error(e.span, say<msg::function_time_expected_constant>(e.name, ctx.where));
        return Type::error();
      }
      bool bad = false;
      for (const auto& a : e.args) bad |= scalar_operand(a, ctx, "as an argument").kind == Type::Kind::error;
      return bad ? Type::error() : Type::scalar();
    }
    const Signature* sig = find_function(e.name);
    if (sig == nullptr) {
      error(e.name_span, say<msg::unknown_function>(e.name, suggestion(e.name)));
      return Type::error();
    }
    int n = static_cast<int>(e.args.size());
    if (n < sig->min_args || (sig->max_args >= 0 && n > sig->max_args)) {
      std::string expected = sig->max_args < 0 ? say<msg::arity_at_least>(sig->min_args)
                             : sig->min_args == sig->max_args ? fmt::format("{}", sig->min_args)
                                                               : say<msg::arity_between>(sig->min_args, sig->max_args);
      wrong_arity(e.span, e.name, expected, sig->max_args == 1, e.args.size());
      return Type::error();
    }
    const std::string& f = e.name;
    bool bad = false;
    auto ok = [&](const Type& t) { bad |= t.kind == Type::Kind::error; return t; };
    if (f == "sdf") {
      ok(shape_arg(e.args[0], ctx, f));
      return bad ? Type::error() : Type::scalar();
    }
    if (f == "union" || f == "intersect" || f == "complement") {
      for (const auto& a : e.args) ok(shape_arg(a, ctx, f));
      return bad ? Type::error() : Type{Type::Kind::shape, 0, false};
    }
    if (f == "box" || f == "ball" || f == "halfspace") {
      Type a = ok(vector_or_scalar(*args[0], ctx, fmt::format("as the first argument of '{}'", f).c_str()));
      Type b = f == "box" ? ok(vector_or_scalar(*args[1], ctx, "as the second argument of 'box'"))
                          : ok(scalar_operand(*args[1], ctx, fmt::format("as the second argument of '{}'", f).c_str()));
      if (!bad && f == "box" && a.kind == Type::Kind::vector && b.kind == Type::Kind::vector && a.size != b.size) {
        error(e.span, say<msg::box_corners_have_different>(a.size, b.size));
        return Type::error();
      }
      return bad ? Type::error() : Type{Type::Kind::shape, 0, false};
    }
    if (f == "polygon") {
      Type a = ok(check(e.args[0], ctx));
      if (!bad && a.kind != Type::Kind::points) {
        error(e.args[0].span, say<msg::polygon_takes_list_2>());
        return Type::error();
      }
      if (!bad && a.size < 3) {
        error(e.args[0].span, say<msg::polygon_needs_least_3>(a.size));
        return Type::error();
      }
      if (!bad && !polygon_vertices(e.args[0])) return Type::error();
      return bad ? Type::error() : Type{Type::Kind::shape, 0, false};
    }
    if (f == "norm") {
      for (const auto& a : e.args) ok(vector_or_scalar(a, ctx, "as an argument of 'norm'"));
      return bad ? Type::error() : Type::scalar();
    }
    bool all_constant = true;
    for (const auto& a : e.args) {
      Type t = ok(scalar_operand(a, ctx, fmt::format("as an argument of '{}'", f).c_str()));
      all_constant &= t.constant;
    }
    return bad ? Type::error() : Type::scalar(all_constant);
  }

  Type vector(const Expr& e, const Context& ctx) {
    if (e.args.empty()) {
      error(e.span, say<msg::empty_vector_has_no>());
      return Type::error();
    }
    bool any_vector = false, any_scalar = false, bad = false;
    std::size_t inner = 0;
    for (const auto& a : e.args) {
      Type t = check(a, ctx);
      if (t.kind == Type::Kind::error) bad = true;
      else if (t.kind == Type::Kind::scalar) any_scalar = true;
      else if (t.kind == Type::Kind::vector) {
        if (any_vector && t.size != inner) {
          error(a.span, say<msg::points_different_sizes>(inner, t.size));
          return Type::error();
        }
        any_vector = true;
        inner = t.size;
      } else {
        error(a.span, say<msg::vector_elements_numbers>());
        bad = true;
      }
    }
    if (bad) return Type::error();
    if (any_vector && any_scalar) {
      error(e.span, say<msg::vector_mixes_numbers_points>());
      return Type::error();
    }
    if (any_vector) return Type{Type::Kind::points, e.args.size(), false};
    return Type{Type::Kind::vector, e.args.size(), false};
  }

  void piecewise_pieces(const Expr& e, const Context& ctx) {
    const auto& ps = e.pieces;
    if (ps.empty()) {
      error(e.span, say<msg::piecewise_function_needs_least>());
      return;
    }
    Context bound_ctx = constant_context("as a piece's bound");
    std::vector<std::optional<double>> lo(ps.size()), hi(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) {
      scalar_operand(ps[i].value, ctx, "as a piece's value");
      lo[i] = require_constant(ps[i].lo, bound_ctx);
      hi[i] = require_constant(ps[i].hi, bound_ctx);
      if (lo[i] && hi[i] && !(*lo[i] < *hi[i])) {
        error(ps[i].span, say<msg::empty_piece_range_needs>(*lo[i], *hi[i]));
        lo[i].reset();
      }
    }
    for (std::size_t i = 0; i + 1 < ps.size(); ++i) {
      if (!lo[i] || !hi[i] || !lo[i + 1] || !hi[i + 1]) continue;
      double end = *hi[i], next = *lo[i + 1];
      if (next < end || (next == end && ps[i].hi_closed && ps[i + 1].lo_closed)) {
        auto& d = error(ps[i + 1].span, say<msg::pieces_overlap_t_write>(next < end ? next : end));
        earlier_piece(d, ps[i].span);
      } else if (next > end || (!ps[i].hi_closed && !ps[i + 1].lo_closed)) {
        auto& d = error(ps[i + 1].span,
                        next > end ? say<msg::gap_between_pieces_nothing>(end, next)
                                   : say<msg::gap_between_pieces_t>(end));
        earlier_piece(d, ps[i].span);
      }
    }
    // The whole time horizon of the specs must be covered.
    if (horizon_ && lo.front() && hi.back()) {
      double first = *lo.front(), last = *hi.back();
      if (first > 0 || (first == 0 && !ps.front().lo_closed)) {
        error(ps.front().span, say<msg::pieces_do_not_cover>(ps.front().lo_closed ? "[" : "(", first));
      }
      if (last < *horizon_ || (last == *horizon_ && !ps.back().hi_closed && *horizon_ > first)) {
        error(ps.back().span, say<msg::pieces_end_t_but>(last, *horizon_));
      }
    }
  }

  Type check(const Expr& e, const Context& ctx) {
    switch (e.kind) {
      case Expr::Kind::number: return Type::scalar(true);
      case Expr::Kind::name: return name(e, ctx);
      case Expr::Kind::index: return index(e, ctx);
      case Expr::Kind::call: return call(e, ctx);
      case Expr::Kind::unary: {
        Type t = scalar_operand(e.args[0], ctx, "after unary '-'");
        return t;
      }
      case Expr::Kind::binary: {
        const char* what = "in arithmetic";
        Type a = scalar_operand(e.args[0], ctx, what);
        Type b = scalar_operand(e.args[1], ctx, what);
        if (a.kind == Type::Kind::error || b.kind == Type::Kind::error) return Type::error();
        return Type::scalar(a.constant && b.constant);
      }
      case Expr::Kind::compare:
        error(e.span, say<msg::comparison_only_whole_predicate>(ctx.where));
        return Type::error();
      case Expr::Kind::vector: return vector(e, ctx);
      case Expr::Kind::piecewise:
        if (!ctx.piecewise) {
          error(e.span, say<msg::piecewise_function_time_define>());
          return Type::error();
        }
        piecewise_pieces(e, ctx);
        return Type::scalar();
    }
    return Type::error();
  }

  /// A predicate body: a comparison (at the top only) or a number.
  void predicate_body(const Expr& e, const Context& ctx) {
    if (e.kind == Expr::Kind::compare) {
      scalar_operand(e.args[0], ctx, "in a comparison");
      scalar_operand(e.args[1], ctx, "in a comparison");
      return;
    }
    scalar_operand(e, ctx, ctx.where);
  }

  // ---- the system
  void system(const ast::System& sys) {
    if (sys.states.empty()) error(sys.name_span, say<msg::system_has_no_states>(sys.name));
    Context bound = constant_context("as a bound");
    for (const auto& a : sys.states) {
      auto lo = require_constant(a.lo, bound);
      auto hi = require_constant(a.hi, bound);
      if (lo && hi && !(*lo < *hi)) {
        error(a.span, say<msg::empty_range_state_needs>(a.name, *lo, *hi));
      }
      std::int64_t min_nodes = a.periodic ? 3 : 2;
      if (a.nodes < min_nodes) {
        error(a.nodes_span, say<msg::state_needs_least_nodes>(a.name, min_nodes,
                                        a.periodic ? say<msg::on_periodic_axis>() : "", a.nodes));
      }
    }
    for (const auto& p : sys.params) {
      if (!p.params.empty()) {
        bool ok = p.params.size() == 1 && p.params[0] == "t";
        if (!ok) {
          error(p.param_spans.empty() ? p.name_span : p.param_spans[0],
                say<msg::parameter_function_time_only>(p.name));
          continue;
        }
        Context fn{"in a parameter function", false, true, false, false, true};
        fn.piecewise = true;
        scalar_operand(p.value, fn, "as a parameter's value");
      } else {
        Context c = constant_context("as a parameter's value");
        c.before = p.span.begin;
        // Constant params may use earlier ones (and pi); reject forward references.
        forward_param_refs(p.value, p.span.begin);
        require_constant(p.value, c);
      }
    }
    for (const auto& in : sys.inputs) input(in);
    // Dynamics: every state exactly once.
    std::map<std::string, const ast::Equation*, std::less<>> seen;
    Context dyn{"in the dynamics", false, true, true, true, true};
    for (const auto& eq : sys.dynamics) {
      auto it = symbols_.find(eq.state);
      if (it == symbols_.end() || it->second.kind != SymbolKind::state) {
        error(eq.state_span, say<msg::not_state_system>(eq.state, sys.name,
                                         it == symbols_.end() ? suggestion(eq.state) : ""));
      } else if (auto prev = seen.find(eq.state); prev != seen.end()) {
        auto& d = error(eq.state_span, say<msg::second_equation_state_each>(eq.state));
        d.notes.push_back({prev->second->span, say<msg::first_equation>()});
      } else {
        seen.emplace(eq.state, &eq);
      }
      Type t = check(eq.rhs, dyn);
      if (t.kind == Type::Kind::vector || t.kind == Type::Kind::points || t.kind == Type::Kind::shape) {
        error(eq.rhs.span, say<msg::right_hand_side_must>(eq.state));
      }
    }
    for (const auto& a : sys.states) {
      if (!seen.count(a.name) && symbols_.count(a.name) && symbols_.at(a.name).kind == SymbolKind::state) {
        error(a.name_span, say<msg::no_dynamics_state_add>(a.name, a.name));
      }
    }
  }

  void forward_param_refs(const Expr& e, std::size_t at) {
    if (e.kind == Expr::Kind::name) {
      auto it = symbols_.find(e.name);
      if (it != symbols_.end() && it->second.kind == SymbolKind::constant_param && it->second.order >= at) {
        before_definition(error(e.span, say<msg::parameter_used_before_definition>(e.name)), it->second.span);
      }
    }
    for (const auto& a : e.args) forward_param_refs(a, at);
  }

  void set_bound(const Expr& e, const ast::Input& in, const char* what) {
    Context c = constant_context("in a set");
    Type t = check(e, c);
    if (t.kind == Type::Kind::error) return;
    std::int64_t n = in.size.value_or(0);
    if (t.kind == Type::Kind::vector) {
      if (n == 0 && t.size != 1) {
        error(e.span, say<msg::scalar_input_vector_set>(in.name, what, t.size));
      } else if (n > 0 && static_cast<std::int64_t>(t.size) != n) {
        error(e.span, say<msg::vector_input_set_size>(in.name, n, what,
                                  t.size, t.size == 1 ? "" : "s"));
      }
      for (const auto& a : e.args) {
        if (!constant(a)) error(a.span, say<msg::expected_constant_set>());
      }
      return;
    }
    if (t.kind != Type::Kind::scalar) {
      error(e.span, say<msg::expected_number_vector_set>(what));
      return;
    }
    if (!constant(e)) error(e.span, say<msg::expected_constant_set_numbers>());
  }

  std::vector<double> components(const Expr& e, std::size_t n) const {
    std::vector<double> v;
    if (e.kind == Expr::Kind::vector) {
      for (const auto& a : e.args) v.push_back(constant(a).value_or(std::nan("")));
    } else {
      v.assign(std::max<std::size_t>(n, 1), constant(e).value_or(std::nan("")));
    }
    return v;
  }

  void input(const ast::Input& in) {
    if (in.size && *in.size < 1) {
      error(in.size_span, say<msg::needs_size_least_1>(in.name, *in.size));
      return;
    }
    std::size_t n = static_cast<std::size_t>(in.size.value_or(1));
    const auto& s = in.set;
    switch (s.kind) {
      case ast::InputSet::Kind::interval:
        if (in.size && *in.size != 1) {
          error(s.span, say<msg::interval_set_of_vector>(in.name, *in.size));
          return;
        }
        [[fallthrough]];
      case ast::InputSet::Kind::box: {
        std::size_t before = out_.size();
        set_bound(s.lo, in, "lower bound");
        set_bound(s.hi, in, "upper bound");
        if (out_.size() != before) return;
        auto lo = components(s.lo, n), hi = components(s.hi, n);
        for (std::size_t i = 0; i < std::min(lo.size(), hi.size()); ++i) {
          if (lo[i] > hi[i]) {
            error(s.span, say<msg::empty_set_lower_bound>(in.name, lo[i], hi[i]));
            return;
          }
        }
        return;
      }
      case ast::InputSet::Kind::ball: {
        std::size_t before = out_.size();
        set_bound(s.center, in, "center");
        Context c = constant_context("as a radius");
        auto r = require_constant(s.radius, c);
        if (out_.size() != before) return;
        if (r && *r < 0) error(s.radius.span, say<msg::ball_radius_negative>(*r));
        return;
      }
    }
  }

  // ---- definitions
  void let(const ast::Definition& d) {
    Context c{"in a 'let'", false, true, true, false, true};
    c.before = d.span.begin;
    Type t = check(d.value, c);
    (void)t;
  }

  void pred(const ast::Definition& d) {
    Context c{"in a predicate", false, true, true, false, true, true};
    c.before = d.span.begin;
    predicate_body(d.value, c);
  }

  // ---- specs
  std::optional<double> spec_horizon() const {
    std::optional<double> h;
    std::function<void(const Formula&, double)> walk = [&](const Formula& f, double offset) {
      double here = offset;
      if (f.kind == Formula::Kind::until || f.kind == Formula::Kind::release || f.kind == Formula::Kind::eventually ||
          f.kind == Formula::Kind::always) {
        auto b = constant(f.interval.hi);
        if (!b || !std::isfinite(*b)) return;
        here = offset + *b;
        h = std::max(h.value_or(0.0), here);
      }
      for (const auto& a : f.args) walk(a, here);
    };
    for (const auto& s : file_.specs) walk(s.formula, 0.0);
    return h;
  }

  void interval(const ast::Interval& iv) {
    Context c = constant_context("as an interval bound");
    auto a = require_constant(iv.lo, c);
    auto b = require_constant(iv.hi, c);
    if (!a || !b) return;
    if (*a < 0) error(iv.lo.span, say<msg::interval_start_negative>(*a));
    else if (*a > *b) error(iv.span, say<msg::empty_interval_needs_b>(*a, *b));
  }

  void formula(const Formula& f, const Context& c) {
    switch (f.kind) {
      case Formula::Kind::atom: predicate_body(f.atom, c); return;
      case Formula::Kind::constant: return;
      case Formula::Kind::until:
      case Formula::Kind::release:
      case Formula::Kind::eventually:
      case Formula::Kind::always: interval(f.interval); break;
      default: break;
    }
    for (const auto& a : f.args) formula(a, c);
  }

  void spec(const ast::Spec& s) {
    Context c{"in a spec", false, true, true, false, true, true};
    formula(s.formula, c);
  }

  // ---- solve
  void solve(const ast::Solve& s) {
    if (!s.spec.empty() && !spec_names_.count(s.spec)) {
      error(s.spec_span, say<msg::solve_no_spec_named>(s.spec, s.spec,
                                     suggestion(s.spec)));
    }
    if (!s.scheme.empty() && !scheme_named(s.scheme)) unknown_scheme(s.scheme, s.scheme_span);
    if (!s.integrator.empty() && !integrator_named(s.integrator)) unknown_integrator(s.integrator, s.integrator_span);
    if (s.cfl && !(*s.cfl > 0 && *s.cfl <= 1)) {
      error(s.cfl_span, say<msg::cfl_outside_range>(*s.cfl));
    }
    Context c = constant_context("as an output time");
    for (const auto& o : s.outputs) {
      if (o.path.empty()) error(o.path_span.valid() ? o.path_span : o.span, say<msg::output_needs_file_name>());
      for (const auto& t : o.times) {
        auto v = require_constant(t, c);
        if (v && *v < 0) error(t.span, say<msg::output_time_negative>(*v));
      }
    }
    for (const auto& st : s.settings) setting(st);
  }

  void unknown_scheme(const std::string& name, const SourceSpan& span) {
    error(span, say<msg::unknown_scheme_expected_weno5>(name));
  }
  void unknown_integrator(const std::string& name, const SourceSpan& span) {
    error(span, say<msg::unknown_time_integrator_expected>(name));
  }

  void setting(const ast::Setting& st) {
    const auto& keys = solve_setting_keys();
    if (std::find(keys.begin(), keys.end(), st.key) == keys.end()) {
      warning(st.key_span, say<msg::unknown_solve_setting_ignored>(st.key));
    } else if (st.key == "threads" && !threads_from(st.value)) {
      error(st.value_span, say<msg::threads_must_positive_integer>(st.value));
    } else if (st.key == "dissipation" && !dissipation_named(st.value)) {
      error(st.value_span, say<msg::dissipation_global_local_not>(st.value));
    } else if (st.key == "rk" && !integrator_named("rk" + st.value)) {
      unknown_integrator("rk" + st.value, st.value_span);
    } else if (st.key == "scheme" && !scheme_named(st.value)) {
      unknown_scheme(st.value, st.value_span);
    }
  }
};

}  // namespace

std::vector<Diagnostic> validate(const ast::SpecFile& file) { return Validator(file).run(); }

}  // namespace hjc
