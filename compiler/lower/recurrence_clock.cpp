// recurrence_clock: V on the clock's nodes, block by block backward until row 0 converges (see the header).
#include "compiler/lower/recurrence_clock.hpp"

#include "runtime/communicator.hpp"
#include "runtime/convergence.hpp"
#include "runtime/sub_field.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

namespace hjc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A time-invariant tube's values at every node (a constant, a field, a field of some axes or a min or max of such).
std::vector<double> values_of(const rt::Source& s, const rt::Grid& grid, const char* what) {
  const std::size_t n = grid.size();
  if (s.kind == rt::Source::Kind::constant) return std::vector<double>(n, s.value);
  if (s.kind == rt::Source::Kind::field && s.data && s.data->size() == n) return *s.data;
  if (s.kind == rt::Source::Kind::sub_field && s.data) return rt::spread_whole(rt::SubField(grid, s.axes, *s.data), n);
  if (rt::is_sub_fold(s)) {  // a min or max of sub fields: folded as the solver folds it
    std::vector<rt::SubField> parts;
    for (const rt::Source& a : *s.args) parts.push_back(rt::SubField(grid, a.axes, *a.data));
    return rt::spread_whole(rt::SubField::fold(s.kind == rt::Source::Kind::min_of, parts), n);
  }
  throw std::logic_error(fmt::format("recurrence: its {} must be a constant or a field", what));
}

/// The largest of a reduction's figures over the ranks (one process: as is).
void reduce_max(const rt::SolverSettings& settings, std::span<double> figures) {
  if (settings.domain) settings.domain->comm->max(figures);
}

}  // namespace

rt::GroupResult solve_recurrence(const rt::Grid& grid, const std::function<rt::Stage()>& make,
                                 const std::function<rt::Source()>& target,
                                 std::vector<double>& own, std::size_t clock_steps,
                                 std::optional<double> horizon, const ConvergeSettings& converge,
                                 const rt::SolverSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = grid.size(), K = std::max<std::size_t>(clock_steps, 1);
  own.assign(n, kInf);
  rt::Stage tmpl = make();  // its target is p (min(p, +inf))
  const double period = tmpl.t1 - tmpl.t0, dc = period / static_cast<double>(K);
  const std::vector<double> q = values_of(tmpl.constraint, grid, "constraint");
  // rows start at min(q, max p): above the value, below "nothing asked"
  double top = -kInf;
  {
    const std::vector<double> p = values_of(tmpl.target, grid, "target");
    for (double v : p)
      if (std::isfinite(v)) top = std::max(top, v);
    double figure[1] = {top};
    reduce_max(settings, figure);
    top = std::isfinite(figure[0]) ? figure[0] : 0.0;
  }
  std::vector<std::vector<double>> rows(K + 1, std::vector<double>(n));
  for (auto& r : rows)
    for (std::size_t i = 0; i < n; ++i) r[i] = std::min(q[i], top);

  rt::SolverSettings block = settings;
  block.snapshot_sink = nullptr;
  std::size_t steps = 0, blocks = 0, rk_stages = 0;
  double solved = 0.0;  // solve time passed
  const std::size_t fixed_blocks = horizon ? static_cast<std::size_t>(std::llround((*horizon + period) / dc)) : 0;
  const double span = horizon ? *horizon + period : converge.max_time;
  // progress as a stage on [0, span] solved backward: t = span - the solve time passed
  if (settings.progress)
    block.progress = [&](std::size_t k, double t, std::size_t s) {
      if (k == 0) settings.progress(0, std::max(0.0, span - (solved + dc - t)), steps + s);
    };
  const std::size_t window_blocks =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(converge.window / dc - 1e-9)));
  std::vector<double> checkpoint;
  double zero_set_time = 0.0;
  rt::WindowChange last{};
  std::uint64_t memory = 0;
  rt::MemoryBreakdown breakdown{};
  bool done = false;
  while (!done) {
    // E: rows 1..K over one block, in one group
    std::vector<rt::Stage> group;
    group.reserve(K);
    for (std::size_t j = 1; j <= K; ++j) {
      rt::Stage st;
      st.name = fmt::format("{} (clock {:g})", tmpl.name, static_cast<double>(j) * dc);
      st.t0 = 0.0;
      st.t1 = dc;
      st.dynamics = tmpl.dynamics;
      st.constraint = tmpl.constraint;
      st.terminal = rt::Source::field(std::move(rows[j]));
      st.keep_edge_ghosts = false;
      group.push_back(std::move(st));
    }
    rt::GroupResult gr = rt::solve_group(grid, std::move(group), block);
    steps += gr.steps;
    rk_stages = gr.rk_stages;
    if (gr.memory_bytes > memory) {
      memory = gr.memory_bytes;
      breakdown = gr.memory;
    }
    ++blocks;
    solved = static_cast<double>(blocks) * dc;
    // the shift (row j from row j + 1), then the reset min(p, row_0) at every clock but 0
    rows[0] = std::move(gr.stages[0].value_t0);
    own = rows[0];
    const std::vector<double> reset = values_of(target(), grid, "target");
    for (std::size_t j = 1; j <= K; ++j) {
      std::vector<double>& r = rows[j];
      if (j < K)
        r = std::move(gr.stages[j].value_t0);
      else
        r.assign(n, -kInf);
      for (std::size_t i = 0; i < n; ++i) r[i] = std::min(q[i], std::max(r[i], reset[i]));
    }
    if (horizon) {  // G[0,H]: exactly H + T
      done = blocks >= fixed_blocks;
      continue;
    }
    if (blocks < K || blocks % window_blocks != 0) continue;  // the rows are from the far end until one period passed
    if (checkpoint.empty()) {
      checkpoint = rows[0];
      continue;
    }
    last = rt::window_change(rows[0].data(), checkpoint.data(), 0, n, converge.band);
    double figures[3] = {last.banded, last.sign_changes > 0 ? 1.0 : 0.0, last.largest};
    reduce_max(settings, figures);
    last.banded = figures[0];
    last.largest = figures[2];
    if (figures[1] != 0.0) zero_set_time = solved;
    done = figures[0] <= converge.tolerance;
    if (!done && solved + dc * static_cast<double>(window_blocks) > converge.max_time * (1 + 1e-12))
      throw rt::SolveError(
          0, fmt::format("stage 0: the recurrence's value at clock 0 has not converged within {:g} of solve time "
                         "(converge_max_time): over the last {:g} it still changed by {:.3g}{}, above the tolerance "
                         "{:g}{}",
                         solved, dc * static_cast<double>(window_blocks), figures[0],
                         std::isfinite(converge.band) ? fmt::format(" where |V| <= {:g}", converge.band) : "",
                         converge.tolerance,
                         zero_set_time < solved ? fmt::format("; its zero set has not moved since {:g}", zero_set_time)
                                                : "; its zero set still moves"));
    if (!done) checkpoint = rows[0];
  }

  rt::GroupResult res;
  res.steps = steps;
  res.rk_stages = rk_stages * K;  // every step updates K rows: node updates = nodes x steps x rk_stages
  res.memory_bytes = memory + static_cast<std::uint64_t>(K + 2) * n * sizeof(double);  // the rows beside a block's solve
  res.memory = breakdown;
  rt::StageResult out;
  out.steps = steps;
  if (!horizon) {  // how it converged (a finite window has no such figures)
    rt::StageResult::Convergence conv;
    conv.time = solved;
    conv.residual = last.banded;
    conv.largest_change = last.largest;
    conv.zero_set_time = zero_set_time;
    conv.residual_field.resize(n);
    for (std::size_t i = 0; i < n; ++i) conv.residual_field[i] = std::fabs(rows[0][i] - checkpoint[i]);
    out.convergence = std::move(conv);
  }
  // V(., c_j): the snapshots of the stage at its times (the clock), latest first
  for (std::size_t j = K; j >= 1; --j) {
    const double c = static_cast<double>(j) * dc;
    if (settings.snapshot_sink)
      settings.snapshot_sink(0, c, rows[j]);
    else
      out.outputs.push_back(rt::Snapshot{c, std::move(rows[j])});
  }
  out.value_t0 = rows[0];
  own = rows[0];
  res.stages.push_back(std::move(out));
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace hjc
