#include "runtime/memory.hpp"

#include "runtime/blocks.hpp"
#include "runtime/edge_bounds.hpp"

#include <fmt/core.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <algorithm>
#include <functional>
#include <thread>
#include <unistd.h>

namespace hjc::rt {

std::optional<std::uint64_t> parse_byte_size(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
  std::size_t i = 0;
  while (i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.')) ++i;
  if (i == 0) return std::nullopt;
  double number = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + i, number);
  if (ec != std::errc() || ptr != text.data() + i || !std::isfinite(number) || number < 0) return std::nullopt;
  std::string unit;
  for (char c : text.substr(i)) if (c != ' ') unit += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  double scale = 1;
  if (unit.empty() || unit == "B") scale = 1;
  else {
    const char prefix = unit[0];
    const std::string rest = unit.substr(1);
    if (!(rest.empty() || rest == "B" || rest == "IB")) return std::nullopt;
    switch (prefix) {
      case 'K': scale = 1024.0; break;
      case 'M': scale = 1024.0 * 1024.0; break;
      case 'G': scale = 1024.0 * 1024.0 * 1024.0; break;
      case 'T': scale = 1024.0 * 1024.0 * 1024.0 * 1024.0; break;
      default: return std::nullopt;
    }
  }
  double bytes = number * scale;
  if (bytes >= 1.8e19) return std::nullopt;
  return static_cast<std::uint64_t>(std::llround(bytes));
}

std::string format_bytes(std::uint64_t bytes) {
  static const char* const units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  if (bytes < 1024) return fmt::format("{} B", bytes);
  double value = static_cast<double>(bytes);
  int unit = 0;
  while (value >= 1024.0 && unit < 6) {
    value /= 1024.0;
    ++unit;
  }
  return fmt::format("{:.2f} {}", value, units[unit]);
}

std::uint64_t physical_memory_bytes() {
  long pages = sysconf(_SC_PHYS_PAGES);
  long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return 0;
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size);
}

MemoryBreakdown memory_breakdown(const Grid& grid, const MemoryCounts& counts, const SolverSettings& settings) {
  const bool single = settings.precision == Precision::float32;
  const std::uint64_t nodes = grid.size();
  const std::uint64_t arr = nodes * sizeof(double);
  const std::uint64_t value = nodes * (single ? sizeof(float) : sizeof(double));  // V in the solver's precision
  MemoryBreakdown m;
  m.values = value * counts.stages * (settings.rk_order >= 2 ? 3 : 2);  // v and the Runge-Kutta buffers
  // sources stay double; in single precision a coefficient field also has a
  // float copy for the Hamiltonian
  m.fields = arr * counts.fields + sizeof(double) * static_cast<std::uint64_t>(counts.sub_field_values);
  if (single) m.fields += nodes * sizeof(float) * counts.coefficient_fields;
  if (counts.terminals_released) {
    const std::uint64_t rk = value * counts.stages * (settings.rk_order >= 2 ? 2 : 1);
    m.released = std::min(arr * counts.terminal_fields, rk);
  }
  const std::size_t changing = std::min(counts.changing_tubes, counts.stages);
  const std::size_t lazy = std::min(counts.lazy_edges, counts.stages - changing);
  const std::size_t traced = std::min(counts.traced_edges, counts.stages - changing - lazy);
  m.edges = (static_cast<std::uint64_t>(changing) * edge_bounds_doubles(grid, true) +
             static_cast<std::uint64_t>(counts.stages - changing - lazy - traced) * edge_bounds_doubles(grid, false) +
             static_cast<std::uint64_t>(traced) *
                 edge_bounds_doubles(grid, false, true, true, traced_stored_axes(grid))) *
            sizeof(double);
  m.snapshots = arr * counts.snapshots;  // handed back in double (StageResult)
  if (settings.local_bounds)  // the binding and near masks
    m.masks = static_cast<std::uint64_t>(counts.stages) * grid.size() * 2;
  if (grid.dims() > 0) {
    const BlockPlan plan(grid);
    const std::uint64_t per_thread =
        single ? BlockScratchT<float>::values(grid.dims(), plan) * sizeof(float) + WideScratch::doubles(plan) * sizeof(double)
               : BlockScratch::values(grid.dims(), plan) * sizeof(double);
    const std::uint64_t spread = counts.sub_fields ? 2 * plan.len * sizeof(double) : 0;  // tube_scratch_
    m.scratch = static_cast<std::uint64_t>(settings.threads > 0 ? static_cast<unsigned>(settings.threads)
                                                                : std::max(1u, std::thread::hardware_concurrency())) *
                (per_thread + spread);
  }
  return m;
}

std::uint64_t estimate_memory_bytes(const Grid& grid, const MemoryCounts& counts, const SolverSettings& settings) {
  return memory_breakdown(grid, counts, settings).total();
}

std::string MemoryBreakdown::per_node(std::size_t nodes) const {
  const double n = nodes ? static_cast<double>(nodes) : 1.0;
  auto b = [&](std::uint64_t x) { return fmt::format("{:.3g} B", static_cast<double>(x) / n); };
  const std::string terminal =
      released ? fmt::format(" (the terminals' {} of them freed before the RK buffers)", b(released)) : "";
  return fmt::format("V and RK buffers {}, fields {}{}, masks {}, edges {}, snapshots {}, scratch {} per node",
                     b(values), b(fields), terminal, b(masks), b(edges), b(snapshots), b(scratch));
}

std::uint64_t estimate_memory_bytes(const Grid& grid, std::span<const Stage> group, const SolverSettings& settings) {
  return memory_breakdown(grid, group, settings).total();
}

MemoryBreakdown memory_breakdown(const Grid& grid, std::span<const Stage> group, const SolverSettings& settings,
                                 bool terminals_released) {
  MemoryCounts c;
  c.terminals_released = terminals_released;
  c.stages = group.size();
  c.changing_tubes = 0;
  // as the solver decides it (group_setup.cpp, compile_stage): constant or fixed-field tubes are static
  auto fixed = [](const Source& s) {
    return s.kind == Source::Kind::constant || s.kind == Source::Kind::field || s.kind == Source::Kind::sub_field ||
           is_sub_fold(s);
  };
  for (const Stage& st : group) {
    const bool still = fixed(st.target) && fixed(st.constraint);
    c.changing_tubes += still ? 0 : 1;
    c.lazy_edges += still && st.terminal.kind == Source::Kind::constant ? 1 : 0;  // no face arrays (edge_bounds.hpp)
    c.traced_edges += still && st.terminal.kind != Source::Kind::constant && st.terminal_ghosts &&
                              st.terminal_ghosts->traced() && traced_ceilings_pay(grid)
                          ? 1
                          : 0;
  }
  std::function<void(const Source&)> source = [&](const Source& s) {
    if (s.kind == Source::Kind::sub_field) {  // the values of its axes only
      c.sub_field_values += s.data ? s.data->size() : 0;
      ++c.sub_fields;
      return;
    }
    if (is_sub_fold(s)) {  // its operands' values, no buffer of the grid
      for (const Source& a : *s.args) c.sub_field_values += a.data ? a.data->size() : 0;
      ++c.sub_fields;
      return;
    }
    // a stage value is that stage's V, except in single precision: widened
    // to double into a buffer of its own (group_setup.cpp, tube_values)
    if (s.kind != Source::Kind::constant &&
        (s.kind != Source::Kind::stage_value || settings.precision == Precision::float32))
      ++c.fields;
    if (s.args)
      for (const Source& a : *s.args) source(a);
  };
  auto coefficient = [&](const Source& s) {
    if (s.kind == Source::Kind::axis_field) return;  // one axis's values, and len per thread: no grid array
    if (s.kind != Source::Kind::constant) ++c.coefficient_fields;
    source(s);
  };
  for (const Stage& st : group) {
    if (st.dynamics) {
      for (const auto& s : st.dynamics->f0) coefficient(s);
      for (const auto& s : st.dynamics->G) coefficient(s);
      for (const auto& s : st.dynamics->D) coefficient(s);
    }
    source(st.target);
    source(st.constraint);
    const std::size_t before = c.fields;
    source(st.terminal);
    c.terminal_fields += c.fields - before;
    std::vector<double> outs = st.output_times;
    std::sort(outs.begin(), outs.end());
    outs.erase(std::unique(outs.begin(), outs.end()), outs.end());
    c.snapshots += outs.size() + (st.converge ? 1 : 0);  // a converging stage keeps V at its last checkpoint
  }
  // handed to the sink as computed, none kept: V itself in double, else one
  // double copy (the solver's buffer for them)
  if (settings.snapshot_sink) c.snapshots = (c.snapshots > 0 && settings.precision == Precision::float32) ? 1 : 0;
  return memory_breakdown(grid, c, settings);
}

std::uint64_t memory_limit(std::uint64_t max_memory_bytes) {
  return max_memory_bytes != 0 ? max_memory_bytes : physical_memory_bytes();
}

std::string memory_refusal(std::uint64_t need, std::uint64_t limit, std::size_t nodes) {
  return fmt::format("the solve needs about {} ({} bytes) of memory, over the limit of {} ({} bytes) on {} nodes; "
                     "use a coarser grid or raise the limit",
                     format_bytes(need), need, format_bytes(limit), limit, nodes);
}

}  // namespace hjc::rt
