#include "runtime/input_set.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace hjc::rt {

SetFactor SetFactor::box(std::size_t offset, std::vector<double> lo, std::vector<double> hi) {
  SetFactor f;
  f.kind = Kind::box;
  f.offset = offset;
  f.lo = std::move(lo);
  f.hi = std::move(hi);
  return f;
}

SetFactor SetFactor::ball(std::size_t offset, std::vector<double> center, double radius) {
  SetFactor f;
  f.kind = Kind::ball;
  f.offset = offset;
  f.center = std::move(center);
  f.radius = radius;
  return f;
}

std::size_t InputSet::dim() const {
  std::size_t m = 0;
  for (const auto& f : factors) m += f.dim();
  return m;
}

std::string InputSet::validate() const {
  std::size_t next = 0;
  for (std::size_t k = 0; k < factors.size(); ++k) {
    const SetFactor& f = factors[k];
    if (f.offset != next)
      return fmt::format("factor {} starts at component {}, expected {} (factors must tile the vector in order)", k,
                         f.offset, next);
    if (f.dim() == 0) return fmt::format("factor {} is empty", k);
    if (f.kind == SetFactor::Kind::box) {
      if (f.hi.size() != f.lo.size()) return fmt::format("factor {}: box corners differ in size", k);
      for (std::size_t i = 0; i < f.lo.size(); ++i)
        if (!(std::isfinite(f.lo[i]) && std::isfinite(f.hi[i]) && f.lo[i] <= f.hi[i]))
          return fmt::format("factor {}: box needs finite lo <= hi, component {} is [{}, {}]", k, i, f.lo[i],
                             f.hi[i]);
    } else {
      for (double c : f.center)
        if (!std::isfinite(c)) return fmt::format("factor {}: ball center is not finite", k);
      if (!(std::isfinite(f.radius) && f.radius >= 0.0))
        return fmt::format("factor {}: ball radius must be finite and >= 0, got {}", k, f.radius);
    }
    next += f.dim();
  }
  return {};
}

double support(const InputSet& set, std::span<const double> c) {
  double s = 0.0;
  for (const auto& f : set.factors) {
    const std::size_t o = f.offset;
    if (f.kind == SetFactor::Kind::box) {
      for (std::size_t i = 0; i < f.lo.size(); ++i) s += std::max(c[o + i] * f.lo[i], c[o + i] * f.hi[i]);
    } else {
      double dot = 0.0, nn = 0.0;
      for (std::size_t i = 0; i < f.center.size(); ++i) {
        dot += c[o + i] * f.center[i];
        nn += c[o + i] * c[o + i];
      }
      s += dot + f.radius * std::sqrt(nn);
    }
  }
  return s;
}

std::vector<double> argmax(const InputSet& set, std::span<const double> c) {
  std::vector<double> s(set.dim(), 0.0);
  for (const auto& f : set.factors) {
    const std::size_t o = f.offset;
    if (f.kind == SetFactor::Kind::box) {
      for (std::size_t i = 0; i < f.lo.size(); ++i) {
        const double ci = c[o + i];
        s[o + i] = ci > 0.0 ? f.hi[i] : ci < 0.0 ? f.lo[i] : 0.5 * (f.lo[i] + f.hi[i]);
      }
    } else {
      double nn = 0.0;
      for (std::size_t i = 0; i < f.center.size(); ++i) nn += c[o + i] * c[o + i];
      const double n = std::sqrt(nn);
      for (std::size_t i = 0; i < f.center.size(); ++i)
        s[o + i] = f.center[i] + (n > 0.0 ? f.radius * c[o + i] / n : 0.0);
    }
  }
  return s;
}

std::vector<double> argmin(const InputSet& set, std::span<const double> c) {
  std::vector<double> neg(c.begin(), c.end());
  for (double& v : neg) v = -v;
  return argmax(set, neg);
}

double max_abs_dot(const InputSet& set, std::span<const double> g) {
  std::vector<double> neg(g.begin(), g.end());
  for (double& v : neg) v = -v;
  return std::max(support(set, g), support(set, neg));
}

}  // namespace hjc::rt
