// `hjc eval OUT.h5 --at name=value,... [--time T] [--json]`: the value of a
// compiled spec at a point (multilinear interpolation, periodic axes wrap),
// its sign as a verdict, and the gradient. Reads the file `hjc compile`
// wrote, through hjc::Solution (the library's API).
#include "compiler/cli/command.hpp"
#include "compiler/compile.hpp"
#include "compiler/solution.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace hjc::cli {

namespace {

struct EvalArgs {
  std::string file;
  std::vector<std::string> at;
  double time = 0.0;
  bool json = false;
};

double parse_number(const std::string& text, const std::string& what) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(begin, &end);
  if (text.empty() || end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    throw std::invalid_argument(fmt::format("{}: '{}' is not a finite number", what, text));
  return v;
}

/// "px=1,py=-2" (several --at options add up) -> name -> value.
std::map<std::string, double> parse_point(const std::vector<std::string>& items) {
  std::map<std::string, double> coords;
  for (const auto& item : items) {
    std::size_t pos = 0;
    while (pos <= item.size()) {
      std::size_t comma = item.find(',', pos);
      if (comma == std::string::npos) comma = item.size();
      std::string part = item.substr(pos, comma - pos);
      pos = comma + 1;
      // trim
      while (!part.empty() && std::isspace(static_cast<unsigned char>(part.front()))) part.erase(part.begin());
      while (!part.empty() && std::isspace(static_cast<unsigned char>(part.back()))) part.pop_back();
      if (part.empty()) continue;
      auto eq = part.find('=');
      if (eq == std::string::npos || eq == 0)
        throw std::invalid_argument(fmt::format("--at: expected name=value, got '{}'", part));
      std::string name = part.substr(0, eq);
      while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.pop_back();
      std::string value = part.substr(eq + 1);
      while (!value.empty() && std::isspace(static_cast<unsigned char>(value.front()))) value.erase(value.begin());
      if (coords.count(name)) throw std::invalid_argument(fmt::format("--at: {} is given twice", name));
      coords[name] = parse_number(value, fmt::format("--at {}", name));
    }
  }
  return coords;
}

int run_eval(const EvalArgs& args) {
  Solution sol;
  try {
    sol = Solution::load(args.file, /*with_stages=*/args.time != 0.0);  // V(., 0) alone for t = 0
  } catch (const std::exception& e) {
    fmt::print(stderr, "hjc eval: error: {}\n", e.what());
    return 1;
  }
  std::vector<double> x;
  double v = 0;
  Eigen::VectorXd g;
  try {
    x = sol.point(parse_point(args.at));
    v = sol.value(x, args.time);
    g = sol.gradient(x, args.time);
  } catch (const std::exception& e) {
    fmt::print(stderr, "hjc eval: error: {}: {}\n", args.file, e.what());
    return 1;
  }
  const auto names = sol.axis_names();
  const std::string verdict = hjc::verdict(v, sol.is_bound());

  if (args.json) {
    nlohmann::json j;
    j["file"] = args.file;
    j["spec"] = sol.spec_name();
    j["time"] = args.time;
    j["point"] = nlohmann::json::object();
    j["gradient"] = nlohmann::json::object();
    for (std::size_t k = 0; k < names.size(); ++k) {
      j["point"][names[k]] = x[k];
      j["gradient"][names[k]] = g[static_cast<Eigen::Index>(k)];
    }
    j["value"] = v;
    j["satisfiable"] = v > 0;
    j["verdict"] = verdict;
    j["bound"] = sol.is_bound();
    fmt::print("{}\n", j.dump());
    return 0;
  }

  std::vector<std::string> coords, grads;
  for (std::size_t k = 0; k < names.size(); ++k) {
    coords.push_back(fmt::format("{} = {:g}", names[k], x[k]));
    grads.push_back(fmt::format("dV/d{} = {:.6g}", names[k], g[static_cast<Eigen::Index>(k)]));
  }
  const std::string spec = sol.spec_name().empty() ? std::string("the spec") : sol.spec_name();
  fmt::print("{} at {}, t = {:g}\n", spec, fmt::join(coords, ", "), args.time);
  fmt::print("  V = {:.6g}{}\n", v, sol.is_bound() ? "  (a sound under-approximation of the value)" : "");
  if (verdict == "satisfiable")
    fmt::print("  satisfiable: V > 0, the controller can guarantee {} from here whatever the disturbance does\n", spec);
  else if (verdict == "unsatisfiable")
    fmt::print("  not satisfiable: V < 0, the disturbance can make {} fail from here\n", spec);
  else if (verdict == "unknown")
    fmt::print("  unknown: V <= 0 is a bound only; the exact value may still be positive\n");
  else
    fmt::print("  on the boundary: V = 0 (neither side is guaranteed at this resolution)\n");
  fmt::print("  gradient: {}\n", fmt::join(grads, ", "));
  return 0;
}

}  // namespace

void add_eval_command(CLI::App& app, ExitCode& code) {
  auto args = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand("eval", "Evaluate a compiled value function (.h5) at a point");
  cmd->add_option("file", args->file, "Value-function file written by `hjc compile`")->required();
  cmd->add_option("--at", args->at, "The point: name=value for every state, comma-separated (px=-5,py=0)")
      ->required()
      ->allow_extra_args(false);
  cmd->add_option("--time", args->time, "Time t of V(x, t) (default 0; other times: the stored snapshots)");
  cmd->add_flag("--json", args->json, "Print one JSON object (value, time, point, satisfiable, gradient, ...)");
  cmd->callback([args, &code] { code.value = run_eval(*args); });
}

}  // namespace hjc::cli
