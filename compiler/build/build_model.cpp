// build_model: ast::SpecFile -> Model (see build_model.hpp): the driver, the
// declarations and the system, its dynamics split f0 + G u + D d (proved affine).
#include "compiler/build/build_model_internal.hpp"
#include "compiler/build/validate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace hjc::model_building {

Model ModelBuilder::run() {
  m_.source = f_.source;
  {
    auto ds = validate(f_);
    if (has_errors(ds)) throw DiagnosticError(std::move(ds));
    m_.warnings = std::move(ds);
  }
  if (!f_.system) unreachable("a file without a system");
  const auto& sys = *f_.system;
  m_.system.name = sys.name;
  m_.system.span = sys.span;
  for (auto& p : sys.params) param(p);
  for (auto& a : sys.states) state(a);
  for (auto& in : sys.inputs) input(in);
  // A let or pred with an error of the builder's own (a shape of more
  // dimensions than the system) is `failed_`: what uses it is not checked again.
  for (auto& l : f_.lets)
    if (!try_item([&] { lets_[l.name] = eval(l.value); })) failed_.insert(l.name);
  for (auto& p : f_.preds)
    if (!try_item([&] {
          Expr body = scalar(eval(p.value), p.value.span);
          preds_[p.name] = body;
          m_.preds.push_back({p.name, body, p.span});
        }))
      failed_.insert(p.name);
  try_item([&] { dynamics(sys); });
  for (auto& s : f_.specs) try_item([&] { m_.specs.push_back({s.name, formula(s.formula, false), s.span}); });
  for (auto& s : f_.solves) m_.solve_blocks.push_back(build_solve_block(s, constants_));
  if (!diags_.empty()) throw DiagnosticError(std::move(diags_));
  return std::move(m_);
}

double ModelBuilder::constant(const ast::Expr& e) const {
  auto c = fold_constant(e, constants_);
  if (!c) unreachable("an expression that is not a constant where one is needed");
  return *c;
}

/// A constant of n components: a vector, or a number for every component.
std::vector<double> ModelBuilder::constants(const ast::Expr& e, std::size_t n) const {
  const ast::Expr* v = &e;  // a let naming a vector: its definition (defined before use: no cycle)
  while (v->kind == ast::Expr::Kind::name && constants_(v->name)) v = constants_(v->name);
  if (v->kind != ast::Expr::Kind::vector) return std::vector<double>(n, constant(*v));
  if (v->args.size() != n) unreachable("a constant vector of the wrong size");
  std::vector<double> out;
  for (const auto& x : v->args) out.push_back(constant(x));
  return out;
}

void ModelBuilder::param(const ast::Param& p) {
  if (!p.params.empty()) {
    fns_[p.name] = &p;
    return;
  }
  consts_[p.name] = eval(p.value);
}

void ModelBuilder::state(const ast::StateAxis& a) {
  StateAxisIR s;
  s.name = a.name;
  s.lo = constant(a.lo);
  s.hi = constant(a.hi);
  if (!(s.lo < s.hi) || a.nodes < 2) unreachable("an empty state range or fewer than 2 nodes");
  s.nodes = static_cast<std::size_t>(a.nodes);
  s.periodic = a.periodic;
  s.span = a.span;
  s.nodes_span = a.nodes_span;
  states_[a.name] = m_.system.states.size();
  m_.system.states.push_back(s);
}

void ModelBuilder::input(const ast::Input& in) {
  const bool control = in.role == ast::InputRole::control;
  auto& list = control ? m_.system.controls : m_.system.disturbances;
  auto& count = control ? m_.system.nu : m_.system.nd;
  InputIR ir;
  ir.name = in.name;
  ir.scalar = !in.size.has_value();
  ir.size = in.size ? static_cast<std::size_t>(*in.size) : 1;
  if (in.size && *in.size < 1) unreachable("an input of no components");
  ir.offset = count;
  ir.span = in.span;
  switch (in.set.kind) {
    case ast::InputSet::Kind::box:
    case ast::InputSet::Kind::interval:
      ir.set = InputIR::SetKind::box;
      ir.lo = constants(in.set.lo, ir.size);
      ir.hi = constants(in.set.hi, ir.size);
      for (std::size_t i = 0; i < ir.size; ++i)
        if (ir.lo[i] > ir.hi[i]) unreachable("an empty box");
      break;
    case ast::InputSet::Kind::ball:
      ir.set = InputIR::SetKind::ball;
      ir.center = constants(in.set.center, ir.size);
      ir.radius = constant(in.set.radius);
      if (ir.radius < 0) unreachable("a negative radius");
      break;
  }
  count += ir.size;
  list.push_back(ir);
}

void ModelBuilder::dynamics(const ast::System& sys) {
  auto& S = m_.system;
  const std::size_t n = S.dims();
  S.rhs.assign(n, Expr::number(0));
  std::vector<bool> seen(n, false);
  std::vector<SourceSpan> spans(n);
  for (auto& eq : sys.dynamics) {
    auto it = states_.find(eq.state);
    if (it == states_.end() || seen[it->second]) unreachable("an equation of no state or a second one");
    seen[it->second] = true;
    spans[it->second] = eq.span;
    try_item([&] { S.rhs[it->second] = scalar(eval(eq.rhs), eq.rhs.span); });
  }
  if (std::find(seen.begin(), seen.end(), false) != seen.end()) unreachable("a state without an equation");
  // split f0 + G u + D d; prove affinity
  S.f0.clear();
  S.G.assign(n * S.nu, Expr::number(0));
  S.D.assign(n * S.nd, Expr::number(0));
  std::set<double> jumps;
  for (std::size_t i = 0; i < n; ++i) {
    const Expr& e = S.rhs[i];
    if (!affine(e)) {
      Expr bad = culprit(e);
      SourceSpan where = bad.span().valid() ? bad.span() : spans[i];
      error(where,
            say<msg::dynamics_must_affine_control>(to_string(bad), S.states[i].name),
            {{{}, say<msg::affine_form>()}});
      S.f0.push_back(Expr::number(0));
      continue;
    }
    S.f0.push_back(zero_inputs(e));
    for (std::size_t j = 0; j < S.nu; ++j) S.G[i * S.nu + j] = *derivative(e, Op::control, j);
    for (std::size_t k = 0; k < S.nd; ++k) S.D[i * S.nd + k] = *derivative(e, Op::disturbance, k);
  }
  auto note = [&](const Expr& e) {
    for (double j : jump_times(e)) jumps.insert(j);
    if (deps(e).time) S.time_varying = true;
  };
  for (auto& e : S.f0) note(e);
  for (auto& e : S.G) note(e);
  for (auto& e : S.D) note(e);
  S.jump_times.assign(jumps.begin(), jumps.end());
}

bool ModelBuilder::affine(const Expr& e) const {
  const auto& S = m_.system;
  for (std::size_t j = 0; j < S.nu + S.nd; ++j) {
    Op role = j < S.nu ? Op::control : Op::disturbance;
    std::size_t idx = j < S.nu ? j : j - S.nu;
    auto d = derivative(e, role, idx);
    if (!d) return false;
    auto dd = deps(*d);
    if (dd.control || dd.disturbance) return false;
  }
  return true;
}

Expr ModelBuilder::culprit(const Expr& e) const {
  for (auto& a : e->args)
    if (!affine(a)) return culprit(a);
  for (auto& p : e->pieces)
    if (!affine(p.value)) return culprit(p.value);
  return e;
}

}  // namespace hjc::model_building

namespace hjc {

Model build_model(const ast::SpecFile& file) { return model_building::ModelBuilder(file).run(); }

}  // namespace hjc
