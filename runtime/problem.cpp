#include "runtime/problem.hpp"

#include "runtime/sub_field.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace hjc::rt {

Source Source::constant(double v) {
  Source s;
  s.kind = Kind::constant;
  s.value = v;
  return s;
}

Source Source::field(std::vector<double> values) {
  return field(std::make_shared<const std::vector<double>>(std::move(values)));
}

Source Source::field(std::shared_ptr<const std::vector<double>> values) {
  Source s;
  s.kind = Kind::field;
  s.data = std::move(values);
  return s;
}

Source Source::axis_field(int axis, std::vector<double> values) {
  Source s;
  s.kind = Kind::axis_field;
  s.axis = axis;
  s.data = std::make_shared<const std::vector<double>>(std::move(values));
  return s;
}

Source Source::sub_field(std::vector<int> axes, std::vector<double> values) {
  Source s;
  s.kind = Kind::sub_field;
  s.axes = std::move(axes);
  s.data = std::make_shared<const std::vector<double>>(std::move(values));
  return s;
}

Source Source::time_field(FieldCallback f) {
  Source s;
  s.kind = Kind::time_field;
  s.callback = std::move(f);
  return s;
}

Source Source::stage_value(std::size_t stage_index_in_group) {
  Source s;
  s.kind = Kind::stage_value;
  s.stage = stage_index_in_group;
  return s;
}

namespace {
Source fold(std::vector<Source> ops, bool is_min) {
  if (ops.empty()) throw std::invalid_argument("min_of / max_of needs at least one operand");
  // fold the constant operands into one
  bool have_const = false;
  double c = 0.0;
  std::vector<Source> rest;
  for (Source& o : ops) {
    if (o.kind == Source::Kind::constant) {
      c = !have_const ? o.value : is_min ? std::min(c, o.value) : std::max(c, o.value);
      have_const = true;
    } else {
      rest.push_back(std::move(o));
    }
  }
  if (rest.empty()) return Source::constant(c);
  // +inf under min and -inf under max are neutral
  if (have_const && !(is_min ? c == kInf : c == -kInf)) rest.push_back(Source::constant(c));
  if (rest.size() == 1) return rest[0];
  Source s;
  s.kind = is_min ? Source::Kind::min_of : Source::Kind::max_of;
  s.args = std::make_shared<const std::vector<Source>>(std::move(rest));
  return s;
}
}  // namespace

Source Source::stage_field(std::vector<std::size_t> reads, StageFieldCallback f) {
  Source s;
  s.kind = Kind::stage_field;
  s.reads = std::move(reads);
  s.stage_callback = std::move(f);
  return s;
}

bool is_sub_fold(const Source& s) {
  if ((s.kind != Source::Kind::min_of && s.kind != Source::Kind::max_of) || !s.args || s.args->empty() ||
      s.args->size() > SubField::kMaxParts)
    return false;
  return std::all_of(s.args->begin(), s.args->end(), [](const Source& a) { return a.kind == Source::Kind::sub_field; });
}

Source Source::min_of(std::vector<Source> operands) { return fold(std::move(operands), true); }
Source Source::max_of(std::vector<Source> operands) { return fold(std::move(operands), false); }

Dynamics Dynamics::zeros(std::size_t n, std::size_t nu, std::size_t nd) {
  Dynamics d;
  d.n = n;
  d.nu = nu;
  d.nd = nd;
  d.f0.assign(n, Source::constant(0.0));
  d.G.assign(n * nu, Source::constant(0.0));
  d.D.assign(n * nd, Source::constant(0.0));
  return d;
}

std::span<const SchemeName> scheme_names() {
  static constexpr SchemeName names[] = {
      {"upwind1", Scheme::upwind1}, {"eno2", Scheme::eno2}, {"eno3", Scheme::eno3}, {"weno5", Scheme::weno5}};
  return names;
}

std::string scheme_list() {
  const auto names = scheme_names();
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out += std::string(i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(names[i].name);
  return out;
}

std::optional<Scheme> find_scheme(std::string_view name) {
  for (const auto& s : scheme_names())
    if (s.name == name) return s.scheme;
  return std::nullopt;
}

Scheme parse_scheme(const std::string& name) {
  if (const auto s = find_scheme(name)) return *s;
  throw std::invalid_argument("unknown scheme '" + name + "' (expected " + scheme_list() + ")");
}

std::size_t stencil_reach(Scheme s) {
  switch (s) {
    case Scheme::upwind1: return 1;
    case Scheme::eno2: return 2;
    case Scheme::eno3:
    case Scheme::weno5: return 3;
  }
  return 3;
}

const char* to_string(Scheme s) {
  for (const auto& n : scheme_names())
    if (n.scheme == s) return n.name.data();  // the table's literals end in '\0'
  return "?";
}

Precision parse_precision(const std::string& name) {
  if (name == "double") return Precision::float64;
  if (name == "single") return Precision::float32;
  throw std::invalid_argument("unknown precision '" + name + "' (expected single or double)");
}

const char* to_string(Precision p) { return p == Precision::float32 ? "single" : "double"; }

}  // namespace hjc::rt
