#include "behaviour/controller_table_write.hpp"

#include "compiler/version.hpp"
#include "runtime/input_set.hpp"
#include "runtime/interpolate.hpp"
#include "runtime/io/atomic_file.hpp"
#include "runtime/io/control_table_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace hjc {

const char* const table_interpolation_note =
    "u and d are sampled at the grid's nodes (/grid/points) and at each stage's stored times (its times). At time t "
    "use the stage whose [acts_from, acts_until) holds t (the last one up to and including acts_until). hjc's own "
    "controller interpolates grad V between nodes (multilinearly) and times (linearly) and takes u* = argmax over U "
    "of grad V . G u there; from this table, interpolate u and d the same way (multilinearly in x, linearly in t): "
    "U and D are convex, so the result is admissible, and where the corners of the cell and both times agree it is "
    "the table's value exactly. u* is bang-bang (each box component at an end, a ball's point on its sphere), so "
    "across its switching surface interpolation blends the two ends, and the nearest node keeps it bang-bang but "
    "moves the switch by up to half a cell (docs/export.md)";

namespace {

/// A set in words: `box [lo, hi] x ...`, `ball(centre (c), radius r)`.
std::string describe(const rt::InputSet& set) {
  std::vector<std::string> parts;
  for (const auto& f : set.factors) {
    if (f.kind == rt::SetFactor::Kind::box) {
      std::vector<std::string> sides;
      for (std::size_t i = 0; i < f.dim(); ++i) sides.push_back(fmt::format("[{}, {}]", f.lo[i], f.hi[i]));
      parts.push_back(fmt::format("box {}", fmt::join(sides, " x ")));
    } else {
      parts.push_back(fmt::format("ball(centre ({}), radius {})", fmt::join(f.center, ", "), f.radius));
    }
  }
  return parts.empty() ? "none" : fmt::format("{}", fmt::join(parts, " x "));
}

std::string clock_of(const PlanController& controller, const TableStage& s) {
  return controller.plan().stages[s.stage].solve_once ? "the time since the hand-over into the stage (a stage solved once)"
                                                      : "absolute: the spec's time, t = 0 at the start";
}

rt::ControlTableLayout layout_of(const PlanController& controller, const ControllerTable& table,
                                 const std::string& source) {
  const Solution& sol = controller.solution();
  rt::ControlTableLayout l;
  l.axes = sol.axes();
  l.control_names = control_names(sol);
  l.disturbance_names = disturbance_names(sol);
  for (const auto& s : table.stages) {
    rt::ControlTableStage st;
    st.plan_stage = s.stage + 1;
    st.name = sol.data().stages[s.stage].name;
    st.acts_from = s.from + s.start;
    st.acts_until = s.until + s.start;
    st.clock = clock_of(controller, s);
    for (double tau : s.times) st.times.push_back(tau + s.start);
    l.stages.push_back(std::move(st));
  }
  const auto& dyn = sol.dynamics();
  l.attributes = {
      {"hjc_version", version_string()},
      {"spec_name", sol.spec_name()},
      {"value_file", source},
      {"what", table.what},
      {"interpolation", table_interpolation_note},
      {"axis_order", "row-major (C order): u[k, i_0, ..., i_{d-1}, j] is component j (control_names[j]) at time "
                     "times[k] and the node (grid/points/<names[0]>[i_0], ...); MATLAB's h5read reverses the "
                     "dimensions"},
      {"control_set", describe(dyn.U)},
      {"disturbance_set", describe(dyn.Dset)},
      {"units", "the spec's: states as the grid declares them, times in the spec's time unit, u and d in the units "
                "the dynamics multiply them in"},
      {"disturbance", "d* = argmin over D of grad V . D d, the disturbance the value function assumes (hjc "
                      "simulate's worst case adds a look-ahead over D's extreme points)"},
      {"spec_text", sol.data().spec_text},
  };
  return l;
}

std::string csv_header(const Solution& sol) {
  std::vector<std::string> cols{"t", "stage"};
  for (const auto& a : sol.axes()) cols.push_back(a.name);
  for (const auto& n : control_names(sol)) cols.push_back(n);
  for (const auto& n : disturbance_names(sol)) cols.push_back(n);
  return fmt::format("{}\n", fmt::join(cols, ","));
}

std::size_t width(double v) { return fmt::formatted_size("{}", v); }

/// One time's rows, streamed into `out` in pieces of about a MiB.
void append_rows(rt::AtomicTextFile& out, const Solution& sol, double t, std::size_t stage,
                 const std::vector<double>& u, const std::vector<double>& d) {
  const auto& axes = sol.axes();
  std::vector<std::size_t> shape;
  for (const auto& a : axes) shape.push_back(a.nodes);
  const rt::IndexBox box(shape);
  const std::size_t n = box.size(), nu = n ? u.size() / n : 0, nd = n ? d.size() / n : 0;
  std::vector<std::vector<double>> points;
  for (const auto& a : axes) points.push_back(a.points());
  const std::string lead = fmt::format("{},{}", t, stage + 1);
  fmt::memory_buffer buf;
  for (std::size_t i = 0; i < n; ++i) {
    const rt::MultiIndex idx = box.multi(i);
    fmt::format_to(std::back_inserter(buf), "{}", lead);
    for (std::size_t k = 0; k < axes.size(); ++k) fmt::format_to(std::back_inserter(buf), ",{}", points[k][idx[k]]);
    for (std::size_t j = 0; j < nu; ++j) fmt::format_to(std::back_inserter(buf), ",{}", u[i * nu + j]);
    for (std::size_t j = 0; j < nd; ++j) fmt::format_to(std::back_inserter(buf), ",{}", d[i * nd + j]);
    buf.push_back('\n');
    if (buf.size() >= (std::size_t{1} << 20)) {
      out.append({buf.data(), buf.size()});
      buf.clear();
    }
  }
  out.append({buf.data(), buf.size()});
}

}  // namespace

TableFormat table_format(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".csv") return TableFormat::csv;
  if (ext == ".h5" || ext == ".hdf5") return TableFormat::h5;
  throw std::invalid_argument(fmt::format(
      "-o {}: {}; write the table to a .h5 file (HDF5: arrays per stage with the grid) or a .csv file (one row per "
      "node and time)",
      path, ext.empty() ? "the name has no extension" : fmt::format("'{}' is not a format of tables", ext)));
}

TableSize table_size(const PlanController& controller, const ControllerTable& table, TableFormat format) {
  const Solution& sol = controller.solution();
  const std::uint64_t nodes = rt::node_count(sol.axes());
  TableSize size;
  size.rows = nodes * table.times();
  if (format == TableFormat::h5) {
    size.bytes = rt::control_table_bytes(layout_of(controller, table, ""));
    return size;
  }
  // each row: t and the stage, the node's coordinates (their widths summed
  // exactly over the grid), and at most 24 characters a component
  const auto& axes = sol.axes();
  const std::size_t inputs = control_names(sol).size() + disturbance_names(sol).size();
  std::uint64_t coords = 0;  // summed over every node
  for (const auto& a : axes) {
    std::uint64_t w = 0;
    for (double x : a.points()) w += width(x) + 1;
    coords += w * (nodes / a.nodes);
  }
  std::uint64_t bytes = csv_header(sol).size();
  for (const auto& s : table.stages)
    for (double tau : s.times)
      bytes += nodes * (width(tau + s.start) + 1 + fmt::formatted_size("{}", s.stage + 1) + 1 + 25 * inputs) + coords;
  size.bytes = bytes;
  return size;
}

namespace {

bool write_table(const std::string& path, TableFormat format, const PlanController& controller,
                 const ControllerTable& table, rt::ThreadPool& pool, const std::function<bool()>& stopped,
                 const std::string& source) {
  const Solution& sol = controller.solution();
  std::vector<double> u, d;
  if (format == TableFormat::h5) {
    rt::ControlTableFile out(path, layout_of(controller, table, source));
    for (std::size_t j = 0; j < table.stages.size(); ++j)
      for (std::size_t k = 0; k < table.stages[j].times.size(); ++k) {
        if (stopped()) return false;
        table_at_nodes(controller, table.stages[j], table.stages[j].times[k], u, d, pool);
        out.write(j, k, u.data(), d.data());
      }
    if (stopped()) return false;
    out.commit();
    return true;
  }
  rt::AtomicTextFile out(path);
  out.append(csv_header(sol));
  for (const auto& s : table.stages)
    for (double tau : s.times) {
      if (stopped()) return false;
      table_at_nodes(controller, s, tau, u, d, pool);
      append_rows(out, sol, tau + s.start, s.stage, u, d);
    }
  if (stopped()) return false;
  out.commit();
  return true;
}

}  // namespace

bool write_controller_table(const std::string& path, TableFormat format, const PlanController& controller,
                            const ControllerTable& table, const TableWriteOptions& options) {
  const Solution& sol = controller.solution();
  (void)sol.dynamics();  // the lazy parts built before threads share them
  rt::ThreadPool pool(options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency()));
  auto stopped = [&] { return options.stop && options.stop(); };
  try {
    return write_table(path, format, controller, table, pool, stopped, options.source);
  } catch (...) {
    // a signal removes the temporary file at once (pending_files.hpp), which can fail the writer
    // that is making it: that is the stop, not an error of its own
    if (stopped()) return false;
    throw;
  }
}

}  // namespace hjc
