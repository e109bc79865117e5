#pragma once
// Monte-Carlo certification of a compiled value against the spec it came
// from: does V > 0 mean "guaranteed", and V < 0 "the disturbance can make it
// fail"? (docs/simulate.md, "Certification".)
//
// Initial states are drawn uniformly on the grid's box. From each, the closed
// loop (simulate.hpp) runs under the worst-case disturbance and under K
// random ones, and the spec's robustness is monitored on every trace. States
// with V > margin count as satisfied when every trace satisfies the spec;
// states with V < -margin count as falsified when the worst-case trace
// violates it. The draws depend on the seed and the sample's index only, so
// the result is the same for any number of threads. With `error_margin` the
// margin of each state is the error estimate e(x0) of its value (a file
// compiled with --error-estimate): |V| <= e is uncertain at the grid's
// resolution and counted apart.

#include "behaviour/simulate.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace hjc {

/// The most samples one run keeps (each keeps its state and its traces'
/// robustness until the tally), and the most random disturbances per sample
/// (each is one more closed-loop simulation); past them certify() throws
/// std::invalid_argument.
inline constexpr std::size_t kMaxCertifySamples = 10'000'000;
inline constexpr std::size_t kMaxRandomDisturbances = 10'000;
/// Why `samples` or `random` is past its limit (empty when neither is),
/// naming the settings as `samples_name` and `random_name` ("--samples").
std::string count_problem(std::size_t samples, std::size_t random, std::string_view samples_name,
                          std::string_view random_name);

struct CertifyOptions {
  std::size_t samples = 200;
  double margin = 0.0;        ///< |V| <= margin: not counted either way
  /// The margin of each state is the solution's error estimate there
  /// (Solution::error; `margin` is then unused). Needs a solution with one.
  bool error_margin = false;
  std::uint64_t seed = 1;
  std::size_t random_disturbances = 3;  ///< K
  double dt = 0.0;            ///< 0: the CFL step (simulate.hpp)
  int threads = 0;            ///< 0: every hardware thread
  std::size_t keep = 10;      ///< counterexamples listed
  /// Called as samples finish (done, total), from the calling thread.
  std::function<void(std::size_t, std::size_t)> progress;
  /// Asked between samples; true stops early (the report covers what ran).
  std::function<bool()> stop_requested;
};

/// One trace that contradicts the value's claim.
struct Counterexample {
  std::vector<double> state;
  double value = 0.0;        ///< V(x0, 0)
  double margin = 0.0;       ///< the margin at x0 (the error estimate e(x0) with error_margin)
  std::string disturbance;   ///< "worst" or "random:SEED"
  double robustness = 0.0;
  bool claimed_satisfiable = true;  ///< V > margin but a trace violates (else V < -margin and the worst case satisfies)
};

struct Certificate {
  std::size_t samples = 0;                 ///< run (fewer when stopped)
  std::size_t positive = 0, satisfied = 0; ///< V > margin; of those, every trace satisfied
  std::size_t negative = 0, falsified = 0; ///< V < -margin; of those, the worst case violated
  std::size_t uncertain = 0;               ///< |V| <= margin: not counted either way
  std::size_t traces = 0;
  std::vector<Counterexample> counterexamples;  ///< the worst first: violations of V > margin, then the rest
  double seconds = 0.0;
  bool stopped = false;
};

/// Certifies `controller`'s solution; `robustness` monitors a trace (the
/// spec's robustness at t = 0, behaviour/monitor.hpp).
Certificate certify(const PlanController& controller, const std::function<double(const Trace&)>& robustness,
                    const CertifyOptions& options = {});

}  // namespace hjc
