#include "runtime/grid.hpp"

#include <fmt/core.h>

#include <cmath>
#include <stdexcept>

namespace hjc::rt {

double Axis::spacing() const {
  const double n = static_cast<double>(nodes);
  return periodic ? (hi - lo) / n : (hi - lo) / (n - 1.0);
}

std::vector<double> Axis::points() const {
  std::vector<double> x(nodes, lo);  // one node (no spacing): at lo
  if (nodes > 1 || periodic)
    for (std::size_t i = 0; i < nodes; ++i) x[i] = coord(i);
  return x;
}

IndexBox::IndexBox(std::span<const std::size_t> shape) : dims_(static_cast<int>(shape.size())) {
  if (shape.empty() || shape.size() > static_cast<std::size_t>(kMaxDims))
    throw std::invalid_argument(fmt::format("a grid has 1 to {} axes, not {}", kMaxDims, shape.size()));
  std::size_t s = 1;
  for (std::size_t k = shape.size(); k-- > 0;) {
    shape_[k] = shape[k];
    strides_[k] = s;
    s *= shape[k];
  }
  size_ = s;
}

std::size_t IndexBox::flat(const MultiIndex& idx) const {
  std::size_t f = 0;
  for (int k = 0; k < dims_; ++k) f += idx[static_cast<std::size_t>(k)] * strides_[static_cast<std::size_t>(k)];
  return f;
}

MultiIndex IndexBox::multi(std::size_t flat) const {
  MultiIndex idx{};
  for (int k = 0; k < dims_; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    idx[uk] = flat / strides_[uk];
    flat -= idx[uk] * strides_[uk];
  }
  return idx;
}

PhysicalBox::PhysicalBox(std::span<const double> lo, std::span<const double> spacing) {
  for (std::size_t k = 0; k < lo.size() && k < lo_.size(); ++k) {
    lo_[k] = lo[k];
    dx_[k] = spacing[k];
  }
}

Grid::Grid(std::vector<Axis> axes) : axes_(std::move(axes)) {
  if (axes_.empty() || axes_.size() > static_cast<std::size_t>(kMaxDims))
    throw std::invalid_argument(fmt::format("a grid has 1 to {} axes, not {}", kMaxDims, axes_.size()));
  std::vector<std::size_t> shape;
  std::vector<double> lo, dx;
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    const Axis& a = axes_[k];
    const std::size_t min_nodes = a.periodic ? 4 : 2;
    if (a.nodes < min_nodes)
      throw std::invalid_argument(fmt::format("axis {} ('{}') has {} nodes; it needs at least {}", k, a.name,
                                              a.nodes, min_nodes));
    if (!(std::isfinite(a.lo) && std::isfinite(a.hi) && a.hi > a.lo))
      throw std::invalid_argument(
          fmt::format("axis {} ('{}') needs finite bounds lo < hi, got [{}, {}]", k, a.name, a.lo, a.hi));
    shape.push_back(a.nodes);
    lo.push_back(a.lo);
    dx.push_back(a.spacing());
    boundary_[k] = a.periodic ? AxisBoundary::periodic : AxisBoundary::extrapolate;
  }
  index_ = IndexBox(shape);
  physical_ = PhysicalBox(lo, dx);
  for (std::size_t k = 0; k < axes_.size(); ++k) part_.extent[k] = shape[k];
}

Grid::Grid(std::vector<Axis> axes, const GridPart& part) : Grid(std::move(axes)) {
  std::vector<std::size_t> shape;
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    const std::size_t n = part.extent[k];
    const long long o = part.origin[k], whole = static_cast<long long>(axes_[k].nodes);
    const bool split = part.halo_lo[k] || part.halo_hi[k] || n != axes_[k].nodes;
    if (n < 2 || n > axes_[k].nodes + 2 * kGhostWidth || (!axes_[k].periodic && (o < 0 || o + static_cast<long long>(n) > whole)))
      throw std::invalid_argument(fmt::format("axis {} ('{}'): the part [{}, {}) is not within its {} nodes", k,
                                              axes_[k].name, o, o + static_cast<long long>(n), whole));
    if (split) boundary_[k] = AxisBoundary::extrapolate;  // the ends are halos or edges, never a wrap
    shape.push_back(n);
  }
  index_ = IndexBox(shape);
  part_ = part;
  is_part_ = true;
}

std::size_t Grid::whole_flat(std::size_t flat) const {
  if (!is_part_) return flat;
  const MultiIndex m = multi(flat);
  std::size_t f = 0;
  for (int k = 0; k < dims(); ++k) f = f * axes_[static_cast<std::size_t>(k)].nodes + global_index(k, m[static_cast<std::size_t>(k)]);
  return f;
}

std::vector<double> Grid::coords(int i) const {
  std::vector<double> c(extent(i));
  for (std::size_t j = 0; j < c.size(); ++j) c[j] = coord(i, j);
  return c;
}

void Grid::point(std::size_t flat, std::span<double> x) const {
  const MultiIndex idx = multi(flat);
  for (int k = 0; k < dims(); ++k) x[static_cast<std::size_t>(k)] = coord(k, idx[static_cast<std::size_t>(k)]);
}

}  // namespace hjc::rt
