#include "compiler/solution.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <stdexcept>

namespace hjc {

Solution Solution::load(const std::string& path, bool with_stages) {
  return Solution(rt::read_value_file(path, with_stages));
}

void Solution::save(const std::string& path, const std::function<bool()>& stop_requested) const {
  if (!streamed_to_.empty()) {
    // the snapshots are in that file only: it is the file, or its copy
    std::error_code ec;
    if (std::filesystem::equivalent(path, streamed_to_, ec)) return;
    if (data_.piece)
      throw std::logic_error(fmt::format("this distributed solve wrote its file to {} already; copy that file",
                                         streamed_to_));
    rt::write_value_file(path, load(streamed_to_).data(), stop_requested);
    return;
  }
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

namespace {

constexpr double kTimeTolerance = 1e-9;

std::string stored_times_text(const rt::ValueStage& st) {
  std::vector<double> ts;
  for (const auto& sn : st.snapshots) ts.push_back(sn.time);
  return fmt::format("{}", fmt::join(ts, ", "));
}

}  // namespace

Solution::Bracket Solution::stage_bracket(std::size_t k, double t) const {
  if (!std::isfinite(t)) throw std::invalid_argument(fmt::format("time {} is not a finite number", t));
  if (k >= data_.stages.size())
    throw std::invalid_argument(fmt::format("no stage {} (the file has {})", k + 1, data_.stages.size()));
  const auto& st = data_.stages[k];
  const auto& sn = st.snapshots;
  const double tol = kTimeTolerance * std::max(1.0, std::abs(t));
  // a stage of an unbounded window: its limit V(., t0) holds at every t >= t0
  // (a recurrence's stage, converged too, keeps its clock's snapshots: t1 finite)
  if (st.converged && !std::isfinite(st.t1) && t >= st.t0 - tol && !sn.empty() && !sn.front().values.empty())
    return {&sn[0], &sn[0], 0.0};
  for (std::size_t i = 0; i < sn.size(); ++i) {
    if (std::abs(sn[i].time - t) <= tol && !sn[i].values.empty()) return {&sn[i], &sn[i], 0.0};
    if (i + 1 < sn.size() && sn[i].time < t && t < sn[i + 1].time && !sn[i].values.empty() &&
        !sn[i + 1].values.empty())
      return {&sn[i], &sn[i + 1], (t - sn[i].time) / (sn[i + 1].time - sn[i].time)};
  }
  if (!streamed_to_.empty())
    throw std::invalid_argument(fmt::format("{}'s snapshots were written to {} as they were computed and are not "
                                            "in memory; read them with Solution::load(\"{}\")",
                                            st.name, streamed_to_, streamed_to_));
  throw std::invalid_argument(
      fmt::format("{} (t in [{}, {}]) stores V only at t = {}, which does not cover t = {}; compile with "
                  "`--every DT` (or `output \"FILE\" every DT` in the solve block) to store its time history",
                  st.name, st.t0, st.t1, stored_times_text(st), t));
}

std::optional<std::size_t> Solution::answer_stage_at(double t) const {
  std::optional<std::size_t> last;
  for (std::size_t k = 0; k < data_.stages.size(); ++k) {
    const auto& st = data_.stages[k];
    if (!st.answer_chain) continue;
    if (st.t0 - kTimeTolerance <= t && t < st.t1 - kTimeTolerance) return k;
    if (!last || st.t1 > data_.stages[*last].t1) last = k;
  }
  if (last && std::abs(t - data_.stages[*last].t1) <= kTimeTolerance) return last;
  return std::nullopt;
}

std::vector<std::string> Solution::memory_tasks() const {
  std::vector<std::string> out;
  if (data_.plan_json.empty()) return out;
  const auto j = nlohmann::json::parse(data_.plan_json, nullptr, false);
  if (j.is_discarded() || !j.contains("memories") || j["memories"].empty()) return out;
  for (const auto& t : j["memories"][0]["tasks"]) out.push_back(t.value("name", ""));
  return out;
}

std::string Solution::memory_label(const std::vector<std::string>& names) const {
  const auto tasks = memory_tasks();
  if (tasks.empty()) throw std::invalid_argument("the spec has no memory of achieved tasks (no conjunction of reach tasks)");
  std::vector<bool> in(tasks.size(), false);
  for (const auto& n : names) {
    auto it = std::find(tasks.begin(), tasks.end(), n);
    if (it == tasks.end())
      throw std::invalid_argument(fmt::format("'{}' is not a task of the memory; its tasks are {}", n, fmt::join(tasks, ", ")));
    in[static_cast<std::size_t>(it - tasks.begin())] = true;
  }
  std::vector<std::string> kept;
  for (std::size_t i = 0; i < tasks.size(); ++i)
    if (in[i]) kept.push_back(tasks[i]);
  return fmt::format("{{{}}}", fmt::join(kept, ", "));
}

bool Solution::memory_done(const std::string& label) const {
  const auto j = nlohmann::json::parse(data_.plan_json, nullptr, false);
  if (j.is_discarded() || !j.contains("memories") || j["memories"].empty()) return false;
  // the names of "{a, b}"
  std::vector<std::string> have;
  const std::string body = label.size() >= 2 ? label.substr(1, label.size() - 2) : std::string();
  for (std::size_t pos = 0; !body.empty();) {
    const std::size_t c = body.find(", ", pos);
    have.push_back(body.substr(pos, c == std::string::npos ? std::string::npos : c - pos));
    if (c == std::string::npos) break;
    pos = c + 2;
  }
  for (const auto& clause : j["memories"][0]["done"]) {
    bool all = true;
    for (const auto& n : clause) all = all && std::find(have.begin(), have.end(), n.get<std::string>()) != have.end();
    if (all) return true;
  }
  return false;
}

std::optional<std::size_t> Solution::memory_stage_at(const std::string& label, double t) const {
  std::optional<std::size_t> last;
  for (std::size_t k = 0; k < data_.stages.size(); ++k) {
    const auto& st = data_.stages[k];
    if (st.memory != label) continue;
    if (st.t0 - kTimeTolerance <= t && t < st.t1 - kTimeTolerance) return k;
    if (!last || st.t1 > data_.stages[*last].t1) last = k;
  }
  if (last && std::abs(t - data_.stages[*last].t1) <= kTimeTolerance) return last;
  return std::nullopt;
}

Solution::Bracket Solution::answer_bracket(double t) const {
  if (!std::isfinite(t)) throw std::invalid_argument(fmt::format("time {} is not a finite number", t));
  if (const auto* v = data_.snapshot_at(t)) return {v, v, 0.0};
  if (auto k = answer_stage_at(t)) return stage_bracket(*k, t);
  // no stage of the answer's chain holds t: say why (storing more snapshots would not help)
  double horizon = data_.answer.time;
  bool chain = false;
  for (const auto& st : data_.stages)
    if (st.answer_chain) {
      chain = true;
      horizon = std::max(horizon, st.t1);
    }
  if (t < data_.answer.time - kTimeTolerance)
    throw std::invalid_argument(fmt::format("t = {} is before the spec's start (t = {}): V is defined on [{}, {}]", t,
                                            data_.answer.time, data_.answer.time, horizon));
  if (chain && t > horizon + kTimeTolerance)
    throw std::invalid_argument(fmt::format("t = {} is past the spec's horizon: V is defined on [{}, {}]", t,
                                            data_.answer.time, horizon));
  throw std::invalid_argument(fmt::format(
      "no value of the spec is stored at t = {}: its V(., 0) combines stages solved separately, so it is "
      "stored at t = {} only (the stages' own values are in the file: /stages/<i>/values); stored times: {}",
      t, data_.answer.time, fmt::join(times(), ", ")));
}

namespace {
/// A distributed solve's Solution holds one rank's box: values between
/// nodes are read from the file it saves.
void whole_grid(const rt::ValueFile& f) {
  if (f.piece)
    throw std::logic_error("this Solution holds one rank's box of a distributed solve: save() it and load() the file "
                           "to read values");
}
}  // namespace

double Solution::value_in(const Bracket& br, const std::vector<double>& x) const {
  whole_grid(data_);
  double a = rt::interpolate(data_.axes, br.a->values, x);
  if (br.w == 0.0) return a;
  return (1.0 - br.w) * a + br.w * rt::interpolate(data_.axes, br.b->values, x);
}

Eigen::VectorXd Solution::gradient_in(const Bracket& br, const std::vector<double>& x) const {
  whole_grid(data_);
  auto ga = rt::interpolate_gradient(data_.axes, br.a->values, x);
  Eigen::VectorXd g = Eigen::Map<const Eigen::VectorXd>(ga.data(), static_cast<Eigen::Index>(ga.size()));
  if (br.w == 0.0) return g;
  auto gb = rt::interpolate_gradient(data_.axes, br.b->values, x);
  return (1.0 - br.w) * g + br.w * Eigen::Map<const Eigen::VectorXd>(gb.data(), static_cast<Eigen::Index>(gb.size()));
}

double Solution::error_in(const Bracket& br, const std::vector<double>& x) const {
  whole_grid(data_);
  if (!data_.error)
    throw std::invalid_argument("the file has no error estimate: compile the spec with --error-estimate (or `error "
                                "estimate` in its solve block)");
  if (br.a->errors.empty() || br.b->errors.empty())
    throw std::invalid_argument("the error estimate of that snapshot is not in memory (a solve streamed to a file "
                                "keeps V(., 0)'s only: load the file)");
  const double a = rt::cell_max(data_.axes, br.a->errors, x);
  return br.w == 0.0 ? a : std::max(a, rt::cell_max(data_.axes, br.b->errors, x));
}

double Solution::value(const std::vector<double>& x, double t) const { return value_in(answer_bracket(t), x); }

std::vector<double> Solution::values(double t) const {
  const Bracket br = answer_bracket(t);
  std::vector<double> v = br.a->values;
  if (br.w != 0.0)
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = (1.0 - br.w) * v[i] + br.w * br.b->values[i];
  return v;
}

double Solution::error(const std::vector<double>& x, double t) const { return error_in(answer_bracket(t), x); }

double Solution::stage_error(std::size_t k, const std::vector<double>& x, double t) const {
  return error_in(stage_bracket(k, t), x);
}

Eigen::VectorXd Solution::gradient(const std::vector<double>& x, double t) const {
  return gradient_in(answer_bracket(t), x);
}

std::vector<double> Solution::stage_values(std::size_t k, double t) const {
  const Bracket br = stage_bracket(k, t);
  std::vector<double> v = br.a->values;
  if (br.w != 0.0)
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = (1.0 - br.w) * v[i] + br.w * br.b->values[i];
  return v;
}

double Solution::stage_value(std::size_t k, const std::vector<double>& x, double t) const {
  return value_in(stage_bracket(k, t), x);
}

Eigen::VectorXd Solution::stage_gradient(std::size_t k, const std::vector<double>& x, double t) const {
  return gradient_in(stage_bracket(k, t), x);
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
