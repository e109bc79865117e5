// memory_budget: estimate_solve_bytes and the shortfall message (see memory_budget.hpp).
#include "compiler/lower/memory_budget.hpp"

#include "compiler/settings.hpp"
#include "compiler/lower/lower.hpp"
#include "runtime/memory.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hjc {

namespace {

/// The coefficient fields of the unit with the most, in arrays of doubles
/// (one of a single axis is that axis's values: none)
/// (a float solver's float copy adds half an array each); 0 when the plan
/// cannot be lowered (the solve then says why).
long double coefficient_arrays(const Model& model, const Plan& plan, const ResolvedSettings& settings) {
  try {
    const LoweredPlan lowered = lower(model, plan, {settings.axes, settings.output_times, settings.output_every});
    const long double each = settings.solver.precision == rt::Precision::float32 ? 1.5L : 1.0L;
    long double most = 0;
    for (const auto& unit : lowered.units) {
      long double arrays = 0;
      for (const auto& d : unit.dynamics)
        for (const auto* v : {&d.f0, &d.G, &d.D})
          for (const auto& c : *v)
            arrays += c.kind == LoweredSource::Kind::constant || coefficient_axis(c, settings.axes.size()) ? 0 : each;
      most = std::max(most, arrays);
    }
    return most;
  } catch (const std::exception&) {
    return 0;
  }
}

/// The tubes (targets and constraints) of the unit with the most, in arrays
/// of doubles, as the solver keeps them (runtime/memory.cpp): a constant or
/// (in double) a stage value none; one of fewer than all axes its values on those axes
/// (a fraction of an array, tube_axes); a min or max of such the sum of its
/// operands' (tube_fold); any other one array. 2 per stage of the largest
/// group when the plan cannot be lowered.
long double tube_arrays(const Model& model, const Plan& plan, const ResolvedSettings& settings, std::size_t group) {
  try {
    const LoweredPlan lowered = lower(model, plan, {settings.axes, settings.output_times, settings.output_every});
    long double nodes = 1;
    for (const auto& a : settings.axes) nodes *= static_cast<long double>(a.nodes);
    auto share = [&](const std::vector<std::size_t>& axes) {
      long double values = 1;
      for (std::size_t k : axes) values *= static_cast<long double>(settings.axes[k].nodes);
      return values / nodes;
    };
    auto arrays = [&](const LoweredSource& t) -> long double {
      if (const auto axes = tube_axes(t, settings.axes.size())) return share(*axes);
      if (const auto fold = tube_fold(t, settings.axes.size())) {
        long double sum = 0;
        for (const auto& axes : fold->axes) sum += share(axes);
        return sum;
      }
      // a constant, or another stage's V read in lockstep (in double: in
      // single precision it is widened into an array): no array of its own
      if (t.kind == LoweredSource::Kind::constant) return 0;
      if (t.kind == LoweredSource::Kind::stage_value && settings.solver.precision != rt::Precision::float32) return 0;
      return 1;
    };
    long double most = 0;
    for (const auto& unit : lowered.units) {
      long double sum = 0;
      for (const auto& st : unit.stages)  // a recurrence: a group of its clock's rows, each with its own r and q
        sum += st.recur ? 2.0L * static_cast<long double>(std::max<std::size_t>(st.clock_steps, 1))
                        : arrays(st.target) + arrays(st.constraint);
      most = std::max(most, sum);
    }
    return most;
  } catch (const std::exception&) {
    return 2.0L * static_cast<long double>(group);
  }
}

}  // namespace

std::uint64_t estimate_solve_bytes(const Plan& plan, const ResolvedSettings& settings, std::size_t part_nodes,
                                   bool streamed, const Model* model) {
  // In long double: a 6-D grid of large axes must not overflow before we refuse it.
  long double nodes = 1;
  for (const auto& a : settings.axes) nodes *= static_cast<long double>(a.nodes);
  if (part_nodes) nodes = static_cast<long double>(part_nodes);
  const long double bytes_per_array = nodes * sizeof(double);
  // Kept for the file: V(., 0) and, per stage, V(., t0) plus the output times in its slice.
  long double kept = 1;
  // (counted, not listed: a tiny `every` step must be refused here, not allocated)
  // a recurrence (docs/recurrence.md): the clock's K + 1 rows throughout, and each block solves K of them in one group
  std::size_t group = 1;
  for (const auto& st : plan.stages) {
    kept += 1;
    if (st.recur) {
      kept += static_cast<long double>(st.clock_steps) + 2;  // the rows, the reset, the checkpoint
      group = std::max(group, std::max<std::size_t>(st.clock_steps, 1));
      continue;  // its snapshots are the rows
    }
    if (streamed) continue;  // the snapshots go to the file as they are computed
    if (!st.solve_once)
      for (double t : settings.output_times)
        if (t >= st.t0 && t <= st.t1 && t != st.t0) kept += 1;
    if (const auto dt = settings.output_every; dt && *dt > 0) {
      // the multiples of dt in the slice and t1: listed when few, else counted
      const long double many = std::floor(static_cast<long double>(st.t1) / *dt) -
                               std::ceil(static_cast<long double>(st.t0) / *dt) + 2;
      kept += many > 1e6L ? many
                          : static_cast<long double>(snapshot_times(st.t0, st.t1, st.solve_once, {}, *dt).size() - 1);
    }
  }
  // Working set of the largest group: per stage value + RK stages + derivative
  // scratch, and its tubes (r, q); at least one stage.
  for (const auto& g : plan.groups) group = std::max(group, g.stages.size());
  // V, its RK buffers and the scratch are in the solver's precision (half
  // the bytes in single); the tubes and the kept arrays stay double.
  const long double value_ratio = settings.solver.precision == rt::Precision::float32 ? 0.5L : 1.0L;
  const long double tubes = model ? tube_arrays(*model, plan, settings, group) : 2.0L * static_cast<long double>(group);
  const long double working = static_cast<long double>(group) * (2 + settings.solver.rk_order) * value_ratio + tubes;
  const long double coefficients = model ? coefficient_arrays(*model, plan, settings) : 0.0L;
  const long double total = bytes_per_array * (kept + working + coefficients);
  if (total > static_cast<long double>(std::numeric_limits<std::uint64_t>::max()))
    return std::numeric_limits<std::uint64_t>::max();
  return static_cast<std::uint64_t>(total);
}

std::uint64_t memory_limit(std::uint64_t max_memory_bytes) { return rt::memory_limit(max_memory_bytes); }

std::optional<std::string> memory_shortfall(const Plan& plan, const ResolvedSettings& settings,
                                            std::size_t part_nodes, bool streamed, const Model* model) {
  const std::uint64_t need = estimate_solve_bytes(plan, settings, part_nodes, streamed, model);
  const std::uint64_t limit = memory_limit(settings.solver.max_memory_bytes);
  if (!limit || need <= limit) return std::nullopt;
  std::vector<std::string> dims;
  for (const auto& a : settings.axes) dims.push_back(fmt::to_string(a.nodes));
  const std::size_t n = plan.stages.size();
  std::string memory;
  for (const auto& mi : plan.memories) {
    std::size_t group = 1;
    for (const auto& g : plan.groups) group = std::max(group, g.stages.size());
    memory += fmt::format("; a memory of {} tasks: 2^{} = {} value functions, up to {} of them in one lockstep group",
                          mi.tasks.size(), mi.tasks.size(), 1u << mi.tasks.size(), group);
  }
  for (const auto& st : plan.stages)
    if (st.recur)
      memory += fmt::format("; a recurrence on {} clock nodes: V(x, c) is {} arrays of the grid, {} of them solved "
                            "together (--clock-samples)",
                            st.clock_steps + 1, st.clock_steps + 1, st.clock_steps);
  return fmt::format("spec '{}' needs about {}{} on a {} grid ({} stage{}{}), more than {} ({})", plan.spec,
                     rt::format_bytes(need), part_nodes ? " per rank" : "", fmt::join(dims, " x "), n,
                     n == 1 ? "" : "s", memory,
                     settings.solver.max_memory_bytes ? "the memory limit" : "this machine's memory",
                     rt::format_bytes(limit));
}

std::optional<Diagnostic> memory_warning(const Model& model, const Plan& plan) {
  // as `hjc compile` solves it: the snapshots streamed to the file
  auto why = memory_shortfall(plan, resolve_settings(model, plan.spec, SolveOptions{.threads = 1}), 0, true, &model);
  if (!why) return std::nullopt;
  Diagnostic d;
  d.severity = Severity::warning;
  d.file = model.source ? model.source->name() : std::string("<spec>");
  d.span = model.system.states.empty() ? model.system.span : model.system.states.front().span;
  d.message = *why + "; compiling it will be refused (a coarser grid: fewer nodes, or --nodes)";
  return d;
}

}  // namespace hjc
