#include "runtime/block_coefficients.hpp"

#include <algorithm>
#include <functional>

namespace hjc::rt {
namespace {

// Every coefficient view of a Hamiltonian (H: const or not), in one order.
template <class H, class F>
void for_each_view(H& h, F&& f) {
  for (auto& t : h.drift) f(t.c);
  for (auto* factors : {&h.control, &h.disturbance})
    for (auto& fac : *factors)
      for (auto& column : fac.columns)
        for (auto& t : column) f(t.c);
}

template <class T>
const AxisValues<T>* axis_field_of(const T* data, std::span<const AxisValues<T>> axis_fields) {
  for (const AxisValues<T>& a : axis_fields)
    if (a.values == data) return &a;
  return nullptr;
}

}  // namespace

template <class T>
bool reads_axis_fields(const RowHamiltonianT<T>& h, std::span<const AxisValues<T>> axis_fields) {
  bool any = false;
  for_each_view(h, [&](const CoefViewT<T>& c) {
    any |= c.data != nullptr && axis_field_of(c.data, axis_fields) != nullptr;
  });
  return any;
}

template <class T>
BlockCoefficients<T>::BlockCoefficients(const RowHamiltonianT<T>& h, std::span<const AxisValues<T>> axis_fields,
                                        const Grid& grid, const BlockPlan& plan)
    : h_(h), m_(plan.m) {
  for_each_view(h_, [&](CoefViewT<T>& c) {
    if (c.data == nullptr) return;
    Bind b;
    b.view = &c;
    b.base = c.data;
    if (const AxisValues<T>* a = axis_field_of(c.data, axis_fields)) {
      b.axis = a->axis;
      b.stride = grid.stride(a->axis);
      b.extent = grid.extent(a->axis);
      b.spread.assign(plan.len, T(0));
      if (b.axis > m_)  // the same in every block: node j of a block is at index (j / stride) % extent
        for (std::size_t j = 0; j < plan.len; ++j) b.spread[j] = b.base[(j / b.stride) % b.extent];
    }
    binds_.push_back(std::move(b));
  });
  for (Bind& b : binds_)
    if (b.axis >= 0) b.view->data = b.spread.data();
}

template <class T>
const RowHamiltonianT<T>& BlockCoefficients<T>::at(std::size_t off) {
  for (Bind& b : binds_) {
    if (b.axis < 0) {
      b.view->data = b.base + off;
    } else if (b.axis <= m_) {
      const std::size_t i = (off / b.stride) % b.extent;
      if (i != b.spread_index) {
        std::fill(b.spread.begin(), b.spread.end(), b.base[i]);
        b.spread_index = i;
      }
    }
  }
  return h_;
}

template class BlockCoefficients<double>;
template class BlockCoefficients<float>;
template bool reads_axis_fields(const RowHamiltonianT<double>&, std::span<const AxisValues<double>>);
template bool reads_axis_fields(const RowHamiltonianT<float>&, std::span<const AxisValues<float>>);

}  // namespace hjc::rt
