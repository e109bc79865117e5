// validate(): semantic checks over the syntax tree (see validate.hpp).
// One Validator walks the file once; expression checks return a small Type so
// that an error is reported once, where it happens, and not again by every
// enclosing node (Type::error silences the enclosing checks).
#include "compiler/build/validate_internal.hpp"

#include <algorithm>

namespace hjc {

bool has_errors(const std::vector<Diagnostic>& diagnostics) {
  return std::any_of(diagnostics.begin(), diagnostics.end(),
                     [](const Diagnostic& d) { return d.severity == Severity::error; });
}

}  // namespace hjc

namespace hjc::validation {

std::vector<Diagnostic> Validator::run() {
  declare_all();
  horizon_ = spec_horizon();
  if (file_.system) {
    system(*file_.system);
  } else {
    error({}, say<msg::spec_file_needs_system>());
  }
  for (const auto& d : file_.lets) let(d);
  definition_cycles();
  for (const auto& d : file_.preds) pred(d);
  for (const auto& s : file_.specs) spec(s);
  for (const auto& s : file_.solves) solve(s);
  std::stable_sort(out_.begin(), out_.end(), [](const Diagnostic& a, const Diagnostic& b) {
    bool av = a.span.valid(), bv = b.span.valid();
    if (av != bv) return !av;  // file-level messages first
    return a.span.begin < b.span.begin;
  });
  return std::move(out_);
}

}  // namespace hjc::validation

namespace hjc {

std::vector<Diagnostic> validate(const ast::SpecFile& file) { return validation::Validator(file).run(); }

}  // namespace hjc
