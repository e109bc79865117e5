#include "runtime/communicator.hpp"

#include <vector>

namespace hjc::rt {

std::size_t Subdomain::owned_global_index(std::size_t i) const {
  const MultiIndex m = part.multi(i);
  MultiIndex g{};
  for (int k = 0; k < part.dims(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (m[ku] < layout.halo_lo[ku] || m[ku] >= layout.halo_lo[ku] + layout.count[ku]) return static_cast<std::size_t>(-1);
    g[ku] = layout.begin[ku] + (m[ku] - layout.halo_lo[ku]);
  }
  return whole.flat(g);
}

std::shared_ptr<const Subdomain> make_subdomain(std::shared_ptr<const Communicator> comm, const Grid& whole,
                                                std::span<const int> ranks_per_axis) {
  auto sd = std::make_shared<Subdomain>();
  std::vector<int> r(ranks_per_axis.begin(), ranks_per_axis.end());
  if (r.empty()) {
    const auto chosen = choose_ranks_per_axis(whole, comm->size());
    r.assign(chosen.begin(), chosen.begin() + whole.dims());
  }
  check_ranks_per_axis(whole, r, comm->size());
  sd->layout = decompose(whole, r, comm->rank());
  sd->whole = whole;
  sd->part = Grid(whole.axes(), sd->layout.part());
  sd->halos = comm->halos(sd->part, sd->layout);
  sd->comm = std::move(comm);
  return sd;
}

}  // namespace hjc::rt
