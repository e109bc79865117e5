#include "runtime/pointwise.hpp"

#include "runtime/input_set.hpp"
#include "runtime/interpolate.hpp"

#include <stdexcept>

namespace hjc::rt {
namespace {

// A coefficient source's value, `read` taking it from a field's values (at a
// node, or interpolated at a point); a time field is evaluated over the grid
// at t first.
template <class Read, class ReadAxis>
double coefficient_value(const Source& s, const Grid& grid, double t, Read read, ReadAxis read_axis) {
  switch (s.kind) {
    case Source::Kind::constant: return s.value;
    case Source::Kind::field: return read(*s.data);
    case Source::Kind::axis_field: return read_axis(s.axis, *s.data);
    case Source::Kind::time_field: {
      std::vector<double> buf(grid.size());
      s.callback(t, buf);
      return read(buf);
    }
    case Source::Kind::stage_value:
    case Source::Kind::sub_field:
    case Source::Kind::min_of:
    case Source::Kind::max_of:
    case Source::Kind::stage_field: break;
  }
  throw std::invalid_argument("a stage value, a field of some axes or a min/max is not a coefficient");
}

template <class Read, class ReadAxis>
AffineCoefficients coefficients(const Dynamics& dyn, const Grid& grid, double t, Read read, ReadAxis read_axis) {
  AffineCoefficients c;
  for (const auto& s : dyn.f0) c.f0.push_back(coefficient_value(s, grid, t, read, read_axis));
  for (const auto& s : dyn.G) c.G.push_back(coefficient_value(s, grid, t, read, read_axis));
  for (const auto& s : dyn.D) c.D.push_back(coefficient_value(s, grid, t, read, read_axis));
  return c;
}

}  // namespace

AffineCoefficients coefficients_at(const Dynamics& dyn, const Grid& grid, std::size_t node, double t) {
  const MultiIndex at = grid.multi(node);
  return coefficients(
      dyn, grid, t, [&](const std::vector<double>& f) { return f[node]; },
      [&](int axis, const std::vector<double>& f) { return f[at[static_cast<std::size_t>(axis)]]; });
}

AffineCoefficients coefficients_at_point(const Dynamics& dyn, const Grid& grid, std::span<const double> x, double t) {
  // an axis field is interpolated along its axis: the multilinear
  // interpolant of a field constant along the other axes
  return coefficients(
      dyn, grid, t, [&](const std::vector<double>& f) { return interpolate(grid.axes(), f, x); },
      [&](int axis, const std::vector<double>& f) {
        const auto k = static_cast<std::size_t>(axis);
        return interpolate(std::span<const Axis>(&grid.axes()[k], 1), f, x.subspan(k, 1));
      });
}

namespace {
std::vector<double> transpose_times(const std::vector<double>& M, std::size_t n, std::size_t m,
                                    std::span<const double> p) {
  std::vector<double> c(m, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < m; ++j) c[j] += M[i * m + j] * p[i];
  return c;
}
}  // namespace

double hamiltonian(const Dynamics& dyn, const AffineCoefficients& c, std::span<const double> p) {
  double h = 0.0;
  for (std::size_t i = 0; i < dyn.n; ++i) h += p[i] * c.f0[i];
  h += support(dyn.U, transpose_times(c.G, dyn.n, dyn.nu, p));
  std::vector<double> dp = transpose_times(c.D, dyn.n, dyn.nd, p);
  for (double& x : dp) x = -x;
  h -= support(dyn.Dset, dp);
  return h;
}

std::vector<double> optimal_control(const Dynamics& dyn, const AffineCoefficients& c, std::span<const double> grad) {
  return argmax(dyn.U, transpose_times(c.G, dyn.n, dyn.nu, grad));
}

std::vector<double> worst_disturbance(const Dynamics& dyn, const AffineCoefficients& c,
                                      std::span<const double> grad) {
  return argmin(dyn.Dset, transpose_times(c.D, dyn.n, dyn.nd, grad));
}

std::vector<double> optimal_control(const Dynamics& dyn, const Grid& grid, std::span<const double> grad,
                                    std::span<const double> x, double t) {
  return optimal_control(dyn, coefficients_at_point(dyn, grid, x, t), grad);
}

std::vector<double> worst_disturbance(const Dynamics& dyn, const Grid& grid, std::span<const double> grad,
                                      std::span<const double> x, double t) {
  return worst_disturbance(dyn, coefficients_at_point(dyn, grid, x, t), grad);
}

}  // namespace hjc::rt
