// The monitor against its literal slow twin: random formulas (every operator,
// nested, as spec text through the real parser) on random unevenly sampled
// traces. The twin evaluates the definition of docs/language.md literally on
// a fine uniform time grid (every sup and inf a max / min over the grid
// points of its window, until with its running inf), which misses the true
// sup / inf by at most L * dt per temporal operator for signals of Lipschitz
// constant L; the monitor must agree within that.
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// in the formula generator, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"
#include "behaviour/monitor.hpp"
#include "behaviour/trace.hpp"
#include "compiler/build/build_model.hpp"
#include "compiler/model/model.hpp"
#include "grammar/parse.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using hjc::Formula;
using hjc::FormulaKind;

constexpr double kDt = 1.0 / 512;  // the twin's grid; interval ends and monitoring times are on it
constexpr double kInf = std::numeric_limits<double>::infinity();

long grid(double time) { return std::lround(time / kDt); }

/// The trace's state at time tau (its own interpolation, not the monitor's).
std::vector<double> state_at(const hjc::Trace& tr, double tau) {
  const auto& T = tr.time();
  auto it = std::upper_bound(T.begin(), T.end(), tau);
  std::size_t j = it == T.begin() ? 0 : static_cast<std::size_t>(it - T.begin()) - 1;
  if (j + 1 >= T.size()) j = T.size() - 2;
  const double f = std::clamp((tau - T[j]) / (T[j + 1] - T[j]), 0.0, 1.0);
  std::vector<double> x;
  for (const char* name : {"x", "y"}) {
    const auto& c = tr.column(name);
    x.push_back(c[j] + f * (c[j + 1] - c[j]));
  }
  return x;
}

/// The literal semantics on grid points lo..hi. An unbounded window [t + a,
/// inf) is taken as docs/monitor.md says: past the trace's end E every
/// predicate keeps its value at E, and the window runs to the first grid
/// point past E (later ones hold the same values).
std::vector<double> twin(const Formula& f, long lo, long hi, const hjc::Trace& tr) {
  const auto n = static_cast<std::size_t>(hi - lo + 1);
  std::vector<double> out(n);
  const double end = tr.time().back();
  const long a = grid(f->interval.lo);
  const long b = f->interval.unbounded() ? std::max(a, static_cast<long>(std::ceil(end / kDt)) + 1 - lo)
                                         : grid(f->interval.hi);
  switch (f->kind) {
    case FormulaKind::constant:
      std::fill(out.begin(), out.end(), f->value ? kInf : -kInf);
      break;
    case FormulaKind::pred:
      for (long i = lo; i <= hi; ++i) {
        const double tau = std::min(static_cast<double>(i) * kDt, end);  // held past the end
        out[static_cast<std::size_t>(i - lo)] = hjc::evaluate(f->pred, state_at(tr, tau), tau);
      }
      break;
    case FormulaKind::and_:
    case FormulaKind::or_: {
      const bool conj = f->kind == FormulaKind::and_;
      std::fill(out.begin(), out.end(), conj ? kInf : -kInf);
      for (const auto& arg : f->args) {
        auto v = twin(arg, lo, hi, tr);
        for (std::size_t k = 0; k < n; ++k) out[k] = conj ? std::min(out[k], v[k]) : std::max(out[k], v[k]);
      }
      break;
    }
    case FormulaKind::eventually:
    case FormulaKind::always: {
      const bool ev = f->kind == FormulaKind::eventually;
      auto body = twin(f->args[0], lo + a, hi + b, tr);  // body[k] is grid point lo + a + k
      for (long i = lo; i <= hi; ++i) {
        double m = ev ? -kInf : kInf;
        for (long s = i + a; s <= i + b; ++s) {
          const double v = body[static_cast<std::size_t>(s - lo - a)];
          m = ev ? std::max(m, v) : std::min(m, v);
        }
        out[static_cast<std::size_t>(i - lo)] = m;
      }
      break;
    }
    case FormulaKind::until:
    case FormulaKind::release: {
      // until: sup_s min(psi(s), inf_[t,s] phi); release: inf_s max(psi(s), sup_[t,s] phi)
      const bool u = f->kind == FormulaKind::until;
      auto phi = twin(f->args[0], lo, hi + b, tr);
      auto psi = twin(f->args[1], lo, hi + b, tr);
      for (long i = lo; i <= hi; ++i) {
        double best = u ? -kInf : kInf, run = u ? kInf : -kInf;
        for (long s = i; s <= i + b; ++s) {
          const double p = phi[static_cast<std::size_t>(s - lo)];
          run = u ? std::min(run, p) : std::max(run, p);
          if (s < i + a) continue;
          const double q = psi[static_cast<std::size_t>(s - lo)];
          best = u ? std::max(best, std::min(q, run)) : std::min(best, std::max(q, run));
        }
        out[static_cast<std::size_t>(i - lo)] = best;
      }
      break;
    }
  }
  return out;
}

std::size_t temporal_nodes(const Formula& f) {
  std::size_t n = f->kind == FormulaKind::until || f->kind == FormulaKind::release ||
                          f->kind == FormulaKind::eventually || f->kind == FormulaKind::always
                      ? 1
                      : 0;
  for (const auto& a : f->args) n += temporal_nodes(a);
  return n;
}

struct Generator {
  std::mt19937 rng;
  explicit Generator(unsigned seed) : rng(seed) {}

  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

  bool unbounded = false;  // then about one interval in three is [a, inf)

  std::string interval() {
    const int a = pick(5), b = a + pick(4);  // quarters: [0, 1] .. [1, 1.75]
    if (unbounded && pick(3) == 0) return "[" + std::to_string(a * 0.25) + ", inf)";
    return "[" + std::to_string(a * 0.25) + "," + std::to_string(b * 0.25) + "]";
  }

  std::string atom() {
    static const char* const atoms[] = {"x - 0.25", "0.5 - x", "y", "y + 0.5", "-0.25 - y", "x - 0.5 * t",
                                        "x > y",    "x < 0",   "true", "false"};
    const int k = pick(20);
    return std::string("(") + atoms[k < 16 ? k % 8 : 8 + k % 2] + ")";
  }

  std::string formula(int depth) {
    if (depth == 0 || pick(5) == 0) return atom();
    switch (pick(8)) {
      case 0: return "!" + formula(depth - 1);
      case 1: return "(" + formula(depth - 1) + " & " + formula(depth - 1) + ")";
      case 2: return "(" + formula(depth - 1) + " | " + formula(depth - 1) + ")";
      case 3: return "(" + formula(depth - 1) + " -> " + formula(depth - 1) + ")";
      case 4: return "F" + interval() + " " + formula(depth - 1);
      case 5: return "G" + interval() + " " + formula(depth - 1);
      case 6: return "(" + formula(depth - 1) + " U" + interval() + " " + formula(depth - 1) + ")";
      default: return "(" + formula(depth - 1) + " R" + interval() + " " + formula(depth - 1) + ")";
    }
  }

  /// Samples at uneven gaps in [0.3, 1] from t = 0 to past `until` (9.5: horizons reach 7); x and y in [-1, 1].
  hjc::Trace trace(double until = 9.5) {
    hjc::Trace tr({"t", "x", "y"});
    double t = 0;
    while (true) {
      tr.append({t, uniform(-1, 1), uniform(-1, 1)});
      if (t > until) break;
      t += uniform(0.3, 1.0);
    }
    return tr;
  }
};

/// The largest slope of x, y (and so of every atom above, up to 1 + 0.5 for x - 0.5 t and 2 for x > y).
double lipschitz(const hjc::Trace& tr) {
  double L = 0;
  const auto& T = tr.time();
  for (const char* name : {"x", "y"}) {
    const auto& c = tr.column(name);
    for (std::size_t j = 0; j + 1 < T.size(); ++j) L = std::max(L, std::abs(c[j + 1] - c[j]) / (T[j + 1] - T[j]));
  }
  return 2 * L + 0.5;
}

/// What compare_with_twin counted.
struct TwinCounts {
  int compared = 0, finite = 0, unbounded = 0;
};

/// `formulas` random formulas of depth `depth` from `gen`, each on a fresh
/// random trace ending at `until`, compared with the twin at t0 = 0 and 1.25.
TwinCounts compare_with_twin(Generator& gen, int formulas, int depth, double until) {
  const std::string system =
      "system s { state { x in [-1, 1] nodes 3; y in [-1, 1] nodes 3 } dynamics { x' = 0; y' = 0 } }\n";
  TwinCounts n;
  for (int k = 0; k < formulas; ++k) {
    const std::string text = gen.formula(depth);
    const hjc::Model m = hjc::build_model(hjc::parse_string(system + "spec s = " + text + "\n", "twin.stl").take());
    const hjc::Trace tr = gen.trace(until);
    const Formula& f = m.specs[0].formula;
    n.unbounded += hjc::has_unbounded(f) ? 1 : 0;
    const double tol = static_cast<double>(temporal_nodes(f)) * lipschitz(tr) * kDt + 1e-9;
    for (double t0 : {0.0, 1.25}) {
      const double want = twin(f, grid(t0), grid(t0), tr)[0];
      const double got = hjc::robustness(f, {"x", "y"}, tr, t0);
      ++n.compared;
      if (std::isinf(want)) {
        EXPECT_EQ(got, want) << text << " at t = " << t0;
        continue;
      }
      ++n.finite;
      EXPECT_NEAR(got, want, tol) << text << " at t = " << t0;
    }
  }
  return n;
}

TEST(monitor_twin, RandomFormulasOnRandomTraces) {
  Generator gen(20261217);
  const TwinCounts n = compare_with_twin(gen, 600, 4, 9.5);
  EXPECT_EQ(n.compared, 1200);
  EXPECT_GT(n.finite, 900);  // the formulas are mostly not constant
}

// Unbounded windows (about one interval in three [a, inf)) against the twin
// on traces that end past 7.5: every bounded window outside them is covered
// (depth 3, from t = 1.25: at most 1.25 + 3 * 1.75), and below them the
// windows run past the end, into the held values.
TEST(monitor_twin, UnboundedFormulasOnRandomTraces) {
  Generator gen(20260314);
  gen.unbounded = true;
  const TwinCounts n = compare_with_twin(gen, 150, 3, 6.5);
  EXPECT_EQ(n.compared, 300);
  EXPECT_GT(n.unbounded, 50);  // the generator does make them
  EXPECT_GT(n.finite, 200);
}

// The same on one hand-made trace with samples exactly on the grid: every
// predicate breakpoint is a grid point, and a spec of one window is exact.
TEST(monitor_twin, SingleWindowsAreExactOnGridAlignedTraces) {
  Generator gen(7);
  const std::string system =
      "system s { state { x in [-1, 1] nodes 3; y in [-1, 1] nodes 3 } dynamics { x' = 0; y' = 0 } }\n";
  hjc::Trace tr({"t", "x", "y"});
  for (int i = 0; i <= 16; ++i) tr.append({i * 0.5, gen.uniform(-1, 1), gen.uniform(-1, 1)});
  for (const char* spec : {"F[0.5,2] x", "G[0,1.5] y", "F[1,1] x", "G[2,3.5] (x - 0.25)"}) {
    const hjc::Model m = hjc::build_model(hjc::parse_string(system + "spec s = " + spec + "\n", "twin.stl").take());
    for (double t0 : {0.0, 0.5, 2.0}) {
      const double want = twin(m.specs[0].formula, grid(t0), grid(t0), tr)[0];
      EXPECT_NEAR(hjc::robustness(m, "s", tr, t0), want, 1e-12) << spec << " at t = " << t0;
    }
  }
}

}  // namespace
