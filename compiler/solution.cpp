#include "compiler/solution.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace hjc {

Solution Solution::load(const std::string& path, bool with_stages) {
  return Solution(rt::read_value_file(path, with_stages));
}

void Solution::save(const std::string& path, const std::function<bool()>& stop_requested) const {
  rt::write_value_file(path, data_, stop_requested);
}

std::vector<std::string> Solution::axis_names() const {
  std::vector<std::string> names;
  for (const auto& a : data_.axes) names.push_back(a.name);
  return names;
}

std::vector<double> Solution::times() const {
  auto ts = data_.times();
  bool has_answer_time = false;
  for (double t : ts) has_answer_time = has_answer_time || std::abs(t - data_.answer.time) <= 1e-9;
  if (!has_answer_time) {
    ts.push_back(data_.answer.time);
    std::sort(ts.begin(), ts.end());
  }
  return ts;
}

const std::vector<double>& Solution::values_at(double t) const {
  if (!std::isfinite(t)) throw std::invalid_argument(fmt::format("time {} is not a finite number", t));
  if (const auto* v = data_.values_at(t)) return *v;
  throw std::invalid_argument(fmt::format("no value stored at t = {}; stored times: {} (ask for more with the "
                                          "spec's `output ... at` times)",
                                          t, fmt::join(times(), ", ")));
}

double Solution::value(const std::vector<double>& x, double t) const {
  return rt::interpolate(data_.axes, values_at(t), x);
}

Eigen::VectorXd Solution::gradient(const std::vector<double>& x, double t) const {
  auto g = rt::interpolate_gradient(data_.axes, values_at(t), x);
  return Eigen::Map<const Eigen::VectorXd>(g.data(), static_cast<Eigen::Index>(g.size()));
}

std::vector<double> Solution::point(const std::map<std::string, double>& coords) const {
  std::vector<double> x(data_.axes.size(), std::nan(""));
  std::vector<bool> seen(data_.axes.size(), false);
  for (const auto& [name, value] : coords) {
    std::size_t k = 0;
    while (k < data_.axes.size() && data_.axes[k].name != name) ++k;
    if (k == data_.axes.size())
      throw std::invalid_argument(
          fmt::format("unknown state '{}'; the states are {}", name, fmt::join(axis_names(), ", ")));
    x[k] = value;
    seen[k] = true;
  }
  std::vector<std::string> missing;
  for (std::size_t k = 0; k < seen.size(); ++k)
    if (!seen[k]) missing.push_back(data_.axes[k].name);
  if (!missing.empty())
    throw std::invalid_argument(fmt::format("no coordinate for {} (give every state: {})", fmt::join(missing, ", "),
                                            fmt::join(axis_names(), ", ")));
  return x;
}

}  // namespace hjc
