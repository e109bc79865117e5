#include "runtime/decomposition.hpp"

#include <fmt/format.h>

#include <limits>
#include <stdexcept>

namespace hjc::rt {

int Decomposition::rank_count() const {
  int p = 1;
  for (int k = 0; k < dims; ++k) p *= ranks[static_cast<std::size_t>(k)];
  return p;
}

std::size_t Decomposition::owned_nodes() const {
  std::size_t n = 1;
  for (int k = 0; k < dims; ++k) n *= count[static_cast<std::size_t>(k)];
  return n;
}

GridPart Decomposition::part() const {
  GridPart p;
  for (int k = 0; k < dims; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    p.origin[ku] = static_cast<long long>(begin[ku]) - static_cast<long long>(halo_lo[ku]);
    p.extent[ku] = count[ku] + halo_lo[ku] + halo_hi[ku];
    p.halo_lo[ku] = halo_lo[ku] > 0;
    p.halo_hi[ku] = halo_hi[ku] > 0;
  }
  return p;
}

std::string Decomposition::shape() const {
  std::string s;
  for (int k = 0; k < dims; ++k) s += (k ? " x " : "") + std::to_string(ranks[static_cast<std::size_t>(k)]);
  return s;
}

std::size_t max_ranks_on_axis(std::size_t nodes) { return std::max<std::size_t>(1, nodes / kGhostWidth); }

void axis_run(std::size_t n, int parts, int p, std::size_t& begin, std::size_t& count) {
  const auto np = static_cast<std::size_t>(parts), ip = static_cast<std::size_t>(p);
  const std::size_t base = n / np, extra = n % np;
  count = base + (ip < extra ? 1 : 0);
  begin = ip * base + std::min(ip, extra);
}

namespace {

/// Halo nodes per rank (the larger of the two faces' layers summed over the
/// split axes) for this array: what each step sends.
double halo_cost(const Grid& whole, const std::array<int, kMaxDims>& r) {
  double cost = 0;
  for (int k = 0; k < whole.dims(); ++k) {
    if (r[static_cast<std::size_t>(k)] == 1) continue;
    double face = 2.0 * static_cast<double>(kGhostWidth);
    for (int j = 0; j < whole.dims(); ++j)
      if (j != k)
        face *= static_cast<double>(whole.extent(j)) / static_cast<double>(r[static_cast<std::size_t>(j)]);
    cost += face;
  }
  return cost;
}

void search(const Grid& whole, int axis, int left, std::array<int, kMaxDims>& cur, std::array<int, kMaxDims>& best,
            double& best_cost) {
  const int d = whole.dims();
  if (axis == d - 1) {
    if (static_cast<std::size_t>(left) > max_ranks_on_axis(whole.extent(axis))) return;
    cur[static_cast<std::size_t>(axis)] = left;
    const double c = halo_cost(whole, cur);
    if (c < best_cost * (1 - 1e-12)) {  // strictly better: ties keep the earlier (outer-axis) split
      best_cost = c;
      best = cur;
    }
    return;
  }
  // larger counts on outer axes first, so that a tie keeps slabs along axis 0
  for (int f = left; f >= 1; --f) {
    if (left % f != 0 || static_cast<std::size_t>(f) > max_ranks_on_axis(whole.extent(axis))) continue;
    cur[static_cast<std::size_t>(axis)] = f;
    search(whole, axis + 1, left / f, cur, best, best_cost);
  }
}

}  // namespace

std::array<int, kMaxDims> choose_ranks_per_axis(const Grid& whole, int ranks) {
  if (ranks < 1) throw std::invalid_argument(fmt::format("{} ranks: need at least one", ranks));
  std::array<int, kMaxDims> cur{}, best{};
  cur.fill(1);
  best.fill(0);
  double cost = std::numeric_limits<double>::infinity();
  search(whole, 0, ranks, cur, best, cost);
  if (best[0] == 0)
    throw std::invalid_argument(fmt::format(
        "{} ranks cannot split this grid: every rank needs at least {} nodes along each axis it splits", ranks,
        kGhostWidth));
  for (int k = whole.dims(); k < kMaxDims; ++k) best[static_cast<std::size_t>(k)] = 1;
  return best;
}

void check_ranks_per_axis(const Grid& whole, std::span<const int> r, int ranks) {
  if (r.size() != static_cast<std::size_t>(whole.dims()))
    throw std::invalid_argument(
        fmt::format("--ranks-per-axis: {} counts for a {}-D grid (one per axis)", r.size(), whole.dims()));
  long long product = 1;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (r[k] < 1) throw std::invalid_argument(fmt::format("--ranks-per-axis: {} ranks on axis {} ('{}')", r[k], k, whole.axis(static_cast<int>(k)).name));
    if (static_cast<std::size_t>(r[k]) > max_ranks_on_axis(whole.extent(static_cast<int>(k))))
      throw std::invalid_argument(fmt::format(
          "--ranks-per-axis: axis {} ('{}') has {} nodes, too few for {} ranks (at most {}: each needs {} nodes)", k,
          whole.axis(static_cast<int>(k)).name, whole.extent(static_cast<int>(k)), r[k],
          max_ranks_on_axis(whole.extent(static_cast<int>(k))), kGhostWidth));
    product *= r[k];
  }
  if (product != ranks)
    throw std::invalid_argument(fmt::format("--ranks-per-axis: the counts multiply to {}, but {} {} (mpirun -n {} runs as many)",
                                            product, ranks, ranks == 1 ? "rank runs" : "ranks run", product));
}

Decomposition decompose(const Grid& whole, std::span<const int> ranks_per_axis, int rank) {
  check_ranks_per_axis(whole, ranks_per_axis, [&] {
    int p = 1;
    for (int r : ranks_per_axis) p *= r;
    return p;
  }());
  Decomposition d;
  d.dims = whole.dims();
  int rest = rank;
  for (int k = d.dims; k-- > 0;) {  // row-major: the last axis fastest (MPI_Cart_create)
    const auto ku = static_cast<std::size_t>(k);
    d.ranks[ku] = ranks_per_axis[ku];
    d.coords[ku] = rest % d.ranks[ku];
    rest /= d.ranks[ku];
  }
  for (int k = 0; k < d.dims; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const std::size_t n = whole.extent(k);
    d.periodic[ku] = whole.boundary(k) == AxisBoundary::periodic;
    axis_run(n, d.ranks[ku], d.coords[ku], d.begin[ku], d.count[ku]);
    if (d.ranks[ku] == 1) continue;
    const bool wrap = d.periodic[ku];
    d.halo_lo[ku] = (wrap || d.begin[ku] > 0) ? kGhostWidth : 0;
    d.halo_hi[ku] = (wrap || d.begin[ku] + d.count[ku] < n) ? kGhostWidth : 0;
  }
  for (int k = d.dims; k < kMaxDims; ++k) d.ranks[static_cast<std::size_t>(k)] = 1;
  return d;
}

std::vector<double> owned_values(const Decomposition& d, const Grid& part, std::span<const double> values) {
  if (values.size() != part.size())
    throw std::invalid_argument(fmt::format("owned_values: {} values for a part of {} nodes", values.size(), part.size()));
  std::vector<double> out;
  out.reserve(d.owned_nodes());
  const int dims = part.dims();
  const std::size_t run = d.count[static_cast<std::size_t>(dims - 1)];
  // every owned row along the last axis, in row-major order
  std::size_t rows = 1;
  for (int k = 0; k + 1 < dims; ++k) rows *= d.count[static_cast<std::size_t>(k)];
  MultiIndex idx{};
  for (std::size_t r = 0; r < rows; ++r) {
    std::size_t rest = r;
    for (int k = dims - 1; k-- > 0;) {
      const auto ku = static_cast<std::size_t>(k);
      idx[ku] = d.halo_lo[ku] + rest % d.count[ku];
      rest /= d.count[ku];
    }
    idx[static_cast<std::size_t>(dims - 1)] = d.halo_lo[static_cast<std::size_t>(dims - 1)];
    const std::size_t at = part.flat(idx);
    out.insert(out.end(), values.begin() + static_cast<std::ptrdiff_t>(at),
               values.begin() + static_cast<std::ptrdiff_t>(at + run));
  }
  return out;
}

}  // namespace hjc::rt
