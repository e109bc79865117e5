// `hjc eval OUT.h5 (--at name=value,... ... | --points FILE.csv) [--time T]
// [--json]`: the value of a compiled spec at each point (multilinear
// interpolation, periodic axes wrap), its sign as a verdict, and the
// gradient; one --at prints a paragraph (one JSON object), several points a
// table with one row a point (a JSON array). A file compiled with
// --error-estimate adds each value's error estimate e (V = 0.18 +- 0.21) and
// the verdict becomes three-way: V > e, V < -e, or uncertain at this
// resolution (with how much finer a grid should settle it). Reads the file `hjc compile`
// wrote, through hjc::Solution (the library's API).
#include "cli/command.hpp"
#include "cli/point_args.hpp"
#include "compiler/compile.hpp"
#include "compiler/solution.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace hjc::cli {

namespace {

struct EvalArgs {
  std::string file;
  std::vector<std::string> at;  // one point each
  std::string points;           // a CSV file of points
  double time = 0.0;
  bool json = false;
  std::optional<std::string> memory;  // --memory a,b: V of that memory state
  static constexpr const char* name = "eval";
  static constexpr const char* description = "Evaluate a compiled value function (.h5) at one or many points";
};

/// One point to evaluate: its coordinates by name, its time, and where it was given (for messages).
struct Query {
  Assignments given;  // as written (--at), for the names' messages
  std::map<std::string, double> coords;
  double t = 0;
  std::string where;  // "--at px=1,py=2" or "points.csv:3"
};

/// One --at: "px=1,py=-2" -> name -> value (every state once).
Query parse_at(const std::string& item, double t) {
  Query q;
  q.t = t;
  q.where = "--at " + item;
  Assignments coords;
  parse_assignments(item, "--at", coords);  // each --at is one point
  q.coords = std::map<std::string, double>(coords.begin(), coords.end());
  q.given = std::move(coords);
  return q;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (true) {
    std::size_t comma = line.find(',', pos);
    out.push_back(trimmed(line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos)));
    if (comma == std::string::npos) return out;
    pos = comma + 1;
  }
}

/// --points FILE: a header of state names (any order, optionally a `t`
/// column), then one point a row; blank lines and lines starting with '#'
/// are skipped. Errors name FILE:LINE.
std::vector<Query> read_points(const std::string& path, const std::vector<std::string>& states, double t) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(fmt::format("{}: cannot read the points file: {}", path, std::strerror(errno)));
  std::vector<std::string> header;
  std::vector<Query> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string text = trimmed(line);
    if (text.empty() || text[0] == '#') continue;
    auto fields = split_csv(text);
    const std::string where = fmt::format("{}:{}", path, n);
    if (header.empty()) {
      for (const auto& name : fields) {
        if (name.empty()) throw std::invalid_argument(fmt::format("{}: an empty column name in the header", where));
        if (name != "t" && std::find(states.begin(), states.end(), name) == states.end())
          throw std::invalid_argument(fmt::format("{}: unknown column '{}'; the states are {} (and an optional t)",
                                                  where, name, fmt::join(states, ", ")));
        if (std::count(fields.begin(), fields.end(), name) > 1)
          throw std::invalid_argument(fmt::format("{}: column '{}' is given twice", where, name));
      }
      for (const auto& s : states)
        if (std::find(fields.begin(), fields.end(), s) == fields.end())
          throw std::invalid_argument(
              fmt::format("{}: no column for state '{}' (the header names every state: {})", where, s,
                          fmt::join(states, ", ")));
      header = fields;
      continue;
    }
    if (fields.size() != header.size())
      throw std::invalid_argument(
          fmt::format("{}: a row of {} value{}, but the header has {} columns", where, fields.size(),
                      fields.size() == 1 ? "" : "s", header.size()));
    Query q;
    q.t = t;
    q.where = where;
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const double v = parse_number(fields[k], fmt::format("{}: column {}", where, header[k]));
      if (header[k] == "t")
        q.t = v;
      else
        q.coords[header[k]] = v;
    }
    out.push_back(std::move(q));
  }
  if (header.empty()) throw std::invalid_argument(fmt::format("{}: no header line (state names, e.g. px,py,t)", path));
  if (out.empty()) throw std::invalid_argument(fmt::format("{}: no points after the header", path));
  return out;
}

/// A point evaluated.
struct Result {
  std::vector<double> x;
  double t = 0;
  double v = 0;
  std::optional<double> e;  // the error estimate (a file compiled with --error-estimate)
  Eigen::VectorXd g;
  std::string verdict;
};

/// "uncertain": how much finer per axis a grid should settle the sign, and
/// the node counts that gives (each axis's cells times the factor).
struct Refinement {
  double factor = 1;
  std::vector<std::size_t> nodes;  // empty when no finite factor does (V = 0)
};

Refinement refinement(const Result& r, const Solution& sol) {
  Refinement out;
  out.factor = refinement_factor(r.v, r.e.value_or(0), sol.error_order());
  if (!std::isfinite(out.factor)) return out;
  for (const auto& a : sol.axes()) {
    const double cells = static_cast<double>(a.periodic ? a.nodes : a.nodes - 1);
    out.nodes.push_back(static_cast<std::size_t>(std::ceil(cells * out.factor - 1e-9)) + (a.periodic ? 0 : 1));
  }
  return out;
}

nlohmann::json to_json(const Result& r, const std::vector<std::string>& names, const Solution& sol,
                       const std::string& file, const std::string& memory) {
  nlohmann::json j;
  j["file"] = file;
  j["spec"] = sol.spec_name();
  j["time"] = r.t;
  j["point"] = nlohmann::json::object();
  j["gradient"] = nlohmann::json::object();
  for (std::size_t k = 0; k < names.size(); ++k) {
    j["point"][names[k]] = r.x[k];
    j["gradient"][names[k]] = r.g[static_cast<Eigen::Index>(k)];
  }
  j["value"] = r.v;
  j["satisfiable"] = r.verdict == "satisfiable";
  j["verdict"] = r.verdict;
  j["bound"] = sol.is_bound();
  if (r.e) {
    j["error"] = *r.e;
    if (r.verdict == "uncertain") {
      const auto ref = refinement(r, sol);
      j["refine_per_axis"] = std::isfinite(ref.factor) ? nlohmann::json(ref.factor) : nlohmann::json(nullptr);
      nlohmann::json nodes = nullptr;
      if (!ref.nodes.empty()) {
        nodes = nlohmann::json::object();
        for (std::size_t k = 0; k < names.size(); ++k) nodes[names[k]] = ref.nodes[k];
      }
      j["refine_nodes"] = nodes;
    }
  }
  if (!memory.empty()) j["memory"] = memory;
  return j;
}

/// "--nodes px=205,py=205": the refined grid to compile with.
std::string nodes_option(const Refinement& ref, const std::vector<std::string>& names) {
  std::vector<std::string> parts;
  for (std::size_t k = 0; k < names.size(); ++k) parts.push_back(fmt::format("{}={}", names[k], ref.nodes[k]));
  return fmt::format("--nodes {}", fmt::join(parts, ","));
}

/// The one-point text form (one --at).
void print_one(const Result& r, const std::vector<std::string>& names, const Solution& sol, const std::string& memory) {
  std::vector<std::string> coords, grads;
  for (std::size_t k = 0; k < names.size(); ++k) {
    coords.push_back(fmt::format("{} = {:g}", names[k], r.x[k]));
    grads.push_back(fmt::format("dV/d{} = {:.6g}", names[k], r.g[static_cast<Eigen::Index>(k)]));
  }
  const std::string spec = sol.spec_name().empty() ? std::string("the spec") : sol.spec_name();
  fmt::print("{} at {}, t = {:g}{}\n", spec, fmt::join(coords, ", "), r.t,
             memory.empty() ? std::string() : fmt::format(", with {} achieved (memory state)", memory));
  const char* bound = sol.is_bound() ? "  (a sound under-approximation of the value)" : "";
  if (r.e)
    fmt::print("  V = {:.6g} \u00b1 {:.3g}{}\n", r.v, *r.e, bound);
  else
    fmt::print("  V = {:.6g}{}\n", r.v, bound);
  // with an error estimate e the sign counts only where |V| > e
  const char* sign = r.e ? "V > e" : "V > 0";
  if (r.verdict == "satisfiable")
    fmt::print("  satisfiable: {}, the controller can guarantee {} from here whatever the disturbance does\n", sign, spec);
  else if (r.verdict == "unsatisfiable")
    fmt::print("  not satisfiable: {}, the disturbance can make {} fail from here\n", r.e ? "V < -e" : "V < 0", spec);
  else if (r.verdict == "unknown")
    fmt::print("  unknown: {} is a bound only; the exact value may still be positive\n", r.e ? "V <= e" : "V <= 0");
  else if (r.verdict == "uncertain") {
    const auto ref = refinement(r, sol);
    if (ref.nodes.empty())
      fmt::print("  uncertain at this resolution: |V| <= e, and V = 0 here: no grid of this estimate's order "
                 "settles the sign\n");
    else
      fmt::print("  uncertain at this resolution: |V| <= e (the error estimate); a grid about {:.2g}x finer per axis "
                 "({}) should settle the sign\n",
                 ref.factor, nodes_option(ref, names));
  } else
    fmt::print("  on the boundary: V = 0 (neither side is guaranteed at this resolution)\n");
  fmt::print("  gradient: {}\n", fmt::join(grads, ", "));
}

/// Several points: a header line, then one row a point (columns aligned).
void print_table(const std::vector<Result>& rs, const std::vector<std::string>& names) {
  const bool errors = !rs.empty() && rs.front().e.has_value();
  std::vector<std::string> head(names);
  head.push_back("t");
  head.push_back("V");
  if (errors) head.push_back("e");
  head.push_back("verdict");
  for (const auto& n : names) head.push_back("dV/d" + n);
  std::vector<std::vector<std::string>> rows{head};
  for (const auto& r : rs) {
    std::vector<std::string> row;
    for (double c : r.x) row.push_back(fmt::format("{:g}", c));
    row.push_back(fmt::format("{:g}", r.t));
    row.push_back(fmt::format("{:.6g}", r.v));
    if (errors) row.push_back(fmt::format("{:.3g}", r.e.value_or(0)));
    row.push_back(r.verdict);
    for (Eigen::Index k = 0; k < r.g.size(); ++k) row.push_back(fmt::format("{:.6g}", r.g[k]));
    rows.push_back(std::move(row));
  }
  std::vector<std::size_t> width(head.size(), 0);
  for (const auto& row : rows)
    for (std::size_t k = 0; k < row.size(); ++k) width[k] = std::max(width[k], row[k].size());
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t k = 0; k < row.size(); ++k)
      line += k + 1 < row.size() ? fmt::format("{:<{}}  ", row[k], width[k]) : row[k];
    fmt::print("{}\n", line);
  }
}

/// What the points evaluated to, and what printing them needs.
struct Evaluated {
  Solution sol;
  std::string label;  // --memory: the achieved set's label
  std::vector<Result> results;
};

/// --memory: the achieved set's label (an empty list is the empty set).
std::string memory_label(const Solution& sol, const std::optional<std::string>& memory) {
  if (!memory) return {};
  std::vector<std::string> names;
  if (!trimmed(*memory).empty())
    for (const auto& n : split_csv(*memory)) names.push_back(n);
  return sol.memory_label(names);
}

/// V and grad V at one point (of the memory state `label` with --memory).
Result evaluate(const Solution& sol, const Query& q, const std::string& label, bool memory) {
  Result r;
  r.t = q.t;
  check_state_names(q.given, sol.axis_names());  // every unknown name at once, with its state
  r.x = sol.point(q.coords);
  const bool errors = sol.has_error_estimate();
  if (!memory) {
    r.v = sol.value(r.x, q.t);
    r.g = sol.gradient(r.x, q.t);
    if (errors) r.e = sol.error(r.x, q.t);
  } else if (const auto k = sol.memory_stage_at(label, q.t)) {
    r.v = sol.stage_value(*k, r.x, q.t);
    r.g = sol.stage_gradient(*k, r.x, q.t);
    if (errors) r.e = sol.stage_error(*k, r.x, q.t);
  } else if (sol.memory_done(label)) {  // every task of a disjunct achieved: nothing remains
    r.v = std::numeric_limits<double>::infinity();
    r.g = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(r.x.size()));
    if (errors) r.e = 0.0;
  } else {
    throw std::invalid_argument(fmt::format("no value of memory state {} is stored at t = {:g} (a task it "
                                            "lacks can no longer be achieved then, or one it holds not yet)",
                                            label, q.t));
  }
  r.verdict = r.e ? hjc::verdict(r.v, *r.e, sol.is_bound()) : hjc::verdict(r.v, sol.is_bound());
  return r;
}

/// The points first (a usage mistake costs no file read), then V(., 0)
/// alone unless some point asks for another time, then each point.
Evaluated evaluate_all(const EvalArgs& args) {
  std::vector<Query> queries;
  for (const auto& item : args.at) queries.push_back(parse_at(item, args.time));
  if (!args.points.empty()) {
    // the header is checked against the file's states: read those first (cheap: no stages)
    const auto names = Solution::load(args.file, /*with_stages=*/false).axis_names();
    auto more = read_points(args.points, names, args.time);
    queries.insert(queries.end(), more.begin(), more.end());
  }
  bool other_times = args.time != 0.0;
  for (const auto& q : queries) other_times = other_times || q.t != 0.0;
  Evaluated e;
  e.sol = Solution::load(args.file, /*with_stages=*/other_times || args.memory.has_value());
  e.label = memory_label(e.sol, args.memory);
  const bool one = queries.size() == 1 && !args.at.empty();
  for (const auto& q : queries)
    e.results.push_back(as_input([&] { return evaluate(e.sol, q, e.label, args.memory.has_value()); },
                                 one ? args.file : fmt::format("{}: {}", args.file, q.where)));
  return e;
}

void print_results(const Evaluated& e, const EvalArgs& args) {
  const auto names = e.sol.axis_names();
  const bool one = args.at.size() == 1 && args.points.empty();
  if (args.json && one) {
    fmt::print("{}\n", to_json(e.results[0], names, e.sol, args.file, e.label).dump());
  } else if (args.json) {
    nlohmann::json all = nlohmann::json::array();
    for (const auto& r : e.results) all.push_back(to_json(r, names, e.sol, args.file, e.label));
    fmt::print("{}\n", all.dump());
  } else if (one) {
    print_one(e.results[0], names, e.sol, e.label);
  } else {
    print_table(e.results, names);
  }
}

int run_eval(const EvalArgs& args) {
  if (args.at.empty() && args.points.empty())
    return fail("eval", "give the point(s): --at name=value,... or --points FILE.csv");
  Evaluated evaluated;
  const int failed = run_guarded("eval", [&] {
    evaluated = evaluate_all(args);
    return 0;
  });
  if (failed != 0) return failed;
  print_results(evaluated, args);
  return 0;
}

}  // namespace

void add_eval_command(CLI::App& app, ExitCode& code) {
  auto [cmd, args] = add_value_command(app, code, run_eval);
  add_repeated(*cmd, "--at", args->at,
               "A point: name=value for every state, comma-separated (px=-5,py=0); repeat --at for several points");
  cmd->add_option("--points", args->points,
                  "A CSV file of points: a header of state names (and optionally t), then one point a row");
  add_value_time(*cmd, args->time);
  cmd->add_option("--memory", args->memory,
                  "For a conjunction of reach tasks: V of the memory state where these tasks (comma-separated names, "
                  "as `hjc plan` lists them) are achieved; default: none achieved (the spec's value)");
  cmd->add_flag("--json", args->json,
                "Print JSON: one object for one --at, else an array of one object a point (value, time, point, "
                "satisfiable, gradient, ...)");
}

}  // namespace hjc::cli
