// `hjc bench [--problem drone2d|air3d|robots4d|all] [--threads 1,2] [--scheme weno5] [--precision double]`:
// solves the fixed benchmark problems of bench/problems.hpp (the same ones as
// the hjc-bench binary) and prints, per problem and thread count, the node
// updates per second (nodes x steps x RK stages / wall seconds),
// the time per RK stage and the wall time. Exit 0, or 1 on a solver error.
#include "bench/problems.hpp"
#include "cli/command.hpp"
#include "runtime/stage_solver.hpp"

#include <fmt/core.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hjc::cli {

namespace {

struct BenchArgs {
  std::string problem = "all";
  std::vector<int> threads{1, 2};
  std::string scheme = "weno5";
  std::string precision = "double";
  static constexpr const char* name = "bench";
  static constexpr const char* description = "Time the grid runtime on fixed 2-D, 3-D (Air3D) and 4-D problems";
};

/// The problems --problem names, in the table's order.
std::vector<bench::BenchProblem> chosen_problems(const std::string& problem) {
  std::vector<bench::BenchProblem> problems;
  if (problem == "all" || problem == "drone2d") problems.push_back(bench::drone2d());
  if (problem == "all" || problem == "air3d") problems.push_back(bench::air3d());
  if (problem == "all" || problem == "robots4d") problems.push_back(bench::robots4d());
  return problems;
}

/// The table: one row per problem and thread count. A solver error ends it
/// ("hjc bench: PROBLEM: WHAT", exit 1); anything else is an internal error.
int run_bench(const BenchArgs& args) {
  const char* running = nullptr;  // the problem being solved
  const OwnRule solver_error = [&running](const std::exception& e) -> std::optional<int> {
    if (!running || !dynamic_cast<const rt::SolveError*>(&e)) return std::nullopt;
    fmt::print(stderr, "hjc bench: {}: {}\n", running, e.what());
    return 1;
  };
  return run_guarded("bench", [&] {
    const auto problems = chosen_problems(args.problem);
    fmt::print("{:<10} {:>9} {:>7} {:>9} {:>6} {:>10} {:>16} {:>12}\n", "problem", "nodes", "threads", "precision",
               "steps", "wall s", "node updates/s", "ms/RK stage");
    for (const auto& p : problems)
      for (int th : args.threads) {
        rt::SolverSettings set;
        set.threads = th;
        set.scheme = rt::parse_scheme(args.scheme);
        set.precision = rt::parse_precision(args.precision);
        running = p.name.c_str();
        const rt::GroupResult r = rt::solve_stage(p.grid, p.stage, set);
        running = nullptr;
        const double stages = static_cast<double>(r.steps * r.rk_stages);
        fmt::print("{:<10} {:>9} {:>7} {:>9} {:>6} {:>10.3f} {:>16.4g} {:>12.3f}\n", p.name, p.grid.size(), th,
                   rt::to_string(set.precision), r.steps, r.wall_seconds,
                   static_cast<double>(p.grid.size()) * stages / r.wall_seconds, 1e3 * r.wall_seconds / stages);
      }
    return 0;
  }, Others::internal, solver_error);
}

}  // namespace

void add_bench_command(CLI::App& app, ExitCode& code) {
  auto [cmd, args] = add_command(app, code, run_bench);
  cmd->add_option("--problem", args->problem, "drone2d, air3d, robots4d or all")
      ->check(CLI::IsMember({"drone2d", "air3d", "robots4d", "all"}));
  cmd->add_option("--threads", args->threads, "thread counts to run (e.g. --threads 1 2 4)")
      ->delimiter(',')
      ->check(thread_count());
  cmd->add_option("--scheme", args->scheme, rt::scheme_list())->check(CLI::IsMember(scheme_choices()));
  cmd->add_option("--precision", args->precision, "double or single: what V is computed in")
      ->check(CLI::IsMember({"single", "double"}));
}

}  // namespace hjc::cli
