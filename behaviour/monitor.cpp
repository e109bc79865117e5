#include "behaviour/monitor.hpp"

#include "behaviour/pwl_signal.hpp"
#include "compiler/plan/planner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

namespace hjc {

namespace {

/// The window ends one node asks its children for are at most this many
/// instants; past it (a deeply nested formula) the children get none, and
/// their predicates are evaluated at the sample times and their range ends
/// alone (docs/monitor.md).
constexpr std::size_t kMaxQueries = std::size_t{1} << 16;

/// The robustness signal of a subformula over the range a parent needs: a
/// finite piecewise-linear signal, or the constant +inf / -inf (true, false,
/// and what they make of an operator).
struct Rob {
  int infinite = 0;  // +1, -1, or 0: `signal`
  pwl::Signal signal;
};

Rob infinite(int sign) { return Rob{sign, {}}; }
Rob finite(pwl::Signal s) { return Rob{0, std::move(s)}; }

Rob negate(Rob r) {
  if (r.infinite != 0)
    r.infinite = -r.infinite;
  else
    r.signal = pwl::negate(std::move(r.signal));
  return r;
}

/// What the evaluation reads: the trace's times and the state columns.
struct Context {
  const std::vector<double>& time;
  std::vector<const std::vector<double>*> states;  // by state index; null: not used by the formula
  std::string prefix;                              // "ORIGIN: " or ""
  // A formula with an unbounded operator reads the trace to its end and, past
  // it, every predicate held at its value at the last sample (docs/monitor.md,
  // "Unbounded operators"). A bounded formula never looks past the end but by
  // rounding, and keeps the evaluation it always had there.
  bool hold = false;
};

/// s on exactly [lo, hi] (a shifted range differs from it by rounding only).
pwl::Signal fit(const pwl::Signal& s, double lo, double hi) { return pwl::restrict(s, lo, hi); }

/// {q + d : q in queries, d in offsets}, sorted and unique; none past the cap.
std::vector<double> shifted(const std::vector<double>& queries, std::initializer_list<double> offsets) {
  std::vector<double> out;
  if (queries.size() * offsets.size() > kMaxQueries) return out;
  out.reserve(queries.size() * offsets.size());
  for (double d : offsets)
    for (double q : queries) out.push_back(q + d);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

void used_states(const Expr& e, std::set<std::size_t>& out) {
  if (e->op == Op::state) out.insert(e->index);
  if (e->op == Op::polygon_sdf) out.insert(e->axes.begin(), e->axes.end());
  for (const auto& a : e->args) used_states(a, out);
  for (const auto& p : e->pieces) used_states(p.value, out);
}

void used_states(const FormulaNode& f, std::set<std::size_t>& out) {
  if (f.kind == FormulaKind::pred) used_states(f.pred, out);
  for (const auto& a : f.args) used_states(*a, out);
}

/// The predicate on [lo, hi] read from the trace (hi past its end by rounding
/// only, or not at all): exact at the evaluation points, linear between.
Rob sampled_predicate(const Context& cx, const Expr& e, double lo, double hi, const std::vector<double>& queries) {
  const auto& T = cx.time;
  std::vector<double> own{lo};
  for (auto it = std::upper_bound(T.begin(), T.end(), lo); it != T.end() && *it < hi; ++it) own.push_back(*it);
  if (hi > lo) own.push_back(hi);
  std::vector<double> points;
  points.reserve(own.size() + queries.size());
  const auto q0 = std::lower_bound(queries.begin(), queries.end(), lo);
  const auto q1 = std::upper_bound(q0, queries.end(), hi);
  std::merge(own.begin(), own.end(), q0, q1, std::back_inserter(points));
  points.erase(std::unique(points.begin(), points.end()), points.end());

  std::vector<double> x(cx.states.size(), std::numeric_limits<double>::quiet_NaN());
  pwl::Signal s;
  s.t.reserve(points.size());
  s.v.reserve(points.size());
  const std::size_t n = T.size();
  std::size_t j = 0;  // T[j] <= tau < T[j + 1], or j = n - 1
  for (double at : points) {
    const double tau = std::clamp(at, T.front(), T.back());  // beyond the ends by rounding only
    while (j + 1 < n && T[j + 1] <= tau) ++j;
    const double f = j + 1 < n ? (tau - T[j]) / (T[j + 1] - T[j]) : 0.0;
    for (std::size_t i = 0; i < cx.states.size(); ++i) {
      if (!cx.states[i]) continue;
      const auto& col = *cx.states[i];
      x[i] = f == 0.0 ? col[j] : col[j] + f * (col[j + 1] - col[j]);
    }
    const double v = evaluate(e, x, at);
    if (!std::isfinite(v))
      throw TraceError(fmt::format("{}the predicate `{}` is {} at t = {}", cx.prefix, to_string(e),
                                   std::isnan(v) ? "not a number" : v > 0 ? "+inf" : "-inf", at));
    s.t.push_back(at);
    s.v.push_back(v);
  }
  return finite(pwl::simplify(std::move(s)));
}

/// The predicate's robustness on [lo, hi]: its exact value at the sample
/// times inside, at lo, at hi and at the queried instants, linear between;
/// with cx.hold, past the trace's end the value at the last sample.
Rob predicate(const Context& cx, const Expr& e, double lo, double hi, const std::vector<double>& queries) {
  if (auto c = e.constant()) {
    if (std::isnan(*c)) throw TraceError(fmt::format("{}the predicate `{}` is not a number", cx.prefix, to_string(e)));
    if (std::isinf(*c)) return infinite(*c > 0 ? 1 : -1);
    return finite(pwl::constant(*c, lo, hi));
  }
  const double end = cx.time.back();
  if (!cx.hold || hi <= end) return sampled_predicate(cx, e, lo, hi, queries);
  // held: a predicate of t keeps its value at the end too, so that every
  // subformula is constant past the end (what `unbounded_width` relies on)
  pwl::Signal s = sampled_predicate(cx, e, std::min(lo, end), end, queries).signal;
  const double last = s.v.back();
  if (lo >= end) return finite(pwl::constant(last, lo, hi));
  s.t.push_back(hi);
  s.v.push_back(last);
  return finite(std::move(s));
}

Rob combine(Rob acc, Rob r, bool conj) {
  const int absorbing = conj ? -1 : 1;
  if (acc.infinite == absorbing || r.infinite == absorbing) return infinite(absorbing);
  if (acc.infinite != 0) return r;  // the neutral element
  if (r.infinite != 0) return acc;
  acc.signal = conj ? pwl::minimum(acc.signal, r.signal) : pwl::maximum(acc.signal, r.signal);
  return acc;
}

/// phi U[a,b] psi on [lo, hi], phi given on [lo, hi + b] and psi on [lo + a, hi + b]:
///   min( G[0,a] phi, F[a,b] psi, (phi U psi)(t + a) ),
/// the last the untimed until to the end of the range (docs/monitor.md shows
/// why the three agree with the definition).
Rob until(const Rob& phi, const Rob& psi, double a, double b, double lo, double hi) {
  if (phi.infinite < 0 || psi.infinite < 0) return infinite(-1);
  if (phi.infinite > 0 && psi.infinite > 0) return infinite(1);
  if (psi.infinite > 0)  // sup over s of inf over [t, s] of phi: s = t + a
    return finite(fit(pwl::window_min(pwl::restrict(phi.signal, lo, hi + a), a), lo, hi));
  pwl::Signal eventually = fit(pwl::shift(pwl::window_max(psi.signal, b - a), a), lo, hi);
  if (phi.infinite > 0) return finite(std::move(eventually));
  pwl::Signal always = fit(pwl::window_min(pwl::restrict(phi.signal, lo, hi + a), a), lo, hi);
  pwl::Signal to_end = pwl::until_to_end(pwl::restrict(phi.signal, lo + a, hi + b), psi.signal);
  pwl::Signal later = fit(pwl::shift(pwl::restrict(to_end, lo + a, hi + a), a), lo, hi);
  return finite(pwl::minimum(pwl::minimum(always, eventually), later));
}

/// The width b an unbounded window [t + a, inf) is taken with on [lo, hi]:
/// with cx.hold every subformula is constant past the trace's end E (each
/// predicate is held there, and a window that starts past E sees only held
/// values), so the window [t + a, t + b] with t + b >= max(t + a, E) for
/// every t in [lo, hi] has the sup / inf of the whole [t + a, inf).
double unbounded_width(const Context& cx, double a, double lo) { return std::max(a, cx.time.back() - lo); }

/// The instants an operator taken at the `queries` asks its operand for: the
/// window ends q + d (an unbounded window's far end is not an instant of its
/// own: it is the trace's end, a sample time, or a held constant past it).
std::vector<double> window_ends(const FormulaNode& f, const std::vector<double>& queries,
                                std::initializer_list<double> bounded, std::initializer_list<double> unbounded) {
  return shifted(queries, f.interval.unbounded() ? unbounded : bounded);
}

/// The robustness of f on [lo, hi], exact at the instants `queries` asks for.
Rob eval(const Context& cx, const FormulaNode& f, double lo, double hi, const std::vector<double>& queries) {
  using K = FormulaKind;
  const double a = f.interval.lo;
  const double b = f.interval.unbounded() ? unbounded_width(cx, a, lo) : f.interval.hi;
  switch (f.kind) {
    case K::constant:
      return infinite(f.value ? 1 : -1);
    case K::pred:
      return predicate(cx, f.pred, lo, hi, queries);
    case K::and_:
    case K::or_: {
      const bool conj = f.kind == K::and_;
      Rob acc = infinite(conj ? 1 : -1);
      for (const auto& arg : f.args) acc = combine(std::move(acc), eval(cx, *arg, lo, hi, queries), conj);
      return acc;
    }
    case K::eventually:
    case K::always: {
      Rob body = eval(cx, *f.args.at(0), lo + a, hi + b, window_ends(f, queries, {a, b}, {a}));
      if (body.infinite != 0) return body;
      auto window = f.kind == K::eventually ? pwl::window_max(body.signal, b - a) : pwl::window_min(body.signal, b - a);
      return finite(fit(pwl::shift(std::move(window), a), lo, hi));
    }
    case K::until:
    case K::release: {
      Rob left = eval(cx, *f.args.at(0), lo, hi + b, window_ends(f, queries, {0.0, a, b}, {0.0, a}));
      Rob right = eval(cx, *f.args.at(1), lo + a, hi + b, window_ends(f, queries, {a, b}, {a}));
      if (f.kind == K::until) return until(left, right, a, b, lo, hi);
      // a R b = !(!a U !b)
      return negate(until(negate(std::move(left)), negate(std::move(right)), a, b, lo, hi));
    }
  }
  throw std::logic_error("robustness: unknown formula kind");
}

/// How far past t the trace must reach: horizon(f) with every unbounded
/// operator counted as 0, for it (and all below it) reads the trace to its end
/// and the last sample held past it. For a bounded formula this is horizon(f)
/// itself (the same sums, in the same order), so its check is unchanged.
double covered_horizon(const FormulaNode& f) {
  double h = 0;
  for (const auto& a : f.args) h = std::max(h, covered_horizon(*a));
  switch (f.kind) {
    case FormulaKind::until:
    case FormulaKind::release:
    case FormulaKind::eventually:
    case FormulaKind::always:
      return f.interval.unbounded() ? 0.0 : f.interval.hi + h;
    default:
      return h;
  }
}

}  // namespace

bool has_unbounded(const Formula& f) {
  if (f->interval.unbounded()) return true;
  return std::any_of(f->args.begin(), f->args.end(), [](const Formula& a) { return has_unbounded(a); });
}

std::vector<std::string> state_names(const System& system) {
  std::vector<std::string> out;
  out.reserve(system.states.size());
  for (const auto& s : system.states) out.push_back(s.name);
  return out;
}

double robustness(const Formula& f, const std::vector<std::string>& state_names, const Trace& trace, double t) {
  const std::string prefix = trace.origin.empty() ? std::string() : trace.origin + ": ";
  if (trace.samples() == 0) throw TraceError(prefix + "the trace has no samples");
  if (!std::isfinite(t)) throw TraceError(fmt::format("{}monitoring time t = {} is not a finite number", prefix, t));
  Context cx{trace.time(), std::vector<const std::vector<double>*>(state_names.size(), nullptr), prefix, false};
  std::set<std::size_t> used;
  used_states(*f, used);
  for (std::size_t i : used) {
    if (i >= state_names.size())
      throw std::invalid_argument(
          fmt::format("robustness: the formula uses state {} but {} state names are given", i, state_names.size()));
    cx.states[i] = &trace.column(state_names[i]);
  }
  // horizon(f) is +inf for a formula with an unbounded operator: those read
  // the trace to its end whatever its length, and only the bounded windows
  // outside them must be covered
  cx.hold = has_unbounded(f);
  const double first = cx.time.front(), last = cx.time.back(), h = covered_horizon(*f);
  const double tol = 1e-9 * std::max({1.0, std::abs(first), std::abs(last), std::abs(t) + h});
  if (t < first - tol)
    throw TraceError(fmt::format("{}the trace starts at t = {}, after t = {} where the spec is evaluated", prefix,
                                 first, t));
  if (t + h > last + tol)
    throw TraceError(fmt::format("{}the trace ends at t = {} but the spec looks at it until t = {} (its horizon {} "
                                 "from t = {}{})",
                                 prefix, last, t + h, h, t,
                                 cx.hold ? "; its unbounded operators read the trace to its end" : ""));
  const Rob r = eval(cx, *f, t, t, {t});
  if (r.infinite != 0) return r.infinite * kInfinity;
  return pwl::value_at(r.signal, t);
}

double robustness(const Model& model, const std::string& spec, const Trace& trace, double t) {
  return robustness(spec_named(model, spec).formula, state_names(model.system), trace, t);
}

}  // namespace hjc
