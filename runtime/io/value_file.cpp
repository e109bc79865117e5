// The ValueFile data type's own members (no HDF5): snapshot times, the
// answer's values at a time, the axis-order note.
#include "runtime/io/value_file.hpp"

#include <algorithm>
#include <cmath>

namespace hjc::rt {

const char* const value_file_axis_order =
    "row-major (C order): axis 0 slowest, the last axis unit-stride; h5py gives V[i_0, ..., i_{d-1}] with i_k "
    "indexing /grid/points/<names[k]>. MATLAB h5read reverses the dimensions: use permute(V, ndims(V):-1:1).";

std::size_t ValuePiece::nodes() const {
  std::size_t n = 1;
  for (std::size_t c : count) n *= c;
  return n;
}

std::vector<double> ValueFile::times() const {
  std::vector<double> ts;
  for (const auto& st : stages)
    for (const auto& sn : st.snapshots) ts.push_back(sn.time);
  std::sort(ts.begin(), ts.end());
  ts.erase(std::unique(ts.begin(), ts.end(), [](double a, double b) { return std::abs(a - b) <= 1e-9; }), ts.end());
  return ts;
}

const ValueSnapshot* ValueFile::snapshot_at(double t) const {
  constexpr double tol = 1e-9;
  if (std::abs(t - answer.time) <= tol && !answer.values.empty()) return &answer;
  // At a slice boundary two chain stages hold t (one at its t1, the next at
  // its t0): the earlier slice's value is the answer's there.
  const ValueSnapshot* best = nullptr;
  double best_t0 = 0;
  for (const auto& st : stages) {
    if (!st.answer_chain) continue;
    for (const auto& sn : st.snapshots)
      if (std::abs(sn.time - t) <= tol && !sn.values.empty() && (!best || st.t0 < best_t0)) {
        best = &sn;
        best_t0 = st.t0;
      }
  }
  // a stage of an unbounded window holds its limit at every t >= t0
  if (!best)
    for (const auto& st : stages)
      if (st.answer_chain && st.converged && t > st.t0 && !st.snapshots.empty() && !st.snapshots[0].values.empty())
        return &st.snapshots[0];
  return best;
}

const std::vector<double>* ValueFile::values_at(double t) const {
  const ValueSnapshot* sn = snapshot_at(t);
  return sn ? &sn->values : nullptr;
}

const std::vector<double>* ValueFile::errors_at(double t) const {
  const ValueSnapshot* sn = snapshot_at(t);
  return sn && !sn->errors.empty() ? &sn->errors : nullptr;
}

}  // namespace hjc::rt
