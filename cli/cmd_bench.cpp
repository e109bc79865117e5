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
#include <string>
#include <vector>

namespace hjc::cli {

void add_bench_command(CLI::App& app, ExitCode& code) {
  struct Options {
    std::string problem = "all";
    std::vector<int> threads{1, 2};
    std::string scheme = "weno5";
    std::string precision = "double";
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("bench", "Time the grid runtime on fixed 2-D, 3-D (Air3D) and 4-D problems");
  cmd->add_option("--problem", opt->problem, "drone2d, air3d, robots4d or all")
      ->check(CLI::IsMember({"drone2d", "air3d", "robots4d", "all"}));
  cmd->add_option("--threads", opt->threads, "thread counts to run (e.g. --threads 1 2 4)")->delimiter(',');
  cmd->add_option("--scheme", opt->scheme, "upwind1, eno2, eno3 or weno5")
      ->check(CLI::IsMember({"upwind1", "eno2", "eno3", "weno5"}));
  cmd->add_option("--precision", opt->precision, "double or single: what V is computed in")
      ->check(CLI::IsMember({"single", "double"}));
  cmd->callback([opt, &code] {
    std::vector<hjc::bench::BenchProblem> problems;
    if (opt->problem == "all" || opt->problem == "drone2d") problems.push_back(hjc::bench::drone2d());
    if (opt->problem == "all" || opt->problem == "air3d") problems.push_back(hjc::bench::air3d());
    if (opt->problem == "all" || opt->problem == "robots4d") problems.push_back(hjc::bench::robots4d());
    fmt::print("{:<10} {:>9} {:>7} {:>9} {:>6} {:>10} {:>16} {:>12}\n", "problem", "nodes", "threads", "precision",
               "steps", "wall s", "node updates/s", "ms/RK stage");
    for (const auto& p : problems)
      for (int th : opt->threads) {
        rt::SolverSettings set;
        set.threads = th;
        set.scheme = rt::parse_scheme(opt->scheme);
        set.precision = rt::parse_precision(opt->precision);
        try {
          const rt::GroupResult r = rt::solve_stage(p.grid, p.stage, set);
          const double stages = static_cast<double>(r.steps * r.rk_stages);
          fmt::print("{:<10} {:>9} {:>7} {:>9} {:>6} {:>10.3f} {:>16.4g} {:>12.3f}\n", p.name, p.grid.size(), th,
                     rt::to_string(set.precision), r.steps, r.wall_seconds,
                     static_cast<double>(p.grid.size()) * stages / r.wall_seconds, 1e3 * r.wall_seconds / stages);
        } catch (const rt::SolveError& e) {
          fmt::print(stderr, "hjc bench: {}: {}\n", p.name, e.what());
          code.value = 1;
          return;
        }
      }
  });
}

}  // namespace hjc::cli
