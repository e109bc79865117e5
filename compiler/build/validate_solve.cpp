// validate(): solve blocks (spec, scheme, integrator, cfl, outputs, settings).
#include "compiler/build/validate_internal.hpp"
#include "compiler/model/solve_block.hpp"
#include "grammar/suggest.hpp"
#include "runtime/parallel.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <thread>

namespace hjc::validation {

void Validator::solve(const ast::Solve& s) {
  if (!s.spec.empty() && !spec_names_.count(s.spec)) {
    error(s.spec_span, say<msg::solve_no_spec_named>(s.spec, s.spec,
                                   suggestion(s.spec)));
  }
  if (!s.scheme.empty() && !scheme_named(s.scheme)) unknown_scheme(s.scheme, s.scheme_span);
  if (!s.integrator.empty() && !integrator_named(s.integrator)) unknown_integrator(s.integrator, s.integrator_span);
  if (s.cfl && !(*s.cfl > 0 && *s.cfl <= 1)) {
    error(s.cfl_span, say<msg::cfl_outside_range>(*s.cfl));
  }
  Context c = constant_context("as an output time");
  for (const auto& o : s.outputs) {
    if (o.path.empty()) error(o.path_span.valid() ? o.path_span : o.span, say<msg::output_needs_file_name>());
    for (const auto& t : o.times) {
      auto v = require_constant(t, c);
      if (v && *v < 0) error(t.span, say<msg::output_time_negative>(*v));
    }
    if (o.every) {
      auto v = require_constant(*o.every, constant_context("as the time between snapshots"));
      if (v && !(*v > 0)) error(o.every->span, say<msg::output_step_not_positive>(*v));
    }
  }
  for (const auto& st : s.settings) setting(st);
}

void Validator::unknown_scheme(const std::string& name, const SourceSpan& span) {
  error(span, say<msg::unknown_scheme_expected_weno5>(name));
}

void Validator::unknown_integrator(const std::string& name, const SourceSpan& span) {
  error(span, say<msg::unknown_time_integrator_expected>(name));
}

void Validator::setting(const ast::Setting& st) {
  const auto& keys = solve_setting_keys();
  if (std::find(keys.begin(), keys.end(), st.key) == keys.end()) {
    // an error, not a warning: a mistyped `threds 2` would silently solve with other settings
    std::vector<std::string_view> known(keys.begin(), keys.end());
    for (std::string_view k : {"cfl", "output"}) known.push_back(k);
    if ((st.key == "every" || !closest(st.key, {"every"}).empty()) && closest(st.key, known).empty())
      error(st.key_span, say<msg::every_follows_output>(st.key, did_you_mean(st.key, {"every"})));
    else
      error(st.key_span, say<msg::unknown_solve_setting>(st.key, did_you_mean(st.key, known)));
  } else if (st.key == "threads" && !threads_from(st.value)) {
    error(st.value_span, say<msg::threads_must_positive_integer>(st.value));
  } else if (st.key == "threads" && static_cast<std::size_t>(*threads_from(st.value)) > rt::kMaxThreads) {
    error(st.value_span, say<msg::threads_over_limit>(*threads_from(st.value), rt::kMaxThreads,
                                                      std::max(1u, std::thread::hardware_concurrency())));
  } else if (st.key == "dissipation" && !dissipation_named(st.value)) {
    error(st.value_span, say<msg::dissipation_global_local_not>(st.value));
  } else if (st.key == "rk" && !integrator_named("rk" + st.value)) {
    unknown_integrator("rk" + st.value, st.value_span);
  } else if (st.key == "scheme" && !scheme_named(st.value)) {
    unknown_scheme(st.value, st.value_span);
  } else if (st.key == "store" && !store_single_named(st.value)) {
    error(st.value_span, say<msg::store_single_or_double>(st.value));
  } else if (st.key == "precision" && !precision_named(st.value)) {
    error(st.value_span, say<msg::precision_single_or_double>(st.value));
  } else if (st.key == "error" && !error_estimate_named(st.value)) {
    error(st.value_span, say<msg::error_estimate_or_none>(st.value));
  } else if (st.key.starts_with("converge") && !positive_number_from(st.value)) {
    error(st.value_span, say<msg::converge_setting_positive>(st.key, st.value));
  }
}

}  // namespace hjc::validation
