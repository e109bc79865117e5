// Named arguments of calls (see arguments.hpp).
#include "grammar/arguments.hpp"
#include "grammar/messages.hpp"

#include <map>

namespace hjc::grammar {

std::optional<std::pair<std::string, std::string>> argument_names(std::string_view fn) {
  static const std::map<std::string, std::pair<std::string, std::string>, std::less<>> kNames = {
      {"box", {"lo", "hi"}}, {"ball", {"center", "radius"}}, {"halfspace", {"normal", "offset"}}};
  auto it = kNames.find(fn);
  if (it == kNames.end()) return std::nullopt;
  return it->second;
}

std::string two_arguments_expected(std::string_view fn) {
  const auto names = argument_names(fn).value_or(std::pair<std::string, std::string>{"a", "b"});
  return say<msg::takes_two_arguments>(fn, fn, names.first, names.second);
}

std::string no_such_argument(std::string_view fn, std::string_view name) {
  const auto names = argument_names(fn).value_or(std::pair<std::string, std::string>{"a", "b"});
  return say<msg::has_no_argument_expected>(fn, name, names.first, names.second);
}

}  // namespace hjc::grammar
