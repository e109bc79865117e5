// validate(): declarations, scopes and constants: the symbol table the other
// checks read, keywords and built-ins, did-you-mean suggestions.
#include "compiler/build/validate_internal.hpp"
#include "compiler/model/constant.hpp"
#include "grammar/suggest.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace hjc::validation {

namespace {

// Built-in functions and shapes with their arities.
constexpr Signature kFunctions[] = {
    {"abs", 1, 1},  {"sqrt", 1, 1},      {"exp", 1, 1},   {"log", 1, 1},     {"sin", 1, 1},
    {"cos", 1, 1},  {"tan", 1, 1},       {"atan2", 2, 2}, {"min", 2, -1},    {"max", 2, -1},
    {"norm", 1, -1}, {"hill", 3, 3},     {"sdf", 1, 1},   {"box", 2, 2},     {"ball", 2, 2},
    {"halfspace", 2, 2}, {"polygon", 1, 1}, {"union", 2, -1}, {"intersect", 2, -1}, {"complement", 1, 1},
};

}  // namespace

}  // namespace hjc::validation

namespace hjc {

const std::vector<std::string_view>& keywords() {
  static const std::vector<std::string_view> k = {
      "system", "state", "param", "control", "disturbance", "dynamics", "let", "pred", "spec", "solve",
      "in", "nodes", "periodic", "piecewise", "on", "true", "false", "not", "and", "or", "implies",
      "always", "eventually", "until", "release", "G", "F", "U", "R", "X", "inf", "once", "historically",
      "since", "next", "prev", "rise", "fall", "output", "at", "scheme", "cfl"};
  return k;
}

const std::vector<std::string_view>& builtins() {
  static const std::vector<std::string_view> b = [] {
    std::vector<std::string_view> v = {"t", "pi"};
    for (const auto& s : validation::kFunctions) v.push_back(s.name);
    return v;
  }();
  return b;
}

}  // namespace hjc

namespace hjc::validation {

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

Context constant_context(const char* where) {
  Context c{where};
  c.constant = true;
  c.definitions = true;
  return c;
}

bool Validator::check_declared_name(const std::string& name, const SourceSpan& span) {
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

void Validator::declare(Symbol s) {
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

void Validator::declare_all() {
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

std::string Validator::suggestion(std::string_view name) {
  // Bounded work: a file with thousands of undefined names stays fast.
  if (++suggestions_ > 100) return {};
  std::vector<std::string_view> candidates;
  for (const auto& [n, s] : symbols_) candidates.push_back(n);
  for (auto b : builtins()) candidates.push_back(b);
  return did_you_mean(name, candidates);
}

std::optional<double> Validator::constant(const Expr& e) const {
  return fold_constant(e, [this](std::string_view n) -> const Expr* {
    auto it = symbols_.find(n);
    if (it == symbols_.end()) return nullptr;
    const Symbol& s = it->second;
    return s.kind == SymbolKind::constant_param || s.kind == SymbolKind::let ? s.value : nullptr;
  });
}

/// Checks `e` in `ctx` and returns its constant value; reports when it is
/// not a finite constant.
std::optional<double> Validator::require_constant(const Expr& e, const Context& ctx) {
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

/// The definition a let names (a list of points, say), else `e`.
const Expr& Validator::definition(const Expr& e) const {
  if (e.kind != Expr::Kind::name) return e;
  auto it = symbols_.find(e.name);
  return it != symbols_.end() && it->second.kind == SymbolKind::let ? definition(*it->second.value) : e;
}

}  // namespace hjc::validation
