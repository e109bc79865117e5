#include "cli/point_args.hpp"

#include <fmt/format.h>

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

}  // namespace hjc::cli
