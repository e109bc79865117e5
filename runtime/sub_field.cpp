// sub_field: a tube on some of the grid's axes, read at the grid's nodes (see sub_field.hpp).
#include "runtime/sub_field.hpp"

#include <algorithm>
#include <stdexcept>

namespace hjc::rt {

SubField::SubField(const Grid& grid, std::span<const int> axes, std::span<const double> values) : dims_(grid.dims()) {
  for (int k = 0; k < dims_; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    extent_[ku] = grid.extent(k);
    stride_[ku] = grid.stride(k);
  }
  Part& part = parts_[0];
  part.data = values.data();
  part.size = values.size();
  std::size_t count = 1;
  for (std::size_t j = axes.size(); j-- > 0;) {
    const int k = axes[j];
    if (k < 0 || k >= dims_ || (j + 1 < axes.size() && axes[j + 1] <= k))
      throw std::invalid_argument("SubField: the axes must be increasing and within the grid");
    part.sub_stride[static_cast<std::size_t>(k)] = count;
    count *= extent_[static_cast<std::size_t>(k)];
  }
  if (count != values.size())
    throw std::invalid_argument("SubField: the values are not one per node of the spanned axes");
}

SubField SubField::fold(bool is_min, std::span<const SubField> parts) {
  if (parts.empty() || parts.size() > kMaxParts)
    throw std::invalid_argument("SubField::fold: from 1 to kMaxParts parts");
  SubField f = parts[0];
  f.parts_.clear();
  f.is_min_ = is_min;
  for (const SubField& p : parts) {
    if (p.parts_.size() != 1 || p.dims_ != f.dims_ || p.extent_ != f.extent_)
      throw std::invalid_argument("SubField::fold: each part must be one field of some axes of the same grid");
    f.parts_.push_back(p.parts_[0]);
  }
  return f;
}

std::size_t SubField::size() const {
  std::size_t n = 0;
  for (const Part& p : parts_) n += p.size;
  return n;
}

void SubField::spread(std::size_t off, std::size_t len, double* out) const {
  spread_part<Fold::copy>(parts_[0], off, len, out);
  for (std::size_t p = 1; p < parts_.size(); ++p)
    if (is_min_) spread_part<Fold::min>(parts_[p], off, len, out);
    else spread_part<Fold::max>(parts_[p], off, len, out);
}

template <SubField::Fold F>
void SubField::spread_part(const Part& p, std::size_t off, std::size_t len, double* __restrict out) const {
  if (len == 0) return;
  const std::size_t last = static_cast<std::size_t>(dims_ - 1);
  std::array<std::size_t, kMaxDims> i{};
  std::size_t outer = 0;  // the sub index of the row's axes before the last
  for (std::size_t k = 0; k <= last; ++k) {
    i[k] = (off / stride_[k]) % extent_[k];
    if (k < last) outer += i[k] * p.sub_stride[k];
  }
  const double* __restrict data = p.data;
  std::size_t done = 0;
  while (done < len) {
    // one run along the last axis (stride 1): its values when it is spanned (sub stride 1), else one value
    const std::size_t s = outer + i[last] * p.sub_stride[last];
    const std::size_t m = std::min(extent_[last] - i[last], len - done);
    double* __restrict o = out + done;
    const double* __restrict a = data + s;
    if (p.sub_stride[last] != 0) {
      if constexpr (F == Fold::copy) std::copy_n(a, m, o);
      else if constexpr (F == Fold::min) for (std::size_t j = 0; j < m; ++j) o[j] = std::min(o[j], a[j]);
      else for (std::size_t j = 0; j < m; ++j) o[j] = std::max(o[j], a[j]);
    } else {
      const double v = *a;
      if constexpr (F == Fold::copy) std::fill_n(o, m, v);
      else if constexpr (F == Fold::min) for (std::size_t j = 0; j < m; ++j) o[j] = std::min(o[j], v);
      else for (std::size_t j = 0; j < m; ++j) o[j] = std::max(o[j], v);
    }
    done += m;
    i[last] += m;
    if (i[last] < extent_[last]) break;  // the range ended within the row
    i[last] = 0;
    for (std::size_t k = last; k-- > 0;) {  // the next row, carrying
      outer += p.sub_stride[k];
      if (++i[k] < extent_[k]) break;
      outer -= extent_[k] * p.sub_stride[k];
      i[k] = 0;
    }
  }
}

std::vector<double> sub_values(const Grid& grid, std::span<const int> axes, std::span<const double> whole) {
  std::size_t count = 1;
  for (int k : axes) count *= grid.extent(k);
  std::vector<double> out(count);
  // node j of the sub grid: its indices along the spanned axes, 0 along the others
  for (std::size_t j = 0; j < count; ++j) {
    std::size_t rest = j, flat = 0;
    for (std::size_t m = axes.size(); m-- > 0;) {
      const std::size_t n = grid.extent(axes[m]);
      flat += (rest % n) * grid.stride(axes[m]);
      rest /= n;
    }
    out[j] = whole[flat];
  }
  return out;
}

std::vector<double> spread_whole(const SubField& f, std::size_t nodes) {
  std::vector<double> out(nodes);
  f.spread(0, nodes, out.data());
  return out;
}

}  // namespace hjc::rt
