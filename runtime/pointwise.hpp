#pragma once
// Point-wise queries of a stage's dynamics, for controllers, simulation and
// tests (not inner loops): the affine coefficients f0, G, D at a node or at
// any point of the grid's box, H at one point, and the optimal control and
// worst disturbance for a given gradient of V.

#include "runtime/grid.hpp"
#include "runtime/problem.hpp"

#include <cstddef>
#include <span>
#include <vector>

namespace hjc::rt {

/// f0, G, D of the dynamics at one grid node and time (sources evaluated there;
/// time fields are evaluated over the whole grid, so this is for controllers
/// and tests, not inner loops). G row-major n x nu, D row-major n x nd.
struct AffineCoefficients {
  std::vector<double> f0, G, D;
};
AffineCoefficients coefficients_at(const Dynamics& dyn, const Grid& grid, std::size_t node, double t);

/// The same at any point x of the grid's box: field sources interpolated
/// multilinearly between the nodes (interpolate.hpp), time fields evaluated at
/// t over the grid and then interpolated. Throws OutsideGrid.
AffineCoefficients coefficients_at_point(const Dynamics& dyn, const Grid& grid, std::span<const double> x, double t);

/// H(x, t, p) = p . f0 + sigma_U(G^T p) - sigma_D(-D^T p) at one point.
double hamiltonian(const Dynamics& dyn, const AffineCoefficients& c, std::span<const double> p);

/// The control that maximizes p . G u over U (p = grad V at the point).
std::vector<double> optimal_control(const Dynamics& dyn, const AffineCoefficients& c,
                                    std::span<const double> grad);
/// The disturbance that minimizes p . D d over the disturbance set.
std::vector<double> worst_disturbance(const Dynamics& dyn, const AffineCoefficients& c,
                                      std::span<const double> grad);

/// optimal_control / worst_disturbance at a point x and time t, with the
/// coefficients of coefficients_at_point (grad = grad V(x, t), e.g. from
/// interpolate_gradient).
std::vector<double> optimal_control(const Dynamics& dyn, const Grid& grid, std::span<const double> grad,
                                    std::span<const double> x, double t);
std::vector<double> worst_disturbance(const Dynamics& dyn, const Grid& grid, std::span<const double> grad,
                                      std::span<const double> x, double t);

}  // namespace hjc::rt
