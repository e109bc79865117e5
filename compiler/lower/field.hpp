#pragma once
// field: an expression of (x, t) over every node of a grid, an operation at
// a time over blocks of nodes (never per node inside the stencil), reading
// solved stages' values. What the lowered sources (lower.hpp) are evaluated
// with when they are materialized.

#include "compiler/model/model.hpp"
#include "runtime/grid.hpp"
#include "runtime/problem.hpp"
#include "runtime/stage_solver.hpp"

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <vector>

namespace hjc {

/// The model's grid axes (as declared).
std::vector<rt::Axis> grid_axes(const System& system);

/// What a stage reads: results of earlier stages (index = plan stage id;
/// empty value_t0 = not solved yet).
struct StageValues {
  std::vector<rt::StageResult> results;
};

/// Evaluates `e` over every node of `grid` at time t into `out` (grid.size()
/// values). Fixed-time stage references read `values`; a lockstep reference
/// V_k(x, t) reads `lockstep(k, t)` (may be null: then it is an error).
void evaluate_field(const Expr& e, const rt::Grid& grid, double t, const StageValues& values, std::span<double> out,
                    const std::function<std::span<const double>(std::size_t, double)>* lockstep = nullptr);

/// Where `e` (of x and t, no stage values) is not a finite number at time t
/// over `grid`: the first such node (flat index), its value, and how many
/// there are. Evaluated pass by pass, with no array of the grid's size.
struct NonFinite {
  std::size_t node = 0;
  double value = 0;
  std::size_t count = 0;
};
std::optional<NonFinite> find_non_finite(const Expr& e, const rt::Grid& grid, double t);

}  // namespace hjc
