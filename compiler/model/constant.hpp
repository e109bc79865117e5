#pragma once
// constant: the one folder of constant expressions of the syntax tree.
//
// A constant is built from numbers, `pi`, names that stand for constants
// (constant `param`s and constant `let`s: `lookup` gives their definitions),
// + - * / ^, unary minus and the scalar built-ins abs, sqrt, exp, log, sin,
// cos, tan, atan2, min and max. validate() uses it to decide what is a
// constant (state bounds, sets, intervals, piece bounds, output times) and
// the model builder uses it to read those numbers, so the two cannot
// disagree.

#include "grammar/ast.hpp"

#include <functional>
#include <optional>
#include <string_view>

namespace hjc {

/// The definition a name stands for when it may be a constant (a constant
/// param or a let), or null.
using ConstantLookup = std::function<const ast::Expr*(std::string_view name)>;

/// The value of `e`, or nullopt when it is not a constant (or nests deeper
/// than 64 definitions).
std::optional<double> fold_constant(const ast::Expr& e, const ConstantLookup& lookup);

/// The lookup of a file's constant params and lets (first definition wins).
ConstantLookup constants_of(const ast::SpecFile& file);

}  // namespace hjc
