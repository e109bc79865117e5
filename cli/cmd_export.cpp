// `hjc export OUT.h5 --controller -o table.h5|table.csv [--stage K]
//  [--max-rows N] [--threads N] [--force] [--json]`: the optimal control
// u*(x, t) and the worst disturbance d*(x, t) of a compiled spec at every
// grid node and stored time, for a robot without hjc
// (behaviour/controller_table.hpp, docs/export.md). A plan whose acting
// stage depends on the path is refused (one stage at a time: --stage); a
// table of more rows than --max-rows is refused before anything is
// computed. Exit 1: bad input; 2: usage; 130: Ctrl-C (no file written).
#include "behaviour/controller_table_write.hpp"
#include "cli/command.hpp"
#include "cli/point_args.hpp"
#include "compiler/solution.hpp"
#include "runtime/io/output_target.hpp"
#include "runtime/memory.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>

namespace hjc::cli {

namespace {

/// Rows (nodes x times) a table may have unless --max-rows says otherwise:
/// as many as a simulated trace's samples (about a GiB of CSV at most).
constexpr double kDefaultMaxRows = 1e7;

struct ExportArgs {
  std::string file;
  bool controller = false;
  std::string output;
  std::size_t stage = 0;  // 1-based; 0: the whole plan
  std::string max_rows;
  int threads = 0;
  bool force = false;
  bool json = false;
  static constexpr const char* name = "export";
  static constexpr const char* description =
      "Export a compiled spec's controller (.h5): u*(x, t) and d*(x, t) on the grid, as a .h5 or .csv table";
};

double max_rows(const ExportArgs& args) {
  if (args.max_rows.empty()) return kDefaultMaxRows;
  const double v = parse_number(args.max_rows, "--max-rows");
  if (!(v >= 1.0) || v != std::floor(v))
    throw std::invalid_argument(fmt::format("--max-rows: {} is not a positive whole number", args.max_rows));
  return v;
}

void print_json(const ExportArgs& args, const ControllerTable& table, const TableSize& size, std::size_t nodes,
                std::uint64_t bytes, double seconds) {
  nlohmann::json j;
  j["output"] = args.output;
  j["format"] = table_format(args.output) == TableFormat::csv ? "csv" : "h5";
  j["whole_plan"] = table.whole_plan;
  j["what"] = table.what;
  j["nodes"] = nodes;
  j["times"] = table.times();
  j["rows"] = size.rows;
  j["bytes"] = bytes;
  j["seconds"] = seconds;
  j["stages"] = nlohmann::json::array();
  for (const auto& s : table.stages)
    j["stages"].push_back({{"stage", s.stage + 1}, {"acts_from", s.from + s.start}, {"acts_until", s.until + s.start},
                           {"times", s.times.size()}});
  fmt::print("{}\n", j.dump());
}

int run_export(const ExportArgs& args) {
  return run_guarded("export", [&] {
    const auto [format, limit] = as_usage([&] {
      if (!args.controller)
        throw std::invalid_argument(
            "say what to export: --controller (the optimal control u* and the worst disturbance d* at every grid "
            "node and stored time)");
      if (args.threads < 0) throw std::invalid_argument(fmt::format("--threads: {} is negative", args.threads));
      return std::pair{table_format(args.output), max_rows(args)};
    });
    // where the table goes, checked before anything is read or computed (a device or a folder is never replaced)
    const std::string target = rt::output_target(args.output, args.force);
    // the table renamed over its own value file would leave the user without the values
    if (std::error_code same; std::filesystem::equivalent(target, args.file, same))
      throw InputError(fmt::format("-o {}: that is the value file being exported; write the table to another name",
                                   args.output));
    Solution sol = Solution::load(args.file);
    PlanController controller(sol);
    const ControllerTable table =
        controller_table(controller, args.stage ? std::optional<std::size_t>(args.stage - 1) : std::nullopt);
    const TableSize size = table_size(controller, table, format);
    const std::size_t nodes = rt::node_count(sol.axes());
    if (static_cast<double>(size.rows) > limit)
      throw InputError(fmt::format(
          "the table has {} rows ({} nodes x {} times), up to {} as {}: more than --max-rows {:g}; export one stage "
          "(--stage K), compile with fewer nodes or snapshots (--nodes, --every), or raise --max-rows",
          size.rows, nodes, table.times(), rt::format_bytes(size.bytes), format == TableFormat::csv ? "CSV" : "HDF5",
          limit));
    SigintFlag sigint;
    TableWriteOptions opts;
    opts.threads = static_cast<unsigned>(args.threads);
    opts.source = args.file;
    opts.stop = [] { return SigintFlag::interrupted(); };
    const auto t0 = std::chrono::steady_clock::now();
    if (!write_controller_table(target, format, controller, table, opts)) {
      fmt::print(stderr, "hjc export: interrupted; {} was not written\n", args.output);
      return 130;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::error_code ec;
    const auto bytes = static_cast<std::uint64_t>(std::filesystem::file_size(target, ec));
    if (args.json) {
      print_json(args, table, size, nodes, ec ? 0 : bytes, seconds);
      return 0;
    }
    fmt::print("wrote {}: u* and d* of {}\n  {} nodes x {} times = {} rows, {}, {:.2f} s\n", args.output, table.what,
               nodes, table.times(), size.rows, rt::format_bytes(ec ? 0 : bytes), seconds);
    return 0;
  });
}

}  // namespace

void add_export_command(CLI::App& app, ExitCode& code) {
  auto [cmd, args] = add_value_command(app, code, run_export);
  cmd->add_flag("--controller", args->controller,
                "Export the controller: u*(x, t) and d*(x, t) at every grid node and stored time");
  cmd->add_option("-o,--output", args->output,
                  "The table: .h5 (arrays per stage, the grid, how to interpolate) or .csv (t, stage, states, u, d "
                  "per row)")
      ->required()
      ->check(non_empty_path());
  cmd->add_option("--stage", args->stage,
                  "Export this stage alone (1-based, as `hjc plan` lists them): for plans whose stages hand over "
                  "along the path")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 20));
  cmd->add_option("--max-rows", args->max_rows,
                  "Refuse a table of more rows (nodes x times) than this (default 1e7)");
  cmd->add_option("--threads", args->threads, "Worker threads (default: every core)")->check(thread_count());
  cmd->add_flag("--force", args->force, "Replace a read-only file at -o (a device or a folder never is)");
  cmd->add_flag("--json", args->json, "Print one JSON object (output, rows, nodes, times, stages, bytes)");
}

}  // namespace hjc::cli
