// compile: the whole of `hjc compile` as a library call (see compile.hpp).
#include "compiler/compile.hpp"

#include "compiler/build/build_model.hpp"
#include "compiler/lower/memory_budget.hpp"
#include "compiler/lower/preflight.hpp"
#include "grammar/parse.hpp"
#include "runtime/communicator.hpp"
#include "runtime/interpolate.hpp"
#include "runtime/io/output_target.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace hjc {

namespace fs = std::filesystem;

std::string default_spec(const Model& model) {
  const std::string file = model.source ? model.source->name() : std::string("the spec file");
  if (model.specs.size() == 1) return model.specs.front().name;
  if (model.specs.empty()) throw std::invalid_argument(fmt::format("{} defines no spec", file));
  std::vector<std::string> names;
  for (const auto& s : model.specs) names.push_back(s.name);
  throw std::invalid_argument(fmt::format("{} defines {} specs ({}); choose one with --spec NAME", file,
                                          model.specs.size(), fmt::join(names, ", ")));
}

std::string output_path(const std::string& spec_file, const std::string& block_output, const std::string& requested) {
  if (!requested.empty()) return requested;
  if (!block_output.empty())
    return fs::path(block_output).is_absolute() ? block_output : (fs::path(spec_file).parent_path() / block_output).string();
  return fs::path(spec_file).replace_extension(".h5").string();
}

void check_writable(const std::string& path, const std::string& spec_file) {
  const fs::path out = path;
  const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw std::invalid_argument(fmt::format("cannot write {}: {} is not a directory", path, dir.string()));
  if (::access(dir.c_str(), W_OK) != 0)
    throw std::invalid_argument(fmt::format("cannot write {}: no permission to write in {}", path, dir.string()));
  if (fs::is_directory(out, ec)) throw std::invalid_argument(fmt::format("cannot write {}: it is a directory", path));
  if (fs::exists(out, ec) && fs::equivalent(out, spec_file, ec))
    throw std::invalid_argument(fmt::format("-o {} is the spec file itself; choose another output", path));
}

std::vector<Diagnostic> output_time_warnings(const Model& model, const Plan& plan, const ResolvedSettings& settings) {
  double horizon = 0;
  for (const auto& st : plan.stages)
    if (!st.solve_once) horizon = std::max(horizon, st.t1);
  std::vector<Diagnostic> out;
  for (double t : settings.output_times) {
    if (t <= horizon + 1e-9) continue;
    Diagnostic d;
    d.severity = Severity::warning;
    d.file = model.source ? model.source->name() : std::string("<spec>");
    for (const auto& b : model.solve_blocks)  // where the time is written, when a block says it
      if ((b.spec.empty() || b.spec == plan.spec) && b.output_times)
        for (const auto& o : *b.output_times)
          if (o.t == t) d.span = o.span;
    d.message = fmt::format("output time {:g} is after the end of {} (t = {:g}); nothing is stored there", t,
                            plan.spec, horizon);
    out.push_back(std::move(d));
  }
  return out;
}

Summary summarize(const Solution& solution) {
  Summary s;
  const auto& V = solution.data().answer.values;
  const auto& piece = solution.data().piece;  // a distributed solve: this rank's box, the figures over all
  s.nodes = rt::node_count(solution.axes());
  s.bound = solution.is_bound();
  s.snapshots = 1;
  for (const auto& st : solution.data().stages) s.snapshots += st.snapshots.size();
  s.data_bytes = static_cast<std::uint64_t>(s.snapshots) * s.nodes * sizeof(double);
  if (s.nodes == 0) return s;
  double lo = V.empty() ? rt::kInf : *std::min_element(V.begin(), V.end());
  double hi = V.empty() ? -rt::kInf : *std::max_element(V.begin(), V.end());
  std::uint64_t positive = static_cast<std::uint64_t>(std::count_if(V.begin(), V.end(), [](double v) { return v > 0; }));
  if (piece) {
    piece->comm->min(std::span<double>(&lo, 1));
    piece->comm->max(std::span<double>(&hi, 1));
    piece->comm->sum(std::span<std::uint64_t>(&positive, 1));
  }
  s.v_min = lo;
  s.v_max = hi;
  s.positive_share = static_cast<double>(positive) / static_cast<double>(s.nodes);
  const auto& E = solution.data().answer.errors;
  if (solution.has_error_estimate() && E.size() == V.size() && !piece) {
    ErrorSummary es;
    std::vector<double> sorted = E;
    const auto mid = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
    std::nth_element(sorted.begin(), mid, sorted.end());
    es.median = *mid;
    es.max = *std::max_element(E.begin(), E.end());
    std::size_t uncertain = 0;
    for (std::size_t i = 0; i < V.size(); ++i) uncertain += std::abs(V[i]) <= E[i] ? 1 : 0;
    es.uncertain_share = static_cast<double>(uncertain) / static_cast<double>(V.size());
    es.coarse_nodes = solution.stats.error_coarse_nodes;
    es.coarser_nodes = solution.stats.error_coarser_nodes;
    es.coarse_seconds = solution.stats.error_coarse_seconds;
    s.error = std::move(es);
  }
  return s;
}

std::string verdict(double value, bool bound) {
  if (value > 0) return "satisfiable";
  if (bound) return "unknown";
  if (value < 0) return "unsatisfiable";
  return "boundary";
}

std::string verdict(double value, double error, bool bound) {
  if (value > error) return "satisfiable";
  if (bound) return "unknown";
  if (value < -error) return "unsatisfiable";
  return "uncertain";
}

double refinement_factor(double value, double error, double order) {
  if (value == 0) return rt::kInf;
  return std::max(1.0, std::pow(error / std::abs(value), 1.0 / order));
}

namespace {

/// parse, build and plan: the spec file's text -> SpecFile -> Model -> Plan (diagnostics
/// rendered against the file).
Model parse_build_plan(const std::string& spec_file, const std::string& spec, const PlanOptions& options, Plan& plan_out) {
  auto parsed = parse_file(spec_file);
  const auto source = parsed.source;
  try {
    Model model = build_model(std::move(parsed).take());
    plan_out = plan(model, spec.empty() ? default_spec(model) : spec, options);
    return model;
  } catch (const DiagnosticError& e) {
    throw DiagnosticError(e.diagnostics(), source);
  }
}

/// What the user is told before the solve: the model's, the plan's and the
/// settings' warnings (output times, the grid against the scheme's stencil),
/// in that order.
std::vector<Diagnostic> warnings_of(const Compiled& c) {
  std::vector<Diagnostic> w = c.model.warnings;
  w.insert(w.end(), c.plan.warnings.begin(), c.plan.warnings.end());
  const auto late = output_time_warnings(c.model, c.plan, c.settings);
  w.insert(w.end(), late.begin(), late.end());
  const auto coarse = stencil_warnings(c.model, c.settings);
  w.insert(w.end(), coarse.begin(), coarse.end());
  return w;
}

/// preflight: what a solve would refuse only after long work, or never:
/// more time steps than a solve may take, a predicate that is not finite on
/// the grid (a DiagnosticError at the spec text). A plan refused for memory
/// is left to solve(), whose message says what to change, and its grid is
/// not evaluated.
void preflight_pass(const Compiled& c) {
  std::vector<Diagnostic> errors;
  if (auto d = step_refusal(c.model, c.plan, c.settings)) errors.push_back(std::move(*d));
  if (errors.empty() && !memory_shortfall(c.plan, c.settings, 0, /*streamed=*/true, &c.model))  // the least it may need
    if (auto d = predicate_refusal(c.model, c.plan, c.settings)) errors.push_back(std::move(*d));
  if (!errors.empty()) throw DiagnosticError(std::move(errors), c.model.source);
}

/// The size of the file written, for the summary.
void file_size_pass(Compiled& c) {
  std::error_code ec;
  const auto size = fs::file_size(c.output_path, ec);
  c.summary.file_bytes = ec ? 0 : static_cast<std::uint64_t>(size);
}

}  // namespace

// The passes, in order: parse and build (SpecFile -> Model), plan (-> Plan),
// resolve (the options over the spec's `solve` block -> ResolvedSettings),
// preflight (time steps, predicates: lower/preflight.hpp), solve (lowering and the stage solves -> Solution, writing the .h5 file as
// it goes). `hjc plan --emit lowered` prints the lowered plan the solve runs.
Compiled compile(const CompileRequest& request) {
  Compiled c;
  c.model = parse_build_plan(request.spec_file, request.spec, request.plan, c.plan);
  c.settings = resolve_settings(c.model, c.plan.spec, request.solve);
  preflight_pass(c);
  c.warnings = warnings_of(c);
  c.output_path = output_path(request.spec_file, c.settings.output_path, request.output);
  if (request.write_file) {
    c.output_path = rt::output_target(c.output_path, request.force);  // throws std::invalid_argument
    check_writable(c.output_path, request.spec_file);
  }
  if (request.before_solve) request.before_solve(c);
  SolveOptions options = request.solve;
  if (request.write_file) options.output_file = c.output_path;  // the snapshots streamed, none kept
  c.solution = solve(c.model, c.plan, c.settings, options);
  c.summary = summarize(c.solution);
  if (request.write_file) file_size_pass(c);
  return c;
}

}  // namespace hjc
