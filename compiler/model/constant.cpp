// constant: fold_constant (see constant.hpp).
#include "compiler/model/constant.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace hjc {

namespace {

std::optional<double> call(const std::string& f, const std::vector<double>& v) {
  if (v.size() == 1) {
    if (f == "abs") return std::abs(v[0]);
    if (f == "sqrt") return std::sqrt(v[0]);
    if (f == "exp") return std::exp(v[0]);
    if (f == "log") return std::log(v[0]);
    if (f == "sin") return std::sin(v[0]);
    if (f == "cos") return std::cos(v[0]);
    if (f == "tan") return std::tan(v[0]);
  }
  if (v.size() == 2 && f == "atan2") return std::atan2(v[0], v[1]);
  if (!v.empty() && f == "min") return *std::min_element(v.begin(), v.end());
  if (!v.empty() && f == "max") return *std::max_element(v.begin(), v.end());
  return std::nullopt;
}

std::optional<double> binary(ast::BinaryOp op, double a, double b) {
  switch (op) {
    case ast::BinaryOp::add: return a + b;
    case ast::BinaryOp::sub: return a - b;
    case ast::BinaryOp::mul: return a * b;
    case ast::BinaryOp::div: return a / b;
    case ast::BinaryOp::pow: return std::pow(a, b);
  }
  return std::nullopt;
}

std::optional<double> fold(const ast::Expr& e, const ConstantLookup& lookup, int depth) {
  using K = ast::Expr::Kind;
  if (depth > 64) return std::nullopt;
  switch (e.kind) {
    case K::number: return e.number;
    case K::name: {
      if (e.name == "pi") return std::numbers::pi;
      const ast::Expr* def = lookup ? lookup(e.name) : nullptr;
      return def ? fold(*def, lookup, depth + 1) : std::nullopt;
    }
    case K::unary: {
      auto a = fold(e.args.at(0), lookup, depth + 1);
      return a ? std::optional<double>(-*a) : std::nullopt;
    }
    case K::binary: {
      auto a = fold(e.args.at(0), lookup, depth + 1), b = fold(e.args.at(1), lookup, depth + 1);
      return a && b ? binary(e.binary_op, *a, *b) : std::nullopt;
    }
    case K::call: {
      std::vector<double> v;
      for (const auto& a : e.args) {
        auto x = fold(a, lookup, depth + 1);
        if (!x) return std::nullopt;
        v.push_back(*x);
      }
      return call(e.name, v);
    }
    default: return std::nullopt;
  }
}

}  // namespace

std::optional<double> fold_constant(const ast::Expr& e, const ConstantLookup& lookup) { return fold(e, lookup, 0); }

ConstantLookup constants_of(const ast::SpecFile& file) {
  auto defs = std::make_shared<std::map<std::string, const ast::Expr*, std::less<>>>();
  if (file.system)
    for (const auto& p : file.system->params)
      if (p.params.empty()) defs->emplace(p.name, &p.value);
  for (const auto& l : file.lets) defs->emplace(l.name, &l.value);
  return [defs](std::string_view name) -> const ast::Expr* {
    auto it = defs->find(name);
    return it == defs->end() ? nullptr : it->second;
  };
}

}  // namespace hjc
