#pragma once
// Control and disturbance sets: products of boxes and balls, and what the
// Hamiltonian needs from them (support functions, their maximizers, and the
// largest |g . s| over the set for the dissipation coefficients).
//
// A set over an m-vector (u or d) is a product of factors; each factor covers
// the contiguous components [offset, offset + dim) and is either a box
// [lo, hi] or a closed Euclidean ball (center, radius). Factors must tile
// [0, m) without overlap (validate() checks).

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace hjc::rt {

/// One factor of a product set.
struct SetFactor {
  enum class Kind { box, ball };
  Kind kind = Kind::box;
  std::size_t offset = 0;      ///< first component of the input vector it covers
  std::vector<double> lo;      ///< box: lower corner (dim values)
  std::vector<double> hi;      ///< box: upper corner (dim values), lo <= hi
  std::vector<double> center;  ///< ball: center (dim values)
  double radius = 0.0;         ///< ball: radius >= 0

  std::size_t dim() const { return kind == Kind::box ? lo.size() : center.size(); }

  static SetFactor box(std::size_t offset, std::vector<double> lo, std::vector<double> hi);
  static SetFactor ball(std::size_t offset, std::vector<double> center, double radius);
};

/// A product of factors over an m-vector; the empty product is the set {()}
/// of a system without controls (or without disturbances).
struct InputSet {
  std::vector<SetFactor> factors;

  /// Total number of components (sum of factor dims).
  std::size_t dim() const;
  /// Empty string when the factors tile [0, dim()) and are well formed
  /// (lo <= hi, radius >= 0, finite); otherwise what is wrong.
  std::string validate() const;
};

/// Support function sigma_S(c) = max_{s in S} c . s  (c has dim() entries).
/// box: sum_i max(c_i lo_i, c_i hi_i); ball: c . m + rho |c|_2; products: sum.
double support(const InputSet& set, std::span<const double> c);

/// A maximizer of c . s over S (ties: the box's center; the ball's center
/// when c vanishes on the factor).
std::vector<double> argmax(const InputSet& set, std::span<const double> c);

/// A minimizer of c . s over S (= argmax of -c).
std::vector<double> argmin(const InputSet& set, std::span<const double> c);

/// max_{s in S} |g . s| (g has dim() entries): the bound on one component of
/// G s that enters the Lax-Friedrichs dissipation coefficient.
double max_abs_dot(const InputSet& set, std::span<const double> g);

}  // namespace hjc::rt
