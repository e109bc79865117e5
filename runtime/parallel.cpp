#include "runtime/parallel.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <system_error>

#include <sched.h>

namespace hjc::rt {

std::vector<Slab> make_slabs(std::size_t n0, std::size_t parts, std::size_t halo) {
  parts = std::max<std::size_t>(1, std::min(parts, n0));
  std::vector<Slab> slabs;
  slabs.reserve(parts);
  for (std::size_t k = 0; k < parts; ++k) {
    Slab s;
    s.begin = n0 * k / parts;
    s.end = n0 * (k + 1) / parts;
    s.halo_lo = halo;
    s.halo_hi = halo;
    slabs.push_back(s);
  }
  return slabs;
}

std::vector<Slab> balance_slabs(const std::vector<Slab>& slabs, const std::vector<double>& cost) {
  const std::size_t n = slabs.size();
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) total += cost[i] > 0 ? cost[i] : 0;
  if (n < 2 || !(total > 0)) return slabs;
  // the layer (real-valued) where the cumulative cost reaches `want`
  auto layer_at = [&](double want) {
    double acc = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double c = cost[i] > 0 ? cost[i] : 0;
      const auto layers = static_cast<double>(slabs[i].end - slabs[i].begin);
      if (acc + c >= want && c > 0) return static_cast<double>(slabs[i].begin) + layers * (want - acc) / c;
      acc += c;
    }
    return static_cast<double>(slabs.back().end);
  };
  std::vector<Slab> out = slabs;
  for (std::size_t k = 1; k < n; ++k) {
    const double target = layer_at(total * static_cast<double>(k) / static_cast<double>(n));
    const double moved = 0.5 * (static_cast<double>(slabs[k].begin) + target);
    auto b = static_cast<std::size_t>(std::llround(moved));
    b = std::clamp(b, out[k - 1].begin + 1, slabs.back().end - (n - k));  // >= 1 layer each side
    out[k - 1].end = b;
    out[k].begin = b;
  }
  return out;
}

namespace {

// Waits for pred() by spinning for up to `limit_us` microseconds: pause
// loops for the first kPureSpinMicroseconds, then sched_yield between checks
// (on a machine with more runnable threads than cores, the thread we wait
// for may need this core). Returns pred(): false means "block now".
template <class Pred>
bool spin_until(Pred pred, int limit_us) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto pure = start + std::chrono::microseconds(std::min(limit_us, ThreadPool::kPureSpinMicroseconds));
  const auto until = start + std::chrono::microseconds(limit_us);
  for (;;) {
    for (int i = 0; i < 32; ++i) {
      if (pred()) return true;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
    const auto now = Clock::now();
    if (now > until) return pred();
    if (now > pure) sched_yield();
  }
}

}  // namespace

template <class Pred>
bool ThreadPool::spin(Pred pred) {
  // Adaptive: a spin that ends in blocking halves the next spins' length (an
  // oversubscribed machine, where spinning only takes the core from the
  // thread being waited for), one that succeeds lengthens them again.
  if (max_spin_us_ == 0) return pred();
  const int limit = spin_us_.load(std::memory_order_relaxed);
  const bool ok = spin_until(pred, limit);
  const int next =
      ok ? std::min(max_spin_us_, limit + limit / 8 + 1) : std::max(std::min(kMinSpinMicroseconds, max_spin_us_), limit / 2);
  if (next != limit) spin_us_.store(next, std::memory_order_relaxed);
  return ok;
}

namespace {

// HJC_SPIN_MICROSECONDS overrides kSpinMicroseconds (0: block at once, as a
// condition variable would), for measuring what the spinning buys.
int spin_limit_from_environment() {
  const char* text = std::getenv("HJC_SPIN_MICROSECONDS");
  if (text == nullptr || *text == '\0') return ThreadPool::kSpinMicroseconds;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (*end != '\0' || v < 0 || v > 100000) return ThreadPool::kSpinMicroseconds;
  return static_cast<int>(v);
}

}  // namespace

std::string thread_count_problem(long long threads, std::string_view what) {
  const std::string prefix = what.empty() ? std::string() : fmt::format("{}: ", what);
  if (threads < 1) return fmt::format("{}{} is not a thread count (1 or more)", prefix, threads);
  if (static_cast<unsigned long long>(threads) > kMaxThreads)
    return fmt::format(
        "{}{} is more than the {} threads hjc starts (this machine has {} cores; the values do not depend on the "
        "count)",
        prefix, threads, kMaxThreads, std::max(1u, std::thread::hardware_concurrency()));
  return {};
}

ThreadPool::ThreadPool(std::size_t threads) : max_spin_us_(spin_limit_from_environment()) {
  if (threads > kMaxThreads)
    throw std::invalid_argument(thread_count_problem(
        static_cast<long long>(std::min<std::size_t>(threads, std::numeric_limits<long long>::max())), "threads"));
  spin_us_.store(max_spin_us_, std::memory_order_relaxed);
  const std::size_t extra = threads > 1 ? threads - 1 : 0;
  workers_.reserve(extra);
  try {
    for (std::size_t w = 0; w < extra; ++w) workers_.emplace_back([this, w] { loop(w + 1); });
  } catch (const std::system_error& e) {
    // the destructor does not run for a constructor that throws: stop and join the ones started here
    const std::size_t started = workers_.size();
    stop_.store(true, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    for (auto& t : workers_) t.join();
    throw std::runtime_error(fmt::format(
        "could not start thread {} of {} ({}): the machine refused it; ask for fewer threads (--threads)",
        started + 2, threads, e.what()));
  }
}

ThreadPool::~ThreadPool() {
  stop_.store(true, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::work(std::size_t worker) {
  // Each thread first takes task `worker`, its own: the same thread works on
  // the same slab batch after batch, so that slab's data stays in its core's
  // caches. Then any task nobody has claimed (a thread the machine runs late
  // has its task taken by one that is free), the first kClaimable by a claim
  // bit each, the rest by a counter.
  const std::size_t claimable = std::min(tasks_, kClaimable);
  auto claim = [this](std::size_t k) {
    const std::uint64_t bit = std::uint64_t{1} << k;
    return (claimed_.fetch_or(bit, std::memory_order_acq_rel) & bit) == 0;
  };
  if (worker < claimable && claim(worker)) (*job_)(worker, worker);
  for (std::size_t k = 0; k < claimable; ++k)
    if (k != worker && claim(k)) (*job_)(k, worker);
  for (std::size_t k = next_.fetch_add(1, std::memory_order_relaxed); k < tasks_;
       k = next_.fetch_add(1, std::memory_order_relaxed))
    (*job_)(k, worker);
}

void ThreadPool::run(std::size_t tasks, const std::function<void(std::size_t, std::size_t)>& f) {
  if (workers_.empty() || tasks <= 1) {
    for (std::size_t k = 0; k < tasks; ++k) f(k, 0);
    return;
  }
  job_ = &f;
  tasks_ = tasks;
  claimed_.store(0, std::memory_order_relaxed);
  next_.store(kClaimable, std::memory_order_relaxed);
  busy_.store(static_cast<std::uint32_t>(workers_.size()), std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);  // publishes job_, tasks_, next_, busy_
  generation_.notify_all();
  work(0);  // the calling thread works too
  // wait for the workers (each leaves the batch once no task is left)
  if (!spin([this] { return busy_.load(std::memory_order_acquire) == 0; }))
    for (std::uint32_t b = busy_.load(std::memory_order_acquire); b != 0; b = busy_.load(std::memory_order_acquire))
      busy_.wait(b, std::memory_order_acquire);
  job_ = nullptr;
}

void ThreadPool::loop(std::size_t worker) {
  std::uint32_t seen = 0;
  for (;;) {
    if (!spin([&] { return generation_.load(std::memory_order_acquire) != seen; }))
      generation_.wait(seen, std::memory_order_acquire);
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_relaxed)) return;
    work(worker);
    if (busy_.fetch_sub(1, std::memory_order_acq_rel) == 1) busy_.notify_one();
  }
}

namespace {
thread_local ThreadPool* t_lent = nullptr;
}  // namespace

ThreadPool* lent_pool() noexcept { return t_lent; }

LendPool::LendPool(ThreadPool* pool) noexcept : previous_(t_lent) { t_lent = pool; }

LendPool::~LendPool() { t_lent = previous_; }

}  // namespace hjc::rt
