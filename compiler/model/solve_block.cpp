// solve_block: the vocabulary of `solve` blocks and build_solve_block (see solve_block.hpp).
#include "compiler/model/solve_block.hpp"
#include "grammar/messages.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace hjc {

std::optional<rt::Scheme> scheme_named(std::string_view name) { return rt::find_scheme(name); }

std::optional<int> integrator_named(std::string_view name) {
  if (name == "rk1" || name == "euler") return 1;
  if (name == "rk2") return 2;
  if (name == "rk3") return 3;
  return std::nullopt;
}

std::optional<rt::Dissipation> dissipation_named(std::string_view name) {
  if (name == "local" || name == "local_lf") return rt::Dissipation::local_lf;
  if (name == "global" || name == "global_lf") return rt::Dissipation::global_lf;
  return std::nullopt;
}

std::optional<int> threads_from(std::string_view text) {
  int n = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (ec != std::errc() || end != text.data() + text.size() || n < 1) return std::nullopt;
  return n;
}

std::optional<bool> store_single_named(std::string_view name) {
  if (name == "single") return true;
  if (name == "double") return false;
  return std::nullopt;
}

std::optional<rt::Precision> precision_named(std::string_view name) {
  if (name == "single") return rt::Precision::float32;
  if (name == "double") return rt::Precision::float64;
  return std::nullopt;
}

std::optional<bool> error_estimate_named(std::string_view name) {
  if (name == "estimate") return true;
  if (name == "none") return false;
  return std::nullopt;
}

std::optional<double> positive_number_from(std::string_view text) {
  double v = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !(v > 0) || !std::isfinite(v)) return std::nullopt;
  return v;
}

const std::vector<std::string_view>& solve_setting_keys() {
  static const std::vector<std::string_view> keys = {"threads", "dissipation", "rk",       "scheme",
                                                     "store",   "precision",   "error",    "converge",
                                                     "converge_window", "converge_max_time", "converge_band"};
  return keys;
}

namespace {

template <class T>
T known(std::optional<T> v, std::string_view what, std::string_view text) {
  if (!v) throw std::logic_error(say<msg::internal_error_unvalidated_solve>(what, text));
  return *v;
}

void apply_setting(SolveBlock& b, const ast::Setting& s) {
  if (s.key == "threads") b.threads = known(threads_from(s.value), "thread count", s.value);
  if (s.key == "dissipation") b.dissipation = known(dissipation_named(s.value), "dissipation", s.value);
  if (s.key == "rk") b.rk_order = known(integrator_named("rk" + s.value), "integrator", s.value);
  if (s.key == "scheme") b.scheme = known(scheme_named(s.value), "scheme", s.value);
  if (s.key == "store") b.single_precision = known(store_single_named(s.value), "store precision", s.value);
  if (s.key == "precision") b.precision = known(precision_named(s.value), "precision", s.value);
  if (s.key == "error") b.error_estimate = known(error_estimate_named(s.value), "error setting", s.value);
  if (s.key == "converge") b.converge_tolerance = known(positive_number_from(s.value), "tolerance", s.value);
  if (s.key == "converge_window") b.converge_window = known(positive_number_from(s.value), "window", s.value);
  if (s.key == "converge_max_time") b.converge_max_time = known(positive_number_from(s.value), "time", s.value);
  if (s.key == "converge_band") b.converge_band = known(positive_number_from(s.value), "band", s.value);
  // other keys: validate() refused them
}

}  // namespace

SolveBlock build_solve_block(const ast::Solve& block, const ConstantLookup& constants) {
  SolveBlock b;
  b.spec = block.spec;
  b.span = block.span;
  if (!block.scheme.empty()) b.scheme = known(scheme_named(block.scheme), "scheme", block.scheme);
  if (!block.integrator.empty()) b.rk_order = known(integrator_named(block.integrator), "integrator", block.integrator);
  b.cfl = block.cfl;
  for (const auto& out : block.outputs) {
    if (!out.path.empty()) b.output_path = out.path;
    if (out.every) {  // a later `output ... every` or `at` replaces an earlier one's rule
      b.output_every = OutputTime{known(fold_constant(*out.every, constants), "output step", "?"), out.every->span};
      b.output_times.reset();
      continue;
    }
    if (out.times.empty()) continue;
    b.output_every.reset();
    b.output_times.emplace();
    for (const auto& te : out.times)
      b.output_times->push_back({known(fold_constant(te, constants), "output time", "?"), te.span});
  }
  for (const auto& s : block.settings) apply_setting(b, s);
  return b;
}

}  // namespace hjc
