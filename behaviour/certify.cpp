#include "behaviour/certify.hpp"

#include "runtime/parallel.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace hjc {

namespace {

/// splitmix64 of (seed, index): independent, reproducible streams per sample.
std::uint64_t mix(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + index + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double unit(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

struct SampleResult {
  std::vector<double> state;
  double value = 0.0;
  double margin = 0.0;  // the options' margin, or the error estimate at the state
  double worst = 0.0;  // robustness under the worst case
  std::vector<std::pair<std::string, double>> traces;  // every (disturbance, robustness)
  std::string error;   // a failure of this sample (reported, not fatal)
};

SampleResult run_sample(const PlanController& controller, const std::function<double(const Trace&)>& robustness,
                        const CertifyOptions& o, std::size_t index) {
  const auto& axes = controller.solution().axes();
  SampleResult r;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const double u = unit(mix(o.seed, index * 64 + k));
    r.state.push_back(axes[k].lo + u * (axes[k].hi - axes[k].lo));  // [lo, hi): periodic axes too
  }
  r.value = controller.solution().value(r.state, 0.0);
  r.margin = o.error_margin ? controller.solution().error(r.state, 0.0) : o.margin;
  SimulationOptions so;
  so.dt = o.dt;
  for (std::size_t j = 0; j <= o.random_disturbances; ++j) {
    if (j == 0) {
      so.disturbance.kind = DisturbancePolicy::Kind::worst;
    } else {
      so.disturbance.kind = DisturbancePolicy::Kind::random;
      so.disturbance.seed = mix(o.seed ^ 0xD15EA5Eull, index * 64 + j);
    }
    const double rob = robustness(simulate(controller, r.state, so).trace);
    if (j == 0) r.worst = rob;
    r.traces.emplace_back(so.disturbance.describe(), rob);
  }
  return r;
}

/// The samples' verdicts counted into `c`: V > margin satisfied under every
/// disturbance, V < -margin falsified by the worst case, the rest the
/// counterexamples, the worst contradictions first, `keep` of them.
void tally(const std::vector<std::optional<SampleResult>>& results, const CertifyOptions& o, Certificate& c) {
  for (const auto& r : results) {
    if (!r) continue;
    ++c.samples;
    c.traces += r->traces.size();
    if (r->value > r->margin) {
      ++c.positive;
      bool all = true;
      for (const auto& [dist, rob] : r->traces)
        if (!(rob > 0.0)) {
          all = false;
          c.counterexamples.push_back({r->state, r->value, r->margin, dist, rob, true});
        }
      c.satisfied += all;
    } else if (r->value < -r->margin) {
      ++c.negative;
      if (r->worst < 0.0)
        ++c.falsified;
      else
        c.counterexamples.push_back({r->state, r->value, r->margin, "worst", r->worst, false});
    } else {
      ++c.uncertain;
    }
  }
  std::stable_sort(c.counterexamples.begin(), c.counterexamples.end(), [](const auto& a, const auto& b) {
    if (a.claimed_satisfiable != b.claimed_satisfiable) return a.claimed_satisfiable;
    // The worst contradiction first: the lowest robustness for V > margin,
    // the highest for V < -margin.
    return a.claimed_satisfiable ? a.robustness < b.robustness : a.robustness > b.robustness;
  });
  if (c.counterexamples.size() > o.keep) c.counterexamples.resize(o.keep);
}

}  // namespace

std::string count_problem(std::size_t samples, std::size_t random, std::string_view samples_name,
                          std::string_view random_name) {
  if (samples > kMaxCertifySamples)
    return fmt::format(
        "{}: {} is more than the {} samples one run keeps (each sample's result is held until the tally); run it "
        "in parts with other seeds",
        samples_name, samples, kMaxCertifySamples);
  if (random > kMaxRandomDisturbances)
    return fmt::format(
        "{}: {} is more than the {} random disturbances per sample certify runs (each is one more closed-loop "
        "simulation)",
        random_name, random, kMaxRandomDisturbances);
  return {};
}

Certificate certify(const PlanController& controller, const std::function<double(const Trace&)>& robustness,
                    const CertifyOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  // The solution's lazy parts are built here, before the threads share it.
  (void)controller.solution().dynamics();
  (void)controller.solution().model();
  if (o.error_margin && !controller.solution().has_error_estimate())
    throw std::invalid_argument("certify: the error estimate as the margin needs a file compiled with --error-estimate");
  if (auto why = count_problem(o.samples, o.random_disturbances, "certify: samples", "certify: random");
      !why.empty())
    throw std::invalid_argument(why);
  if (o.threads > 0)
    if (auto why = rt::thread_count_problem(o.threads, "certify: threads"); !why.empty())
      throw std::invalid_argument(why);
  const double dt = o.dt > 0.0 ? o.dt : cfl_step(controller);
  CertifyOptions opts = o;
  opts.dt = dt;

  std::vector<std::optional<SampleResult>> results(o.samples);
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::condition_variable cv;
  std::exception_ptr failure;
  unsigned n_threads = o.threads > 0 ? static_cast<unsigned>(o.threads) : std::max(1u, std::thread::hardware_concurrency());
  n_threads = static_cast<unsigned>(std::min<std::size_t>(n_threads, std::max<std::size_t>(o.samples, 1)));
  auto worker = [&] {
    for (;;) {
      if (stop.load()) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= o.samples) return;
      try {
        results[i] = run_sample(controller, robustness, opts, i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!failure) failure = std::current_exception();
        stop = true;
      }
      done.fetch_add(1);
      cv.notify_one();
    }
  };
  std::vector<std::thread> pool;
  try {
    for (unsigned k = 0; k < n_threads; ++k) pool.emplace_back(worker);
  } catch (const std::system_error& e) {  // the machine refused a thread: stop the ones started, then say so
    stop = true;
    for (auto& th : pool) th.join();
    throw std::runtime_error(fmt::format(
        "could not start thread {} of {} ({}): the machine refused it; ask for fewer threads (--threads)",
        pool.size() + 1, n_threads, e.what()));
  }
  // The calling thread reports progress and asks whether to stop.
  Certificate c;
  for (;;) {
    std::unique_lock<std::mutex> lock(mu);
    cv.wait_for(lock, std::chrono::milliseconds(100));
    lock.unlock();
    const std::size_t d = done.load();
    if (o.progress) o.progress(d, o.samples);
    if (o.stop_requested && o.stop_requested()) {
      stop = true;
      c.stopped = true;
    }
    if (d >= o.samples || stop.load()) break;
  }
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);

  tally(results, o, c);
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return c;
}

}  // namespace hjc
