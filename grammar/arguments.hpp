#pragma once
// Named arguments: the calls that take them (the shapes that double as sets:
// box(lo, hi), ball(center, radius), halfspace(normal, offset)) and the one
// wording of each mistake with them, shared by the syntax tree (input sets,
// grammar/build_ast.cpp) and validate (shapes in expressions).

#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace hjc::grammar {

/// The two parameter names of `fn`, or nullopt when it takes none by name.
std::optional<std::pair<std::string, std::string>> argument_names(std::string_view fn);

/// "'box' takes two arguments: box(lo, hi)"
std::string two_arguments_expected(std::string_view fn);
/// "'box' has no argument 'x' (expected lo and hi)"
std::string no_such_argument(std::string_view fn, std::string_view name);

}  // namespace hjc::grammar
