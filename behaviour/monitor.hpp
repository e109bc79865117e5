#pragma once
// The STL robustness monitor: the quantitative semantics of a spec on a
// sampled trace, in dense time (docs/monitor.md).
//
//   hjc::Trace tr = hjc::read_trace_csv("run.csv");
//   double r = hjc::robustness(model, "reach", tr);   // > 0: satisfied
//
// The trace's state columns (by the System's state names) are linearly
// interpolated between samples. Each predicate is evaluated exactly at the
// sample times and at every time an interval end asks for (t + a and t + b of
// each window, through every level of nesting), and its robustness signal is
// the linear interpolation of those values; every operator is then computed
// exactly on those piecewise-linear signals (behaviour/pwl_signal.hpp). For a
// predicate linear in the state and t, that is the exact robustness of the
// interpolated trace at every instant.
//
// An unbounded operator (`F[a, inf)`, `G[a, inf)`, `U[a, inf)`, `R[a, inf)`)
// is taken on the finite trace: its window [t + a, inf) runs to the end of the
// trace, and past the end every predicate keeps its value at the last sample
// (the trace stays in its last state), so a window that starts after the end
// sees that last value.
//
// Cost: linear in the samples inside the formula's horizon (for an unbounded
// operator, to the end of the trace) times the formula's size (plus the
// window-end points); no state is kept between calls.

#include "behaviour/trace.hpp"
#include "compiler/model/model.hpp"

#include <string>
#include <vector>

namespace hjc {

/// The robustness of `f` (NNF, as build_model() makes it) at time `t` on
/// `trace`, whose columns hold the states named `state_names` (the System's
/// states, in order; only the states the predicates use need a column). The
/// value of `true` is +inf, of `false` -inf.
/// Throws TraceError for an empty trace, a missing state column (naming it
/// and the columns there are), a trace that starts after t or ends before
/// t + horizon(f) (naming both times; an unbounded operator counts as 0
/// there, the windows below it included: it reads the trace to its end), and
/// a predicate that is not a finite number at an evaluation point (naming the
/// predicate and the time).
double robustness(const Formula& f, const std::vector<std::string>& state_names, const Trace& trace,
                  double t = 0.0);

/// The robustness of spec `spec` of `model` (throws std::invalid_argument for
/// an unknown spec, naming the specs there are; TraceError as above).
double robustness(const Model& model, const std::string& spec, const Trace& trace, double t = 0.0);

/// Whether f has an unbounded operator ([a, inf)): its robustness on a trace
/// is then the finite-trace robustness of docs/monitor.md, every unbounded
/// window cut at the trace's end with its last sample held past it.
bool has_unbounded(const Formula& f);

/// The names of the system's states, in order (the trace columns monitoring reads).
std::vector<std::string> state_names(const System& system);

}  // namespace hjc
