#include "cli/point_args.hpp"

#include "grammar/suggest.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace hjc::cli {

std::string trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(s.begin());
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

double parse_number(const std::string& text, const std::string& what) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(begin, &end);
  if (text.empty() || end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    throw std::invalid_argument(fmt::format("{}: '{}' is not a finite number", what, text));
  return v;
}

void parse_assignments(const std::string& text, const std::string& option, Assignments& into) {
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t comma = text.find(',', pos);
    if (comma == std::string::npos) comma = text.size();
    const std::string part = trimmed(text.substr(pos, comma - pos));
    pos = comma + 1;
    if (part.empty()) continue;
    const auto eq = part.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument(fmt::format("{}: expected name=value, got '{}'", option, part));
    const std::string name = trimmed(part.substr(0, eq));
    for (const auto& [n, v] : into)
      if (n == name) throw std::invalid_argument(fmt::format("{}: {} is given twice", option, name));
    into.emplace_back(name, parse_number(trimmed(part.substr(eq + 1)), fmt::format("{} {}", option, name)));
  }
}

void check_state_names(const Assignments& given, const std::vector<std::string>& states) {
  const std::vector<std::string_view> candidates(states.begin(), states.end());
  std::vector<std::string> unknown;
  bool case_only = false;  // some name differs from a state only in case
  for (const auto& [name, value] : given) {
    if (std::find(states.begin(), states.end(), name) != states.end()) continue;
    std::string best = closest(name, candidates);
    const bool in_case = !best.empty() && best.size() == name.size() &&
                         std::equal(best.begin(), best.end(), name.begin(), [](char a, char b) {
                           return std::tolower(static_cast<unsigned char>(a)) ==
                                  std::tolower(static_cast<unsigned char>(b));
                         });
    if (name.size() == 1 && !in_case) best.clear();  // `y` is no typo of `x`
    case_only |= in_case;
    unknown.push_back(best.empty() ? fmt::format("'{}'", name) : fmt::format("'{}' (did you mean '{}'?)", name, best));
  }
  if (unknown.empty()) return;
  std::string list = unknown.back();
  if (unknown.size() > 1) list = fmt::format("{} and {}", fmt::join(unknown.begin(), unknown.end() - 1, ", "), list);
  throw std::invalid_argument(fmt::format("unknown state{} {}{}; the states are {}", unknown.size() == 1 ? "" : "s", list,
                                          case_only ? "; state names are case-sensitive" : "",
                                          fmt::join(states, ", ")));
}

}  // namespace hjc::cli
