#pragma once
// A stage's sources (problem.hpp) as the solver holds them: checked once
// (NaN, sizes, kinds a coefficient may not be) and, for time fields,
// evaluated and checked at every time the solver asks for; and the checks of
// a lockstep group's stages before anything is allocated.

#include "runtime/grid.hpp"
#include "runtime/problem.hpp"
#include "runtime/solve_error.hpp"
#include "runtime/sub_field.hpp"

#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace hjc::rt {

/// A source compiled for the solver: where its values are right now.
struct Compiled {
  Source::Kind kind = Source::Kind::constant;
  double value = 0.0;
  const double* data = nullptr;  // field, or the buffer of a time field; axis field: extent(axis) values
  // sub field: its layout over the grid (data: its values); on the heap, so
  // that the views of it (TubeView::sub) survive a move of the Compiled
  std::shared_ptr<const SubField> sub;
  int axis = -1;                 // axis field: its axis
  std::vector<double> buffer;    // time field
  FieldCallback callback;
  std::size_t stage = 0;
  double evaluated_at = std::numeric_limits<double>::quiet_NaN();
  std::string name;
  bool coefficient = false;  // coefficients must be finite; tubes may be +-inf
  std::vector<Compiled> args;  // min_of / max_of
  std::vector<std::size_t> reads;  // stage_field
  StageFieldCallback stage_callback;

  bool constant() const { return kind == Source::Kind::constant; }
};

/// "(x=1.5, y=-2)": a node's coordinates, for messages.
std::string where(const Grid& grid, std::size_t node);

/// Checks src (NaN anywhere; +-inf too for a coefficient; sizes; kinds a
/// coefficient may not be) and compiles it. Throws SolveError naming `name`.
Compiled compile_source(const Source& src, const Grid& grid, std::size_t stage, std::string name, bool coefficient);

/// A time field's values at t (once per t), checked like compile_source.
void evaluate_source(Compiled& c, const Grid& grid, double t, std::size_t stage);

/// The latest stage of the group a source reads, if any.
std::optional<std::size_t> latest_stage_read(const Source& s);

/// The settings and every stage of a lockstep group: one time slice, dynamics
/// matching the grid, sets of the right dimension, output times inside the
/// slice, tubes that read only earlier stages. Throws SolveError.
void validate_group(const Grid& grid, std::span<const Stage> group, const SolverSettings& settings);

}  // namespace hjc::rt
