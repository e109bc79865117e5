#include "runtime/problem.hpp"

#include <stdexcept>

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

Scheme parse_scheme(const std::string& name) {
  if (name == "upwind1") return Scheme::upwind1;
  if (name == "eno2") return Scheme::eno2;
  if (name == "eno3") return Scheme::eno3;
  if (name == "weno5") return Scheme::weno5;
  throw std::invalid_argument("unknown scheme '" + name + "' (expected upwind1, eno2, eno3 or weno5)");
}

const char* to_string(Scheme s) {
  switch (s) {
    case Scheme::upwind1: return "upwind1";
    case Scheme::eno2: return "eno2";
    case Scheme::eno3: return "eno3";
    case Scheme::weno5: return "weno5";
  }
  return "?";
}

}  // namespace hjc::rt
