// build_model: ast::SpecFile -> Model (see build_model.hpp).
#include "compiler/build_model.hpp"
#include "grammar/messages.hpp"

#include "compiler/constant.hpp"
#include "compiler/validate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>

namespace hjc {

namespace {

/// A shape (through sdf() it becomes a signed-distance expression).
struct Shape {
  enum class Kind { box, ball, halfspace, polygon, union_, intersect, complement };
  Kind kind = Kind::box;
  std::vector<Expr> a, b;  // box: lo, hi; ball: center; halfspace: normal
  Expr r;                  // ball: radius; halfspace: offset
  std::vector<std::vector<double>> vertices;
  std::vector<Shape> kids;
  SourceSpan span;
};

/// What an expression evaluates to while checking.
struct Val {
  enum class Kind { scalar, vector, shape };
  Kind kind = Kind::scalar;
  Expr s;
  std::vector<Expr> v;
  std::shared_ptr<Shape> shape;
  SourceSpan span;
};

struct InputRef {
  const InputIR* input = nullptr;
  bool control = true;
};

struct Fatal {};  // an error already recorded; unwind the current item

class ModelBuilder {
 public:
  explicit ModelBuilder(const ast::SpecFile& f) : f_(f) {}

  Model run() {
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

 private:
  const ast::SpecFile& f_;
  const ConstantLookup constants_ = constants_of(f_);
  Model m_;
  std::vector<Diagnostic> diags_;
  std::map<std::string, std::size_t> states_;
  std::map<std::string, Val> consts_;           // constant params
  std::map<std::string, const ast::Param*> fns_;  // params that are functions of t
  std::map<std::string, Val> lets_;
  std::map<std::string, Expr> preds_;
  std::vector<std::map<std::string, Val>> locals_;  // arguments of parameter functions

  std::set<std::string, std::less<>> failed_;      // lets and preds whose error is recorded

  /// Runs f; false when it stopped at a recorded error.
  template <class F>
  bool try_item(F&& f) {
    try {
      f();
      return true;
    } catch (const Fatal&) {
      return false;
    }
  }

  void error(SourceSpan span, std::string msg, std::vector<Diagnostic::Note> notes = {}) {
    Diagnostic d;
    d.file = f_.source ? f_.source->name() : "";
    d.span = span;
    d.message = std::move(msg);
    d.notes = std::move(notes);
    diags_.push_back(std::move(d));
  }
  [[noreturn]] void fatal(SourceSpan span, std::string msg, std::vector<Diagnostic::Note> notes = {}) {
    error(span, std::move(msg), std::move(notes));
    throw Fatal{};
  }

  /// validate() reports every user error that is not the builder's own
  /// (affinity, shape dimensions): meeting one here is a bug of hjc.
  [[noreturn]] static void unreachable(const char* what) {
    throw std::logic_error(say<msg::internal_error_model_builder>(what));
  }

  // ---- declarations ------------------------------------------------------

  double constant(const ast::Expr& e) const {
    auto c = fold_constant(e, constants_);
    if (!c) unreachable("an expression that is not a constant where one is needed");
    return *c;
  }

  /// A constant of n components: a vector, or a number for every component.
  std::vector<double> constants(const ast::Expr& e, std::size_t n) const {
    const ast::Expr* v = &e;  // a let naming a vector: its definition (defined before use: no cycle)
    while (v->kind == ast::Expr::Kind::name && constants_(v->name)) v = constants_(v->name);
    if (v->kind != ast::Expr::Kind::vector) return std::vector<double>(n, constant(*v));
    if (v->args.size() != n) unreachable("a constant vector of the wrong size");
    std::vector<double> out;
    for (const auto& x : v->args) out.push_back(constant(x));
    return out;
  }

  void param(const ast::Param& p) {
    if (!p.params.empty()) {
      fns_[p.name] = &p;
      return;
    }
    consts_[p.name] = eval(p.value);
  }

  void state(const ast::StateAxis& a) {
    StateAxisIR s;
    s.name = a.name;
    s.lo = constant(a.lo);
    s.hi = constant(a.hi);
    if (!(s.lo < s.hi) || a.nodes < 2) unreachable("an empty state range or fewer than 2 nodes");
    s.nodes = static_cast<std::size_t>(a.nodes);
    s.periodic = a.periodic;
    s.span = a.span;
    states_[a.name] = m_.system.states.size();
    m_.system.states.push_back(s);
  }

  void input(const ast::Input& in) {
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

  void dynamics(const ast::System& sys) {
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

  bool affine(const Expr& e) const {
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

  Expr culprit(const Expr& e) const {
    for (auto& a : e->args)
      if (!affine(a)) return culprit(a);
    for (auto& p : e->pieces)
      if (!affine(p.value)) return culprit(p.value);
    return e;
  }

  // ---- expressions -------------------------------------------------------

  Expr scalar(const Val& v, SourceSpan span) {
    if (v.kind == Val::Kind::scalar) return v.s;
    if (v.kind == Val::Kind::vector && v.v.size() == 1) return v.v[0];
    (void)span;
    unreachable(v.kind == Val::Kind::shape ? "a shape where a number belongs" : "a vector where a number belongs");
  }

  static Val sv(Expr e, SourceSpan span) {
    Val v;
    v.kind = Val::Kind::scalar;
    v.s = std::move(e);
    v.span = span;
    return v;
  }

  std::vector<Expr> vec(const Val& v, std::size_t n, SourceSpan span) {
    if (v.kind == Val::Kind::vector) {
      if (n && v.v.size() != n) unreachable("vectors of different sizes");
      return v.v;
    }
    return std::vector<Expr>(n ? n : 1, scalar(v, span));
  }

  const Val* local(const std::string& name) const {
    for (auto it = locals_.rbegin(); it != locals_.rend(); ++it)
      if (auto f = it->find(name); f != it->end()) return &f->second;
    return nullptr;
  }

  Val name(const ast::Expr& e) {
    const std::string& n = e.name;
    if (auto l = local(n)) return *l;
    if (n == "t") return sv(Expr::time(e.span), e.span);
    if (n == "pi") return sv(Expr::number(std::numbers::pi, e.span), e.span);
    if (auto it = states_.find(n); it != states_.end()) return sv(Expr::state(it->second, n, e.span), e.span);
    if (auto it = consts_.find(n); it != consts_.end()) return it->second;
    if (auto it = lets_.find(n); it != lets_.end()) {
      Val v = it->second;
      if (v.kind == Val::Kind::scalar) v.s = Expr::named(n, v.s, e.span);
      return v;
    }
    if (auto it = preds_.find(n); it != preds_.end()) return sv(Expr::named(n, it->second, e.span), e.span);
    if (auto it = find_input(n)) return input_val(*it, std::nullopt, e);
    if (failed_.count(n)) throw Fatal{};  // its error is recorded
    unreachable("an undefined name or a parameter function used without (t)");
  }

  std::optional<InputRef> find_input(const std::string& n) const {
    for (auto& c : m_.system.controls)
      if (c.name == n) return InputRef{&c, true};
    for (auto& d : m_.system.disturbances)
      if (d.name == n) return InputRef{&d, false};
    return std::nullopt;
  }

  Val input_val(const InputRef& r, std::optional<std::size_t> index, const ast::Expr& e) {
    auto comp = [&](std::size_t i) {
      std::string nm = r.input->scalar ? r.input->name : fmt::format("{}[{}]", r.input->name, i);
      return r.control ? Expr::control(r.input->offset + i, nm, e.span)
                       : Expr::disturbance(r.input->offset + i, nm, e.span);
    };
    if (index) {
      if (*index >= r.input->size)
        unreachable("an index out of range");
      return sv(comp(*index), e.span);
    }
    if (r.input->size == 1) return sv(comp(0), e.span);
    Val v;
    v.kind = Val::Kind::vector;
    for (std::size_t i = 0; i < r.input->size; ++i) v.v.push_back(comp(i));
    v.span = e.span;
    return v;
  }

  Val eval(const ast::Expr& e) {
    using K = ast::Expr::Kind;
    switch (e.kind) {
      case K::number: return sv(Expr::number(e.number, e.span), e.span);
      case K::name: return name(e);
      case K::index: {
        Expr ix = scalar(eval(e.args.at(0)), e.args.at(0).span);
        auto c = ix.constant();
        if (!c || *c < 0 || std::floor(*c) != *c) unreachable("an index that is not a natural number");
        auto i = static_cast<std::size_t>(*c);
        if (auto r = find_input(e.name)) return input_val(*r, i, e);
        Val base;
        if (auto l = local(e.name))
          base = *l;
        else if (auto it = lets_.find(e.name); it != lets_.end())
          base = it->second;
        else if (auto it2 = consts_.find(e.name); it2 != consts_.end())
          base = it2->second;
        else
          unreachable("an index of something that is not a vector");
        if (base.kind != Val::Kind::vector || i >= base.v.size())
          unreachable("an index out of range");
        return sv(base.v[i], e.span);
      }
      case K::unary: {
        Val a = eval(e.args.at(0));
        if (a.kind == Val::Kind::vector) {
          for (auto& x : a.v) x = Expr::unary(Op::neg, x, e.span);
          return a;
        }
        return sv(Expr::unary(Op::neg, scalar(a, e.span), e.span), e.span);
      }
      case K::binary: {
        static const std::map<ast::BinaryOp, Op> ops{{ast::BinaryOp::add, Op::add},
                                                     {ast::BinaryOp::sub, Op::sub},
                                                     {ast::BinaryOp::mul, Op::mul},
                                                     {ast::BinaryOp::div, Op::div},
                                                     {ast::BinaryOp::pow, Op::pow}};
        Val a = eval(e.args.at(0)), b = eval(e.args.at(1));
        Op op = ops.at(e.binary_op);
        if (a.kind == Val::Kind::vector || b.kind == Val::Kind::vector) {
          std::size_t n = a.kind == Val::Kind::vector ? a.v.size() : b.v.size();
          auto va = vec(a, n, e.args[0].span), vb = vec(b, n, e.args[1].span);
          Val r;
          r.kind = Val::Kind::vector;
          r.span = e.span;
          for (std::size_t i = 0; i < n; ++i) r.v.push_back(Expr::binary(op, va[i], vb[i], e.span));
          return r;
        }
        return sv(Expr::binary(op, scalar(a, e.args[0].span), scalar(b, e.args[1].span), e.span), e.span);
      }
      case K::compare: {
        Expr a = scalar(eval(e.args.at(0)), e.args[0].span), b = scalar(eval(e.args.at(1)), e.args[1].span);
        bool less = e.compare_op == ast::CompareOp::lt || e.compare_op == ast::CompareOp::le;
        return sv(less ? Expr::binary(Op::sub, b, a, e.span) : Expr::binary(Op::sub, a, b, e.span), e.span);
      }
      case K::vector: {
        Val r;
        r.kind = Val::Kind::vector;
        r.span = e.span;
        for (auto& a : e.args) {
          Val x = eval(a);
          if (x.kind == Val::Kind::vector)
            r.v.insert(r.v.end(), x.v.begin(), x.v.end());
          else
            r.v.push_back(scalar(x, a.span));
        }
        return r;
      }
      case K::piecewise: {
        std::vector<Expr::Piece> ps;
        for (auto& p : e.pieces) {
          double lo = constant(p.lo), hi = constant(p.hi);
          ps.push_back({lo, hi, p.lo_closed, p.hi_closed, scalar(eval(p.value), p.value.span)});
        }
        Expr var = Expr::time(e.span);
        if (auto l = local("t")) var = scalar(*l, e.span);
        return sv(Expr::piecewise(var, std::move(ps), e.span), e.span);
      }
      case K::call: return call(e);
    }
    unreachable("an expression of no known kind");
  }

  /// Positional arguments, with named ones (`ball(center = 0, radius = 1)`) put in place.
  std::vector<const ast::Expr*> args_of(const ast::Expr& e, const std::vector<std::string>& names) {
    std::vector<const ast::Expr*> out(std::max(names.size(), e.args.size()), nullptr);
    std::size_t pos = 0;
    for (std::size_t i = 0; i < e.args.size(); ++i) {
      const std::string an = i < e.arg_names.size() ? e.arg_names[i] : "";
      if (an.empty()) {
        out[pos++] = &e.args[i];
        continue;
      }
      auto it = std::find(names.begin(), names.end(), an);
      if (it == names.end()) unreachable("an argument name the function does not have");
      out[static_cast<std::size_t>(it - names.begin())] = &e.args[i];
    }
    return out;
  }

  Val shape_val(Shape s) {
    Val v;
    v.kind = Val::Kind::shape;
    v.span = s.span;
    v.shape = std::make_shared<Shape>(std::move(s));
    return v;
  }

  Shape shape_of(const ast::Expr& e) {
    Val v = eval(e);
    if (v.kind != Val::Kind::shape) unreachable("a number where a shape belongs");
    return *v.shape;
  }

  Val call(const ast::Expr& e) {
    const std::string& f = e.name;
    auto need = [&](std::size_t lo, std::size_t hi) {
      if (e.args.size() < lo || e.args.size() > hi)
        unreachable("a call with the wrong number of arguments");
    };
    auto arg = [&](std::size_t i) { return scalar(eval(e.args.at(i)), e.args.at(i).span); };
    static const std::map<std::string, Op> unary{{"abs", Op::abs}, {"sqrt", Op::sqrt}, {"exp", Op::exp},
                                                 {"log", Op::log}, {"sin", Op::sin},   {"cos", Op::cos},
                                                 {"tan", Op::tan}};
    if (auto it = unary.find(f); it != unary.end()) {
      need(1, 1);
      return sv(Expr::unary(it->second, arg(0), e.span), e.span);
    }
    if (f == "atan2") {
      need(2, 2);
      return sv(Expr::binary(Op::atan2, arg(0), arg(1), e.span), e.span);
    }
    if (f == "min" || f == "max" || f == "norm") {
      if (e.args.empty()) unreachable("a call with the wrong number of arguments");
      std::vector<Expr> xs;
      for (auto& a : e.args) {
        Val v = eval(a);
        if (v.kind == Val::Kind::vector)
          xs.insert(xs.end(), v.v.begin(), v.v.end());
        else
          xs.push_back(scalar(v, a.span));
      }
      Op op = f == "min" ? Op::min : f == "max" ? Op::max : Op::norm;
      return sv(Expr::nary(op, std::move(xs), e.span), e.span);
    }
    if (f == "hill") {
      need(3, 3);
      Expr x = arg(0), k = arg(1), n = arg(2);
      Expr xn = Expr::binary(Op::pow, x, n, e.span);
      return sv(Expr::binary(Op::div, xn, Expr::binary(Op::add, Expr::binary(Op::pow, k, n, e.span), xn, e.span),
                             e.span),
                e.span);
    }
    if (f == "sdf") {
      need(1, 1);
      Expr d = sdf(shape_of(e.args[0]));
      if (e.args[0].kind == ast::Expr::Kind::name)  // sdf(pad_shape): keep the let's name for printing
        d = Expr::named(fmt::format("sdf({})", e.args[0].name), d, e.span);
      return sv(d, e.span);
    }
    if (f == "box") {
      auto a = args_of(e, {"lo", "hi"});
      if (a.size() != 2 || !a[0] || !a[1]) unreachable("a call with the wrong number of arguments");
      Val lo = eval(*a[0]), hi = eval(*a[1]);
      std::size_t n = lo.kind == Val::Kind::vector ? lo.v.size() : hi.kind == Val::Kind::vector ? hi.v.size() : dims();
      Shape s;
      s.kind = Shape::Kind::box;
      s.a = vec(lo, n, a[0]->span);
      s.b = vec(hi, n, a[1]->span);
      s.span = e.span;
      check_dims(n, e.span);
      return shape_val(std::move(s));
    }
    if (f == "ball") {
      auto a = args_of(e, {"center", "radius"});
      if (a.size() != 2 || !a[0] || !a[1]) unreachable("a call with the wrong number of arguments");
      Val c = eval(*a[0]);
      std::size_t n = c.kind == Val::Kind::vector ? c.v.size() : dims();
      Shape s;
      s.kind = Shape::Kind::ball;
      s.a = vec(c, n, a[0]->span);
      s.r = scalar(eval(*a[1]), a[1]->span);
      s.span = e.span;
      check_dims(n, e.span);
      return shape_val(std::move(s));
    }
    if (f == "halfspace") {
      auto a = args_of(e, {"normal", "offset"});
      if (a.size() != 2 || !a[0] || !a[1]) unreachable("a call with the wrong number of arguments");
      Val nv = eval(*a[0]);
      Shape s;
      s.kind = Shape::Kind::halfspace;
      s.a = vec(nv, nv.kind == Val::Kind::vector ? nv.v.size() : dims(), a[0]->span);
      s.r = scalar(eval(*a[1]), a[1]->span);
      s.span = e.span;
      check_dims(s.a.size(), e.span);
      return shape_val(std::move(s));
    }
    if (f == "polygon") {
      need(1, 1);
      const ast::Expr& list = e.args[0];
      Shape s;
      s.kind = Shape::Kind::polygon;
      s.span = e.span;
      if (list.kind != ast::Expr::Kind::vector || list.args.size() < 3) unreachable("a polygon of fewer than 3 points");
      for (auto& vtx : list.args) s.vertices.push_back(constants(vtx, 2));
      check_dims(2, e.span);
      return shape_val(std::move(s));
    }
    if (f == "union" || f == "intersect" || f == "complement") {
      Shape s;
      s.kind = f == "union" ? Shape::Kind::union_ : f == "intersect" ? Shape::Kind::intersect : Shape::Kind::complement;
      if (f == "complement") need(1, 1);
      else if (e.args.empty()) unreachable("a call with the wrong number of arguments");
      for (auto& a : e.args) s.kids.push_back(shape_of(a));
      s.span = e.span;
      return shape_val(std::move(s));
    }
    if (auto it = fns_.find(f); it != fns_.end()) {
      const ast::Param& p = *it->second;
      if (e.args.size() != p.params.size())
        unreachable("a call with the wrong number of arguments");
      std::map<std::string, Val> bind;
      for (std::size_t i = 0; i < p.params.size(); ++i) bind[p.params[i]] = eval(e.args[i]);
      locals_.push_back(std::move(bind));
      Val v = eval(p.value);
      locals_.pop_back();
      if (v.kind == Val::Kind::scalar) v.s = Expr::named(fmt::format("{}({})", f, to_string(arg(0))), v.s, e.span);
      return v;
    }
    unreachable("an unknown function");
  }

  std::size_t dims() const { return m_.system.dims(); }
  void check_dims(std::size_t n, SourceSpan span) {
    if (n > dims() || n == 0)
      fatal(span, say<msg::shape_dimension_system_state>(n, n == 1 ? "" : "s", dims(),
                              dims() == 1 ? "" : "s"));
  }

  Expr x(std::size_t i) const { return Expr::state(i, m_.system.states[i].name); }

  /// Signed distance to the shape, positive inside (on the first k state axes).
  Expr sdf(const Shape& s) {
    switch (s.kind) {
      case Shape::Kind::box: {
        std::vector<Expr> out, ins;
        for (std::size_t i = 0; i < s.a.size(); ++i) {
          Expr ei = max(s.a[i] - x(i), x(i) - s.b[i]);  // > 0 outside along axis i
          out.push_back(max(ei, Expr::number(0)));
          ins.push_back(ei);
        }
        Expr outside = Expr::nary(Op::norm, out);
        return -(outside + min(max(ins), Expr::number(0)));
      }
      case Shape::Kind::ball: {
        std::vector<Expr> d;
        for (std::size_t i = 0; i < s.a.size(); ++i) d.push_back(x(i) - s.a[i]);
        return s.r - Expr::nary(Op::norm, d);
      }
      case Shape::Kind::halfspace: {
        // inside: normal . x <= offset
        Expr dot = Expr::number(0);
        std::vector<Expr> nn;
        for (std::size_t i = 0; i < s.a.size(); ++i) {
          dot = dot + s.a[i] * x(i);
          nn.push_back(s.a[i]);
        }
        return (s.r - dot) / Expr::nary(Op::norm, nn);
      }
      case Shape::Kind::polygon: return Expr::polygon_sdf({0, 1}, s.vertices, s.span);
      case Shape::Kind::union_:
      case Shape::Kind::intersect: {
        std::vector<Expr> ks;
        for (auto& k : s.kids) ks.push_back(sdf(k));
        return Expr::nary(s.kind == Shape::Kind::union_ ? Op::max : Op::min, ks, s.span);
      }
      case Shape::Kind::complement: return -sdf(s.kids[0]);
    }
    return Expr::number(0);
  }

  // ---- formulas ----------------------------------------------------------

  Interval interval(const ast::Interval& i) {
    Interval r;
    r.lo = constant(i.lo);
    r.hi = constant(i.hi);
    r.span = i.span;
    if (!(r.lo >= 0 && r.lo <= r.hi && std::isfinite(r.hi)))
      unreachable("an interval outside 0 <= a <= b < inf");
    return r;
  }

  /// NNF: `neg` says whether the formula sits under an odd number of negations.
  Formula formula(const ast::Formula& f, bool neg) {
    using K = ast::Formula::Kind;
    auto sub = [&](std::size_t i, bool n) { return formula(f.args.at(i), n); };
    switch (f.kind) {
      case K::atom: {
        Expr e = scalar(eval(f.atom), f.atom.span);
        auto d = deps(e);
        if (d.control || d.disturbance) unreachable("a predicate of an input");
        return formula::pred(neg ? Expr::unary(Op::neg, e, f.span) : e, f.span);
      }
      case K::constant: return formula::constant(f.value != neg, f.span);
      case K::not_: return sub(0, !neg);
      case K::and_:
      case K::or_: {
        std::vector<Formula> xs{sub(0, neg), sub(1, neg)};
        bool conj = (f.kind == K::and_) != neg;
        return conj ? formula::conj(xs, f.span) : formula::disj(xs, f.span);
      }
      case K::implies: {
        // a -> b = !a | b;  !(a -> b) = a & !b
        std::vector<Formula> xs{sub(0, !neg), sub(1, neg)};
        return neg ? formula::conj(xs, f.span) : formula::disj(xs, f.span);
      }
      case K::until:
      case K::release: {
        Interval i = interval(f.interval);
        bool until = (f.kind == K::until) != neg;
        return until ? formula::until(sub(0, neg), sub(1, neg), i, f.span, f.op_span)
                     : formula::release(sub(0, neg), sub(1, neg), i, f.span, f.op_span);
      }
      case K::eventually:
      case K::always: {
        Interval i = interval(f.interval);
        bool ev = (f.kind == K::eventually) != neg;
        return ev ? formula::eventually(sub(0, neg), i, f.span, f.op_span)
                  : formula::always(sub(0, neg), i, f.span, f.op_span);
      }
    }
    unreachable("a formula of no known kind");
  }
};

}  // namespace

Model build_model(const ast::SpecFile& file) { return ModelBuilder(file).run(); }

}  // namespace hjc
