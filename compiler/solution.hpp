#pragma once
// Solution: the value function of a compiled spec, in memory or loaded from
// a .h5 file (runtime/io_hdf5.hpp), and what a user asks of it: the value and
// its gradient at a point, the verdict, the optimal control.
//
// Points are given in the grid's axis order (the spec's `state { ... }`
// order); value() and gradient() interpolate multilinearly between nodes
// (runtime/interpolate.hpp: periodic axes wrap, a point outside the grid
// throws rt::OutsideGrid). Times: t = 0 is the answer V(., 0); any other t
// must be a stored snapshot time of the answer's stage chain (times()).

#include "runtime/grid.hpp"
#include "runtime/interpolate.hpp"
#include "runtime/io_hdf5.hpp"
#include "runtime/problem.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hjc {

/// What the solve cost (filled by solve(); zeros for a loaded file).
struct SolveStats {
  std::size_t stages = 0;
  std::size_t steps = 0;            // time steps, summed over lockstep groups
  std::uint64_t node_updates = 0;   // nodes x steps x RK stages x stages, summed
  double wall_seconds = 0;          // of the stage solves
  std::uint64_t peak_memory_bytes = 0;  // largest solver memory estimate of one group
};

class Solution {
 public:
  Solution() = default;
  explicit Solution(rt::ValueFile data) : data_(std::move(data)) {}

  /// Reads a file written by save() / `hjc compile`; throws rt::ValueFileError.
  /// `with_stages` = false reads V(., 0) only (values at other times are then absent).
  static Solution load(const std::string& path, bool with_stages = true);
  /// Writes the .h5 file atomically (see rt::write_value_file).
  void save(const std::string& path, const std::function<bool()>& stop_requested = {}) const;

  const std::vector<rt::Axis>& axes() const { return data_.axes; }
  /// The axis names, in point order.
  std::vector<std::string> axis_names() const;
  /// The times at which values are stored (0 included).
  std::vector<double> times() const;
  const std::string& spec_name() const { return data_.spec_name; }
  /// True when the value is a sound under-approximation, not exact.
  bool is_bound() const { return data_.any_bound; }

  /// V(x, t). Throws rt::OutsideGrid, std::invalid_argument (wrong number of
  /// coordinates, or no stored value at t).
  double value(const std::vector<double>& x, double t = 0.0) const;
  /// grad_x V(x, t), one component per axis.
  Eigen::VectorXd gradient(const std::vector<double>& x, double t = 0.0) const;
  /// V > 0: the controller can guarantee the spec from (x, t).
  bool satisfiable(const std::vector<double>& x, double t = 0.0) const { return value(x, t) > 0.0; }

  /// The control that maximizes grad V . G u over U at (x, t), with the
  /// coefficients at the nearest grid node. Needs the dynamics: a Solution
  /// from solve() has them, a loaded one rebuilds them from the spec text
  /// stored in the file; attach_dynamics() supplies others.
  Eigen::VectorXd control(const std::vector<double>& x, double t = 0.0) const;
  bool has_dynamics() const { return dynamics_ || make_dynamics_ || !data_.spec_text.empty(); }
  /// Gives the solution the lowered dynamics (for control()).
  void attach_dynamics(std::shared_ptr<const rt::Dynamics> dynamics);
  /// Lowers the dynamics on first use of control() (solve() sets this).
  void set_dynamics_factory(std::function<std::shared_ptr<const rt::Dynamics>()> make);

  /// A point from "name -> coordinate" (every axis exactly once); throws
  /// std::invalid_argument naming unknown or missing axes.
  std::vector<double> point(const std::map<std::string, double>& coords) const;

  const rt::ValueFile& data() const { return data_; }
  rt::ValueFile& data() { return data_; }
  SolveStats stats;

 private:
  const std::vector<double>& values_at(double t) const;

  rt::ValueFile data_;
  mutable std::shared_ptr<const rt::Dynamics> dynamics_;
  std::function<std::shared_ptr<const rt::Dynamics>()> make_dynamics_;
};

}  // namespace hjc
