#pragma once
// Slabs and halos over a thread pool.
//
// The grid is cut along axis 0 into slabs of whole (d-1)-dimensional layers.
// A slab OWNS the layers [begin, end) of axis 0: a kernel run on it writes
// only there. It READS the halo [begin - 3, end + 3) (wrapped around on a
// periodic axis 0, clipped and extrapolated at a non-periodic end): the
// stencil width kGhostWidth. With shared memory the halo is read in place;
// a distributed run gives each rank its slabs and exchanges the halo layers
// before each Runge-Kutta stage (the only data dependence between slabs).
//
// Per-node results never depend on the partition, and the reductions the
// solver makes over slabs (max, logical or) are exact, so any thread count
// gives bitwise-identical values.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace hjc::rt {

struct Slab {
  std::size_t begin = 0, end = 0;           ///< owned layers of axis 0
  std::size_t halo_lo = 0, halo_hi = 0;     ///< halo layers read below begin / above end
};

/// Splits n0 layers into at most `parts` slabs of near-equal size (>= 1 layer each).
std::vector<Slab> make_slabs(std::size_t n0, std::size_t parts, std::size_t halo);

/// The slabs moved toward equal cost: `cost[i]` is what slab i took (any
/// unit), taken as spread evenly over its layers; the new boundaries put
/// about the same cost in every slab, moved half the way from the old ones
/// (timings are noisy), each slab keeping at least one layer. The same slabs
/// when the costs are all zero or there is one slab.
std::vector<Slab> balance_slabs(const std::vector<Slab>& slabs, const std::vector<double>& cost);

/// The most threads a pool (or any other part of hjc) starts: a count past
/// it is a mistake (a typo, a count of nodes), not a machine. The values
/// never depend on the count, so nothing is lost by refusing one.
inline constexpr std::size_t kMaxThreads = 1024;

/// Why `threads` cannot be started: empty when 1 <= threads <= kMaxThreads.
/// `what` names the setting the message starts with ("threads: ..."; empty:
/// none, for a caller that names it itself).
std::string thread_count_problem(long long threads, std::string_view what);

/// A fixed set of worker threads running one batch of tasks at a time.
/// run(k, f) calls f(task, worker) for task = 0..k-1, spread over the
/// workers (the calling thread is worker 0) and returns when all are done.
///
/// A time step runs several batches of a fraction of a millisecond each (a
/// 201^2 RK stage takes about 0.1 ms on two threads), so a sleeping worker's
/// wake-up (tens of microseconds through a condition variable) would cost a
/// large share of it. Workers and the caller therefore spin on an atomic
/// generation counter for a short while (kSpinMicroseconds, yielding the
/// core after kPureSpinMicroseconds so that an oversubscribed machine runs
/// the thread being waited for) before they block on it (std::atomic::wait,
/// a futex on Linux): back-to-back batches never sleep, an idle pool costs
/// nothing. Spins that end in blocking shorten the next ones (down to
/// kMinSpinMicroseconds), so a machine with more runnable threads than
/// cores gets about the blocking pool's behaviour. The environment variable
/// HJC_SPIN_MICROSECONDS replaces kSpinMicroseconds (0: never spin), for
/// benchmarks that measure what spinning buys on a given machine.
///
/// The constructor throws std::invalid_argument for more than kMaxThreads,
/// and std::runtime_error (having joined the workers it started) when the
/// machine refuses a thread.
class ThreadPool {
 public:
  explicit ThreadPool(std::size_t threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  std::size_t size() const { return workers_.size() + 1; }
  void run(std::size_t tasks, const std::function<void(std::size_t task, std::size_t worker)>& f);

  /// How long a waiting thread spins before it blocks, and for how much of
  /// that it does not yield its core.
  static constexpr int kSpinMicroseconds = 200;
  static constexpr int kPureSpinMicroseconds = 20;
  static constexpr int kMinSpinMicroseconds = 2;

 private:
  void loop(std::size_t worker);
  void work(std::size_t worker);
  template <class Pred>
  bool spin(Pred pred);

  std::vector<std::thread> workers_;
  const std::function<void(std::size_t, std::size_t)>* job_ = nullptr;  // published by generation_
  std::size_t tasks_ = 0;                                                // published by generation_
  std::atomic<std::uint32_t> generation_{0};  // bumped once per batch (and to stop)
  std::atomic<std::uint32_t> busy_{0};        // workers still in the current batch
  static constexpr std::size_t kClaimable = 64;  // tasks handed out by claim bits (work())
  std::atomic<std::uint64_t> claimed_{0};        // claim bits of tasks 0..kClaimable-1
  std::atomic<std::size_t> next_{0};             // next task beyond them to hand out
  std::atomic<bool> stop_{false};
  int max_spin_us_ = kSpinMicroseconds;          // kSpinMicroseconds, or HJC_SPIN_MICROSECONDS
  std::atomic<int> spin_us_{kSpinMicroseconds};  // the current spin length (adaptive, see spin())
};

/// The pool a solver lends to the callback it is running (a snapshot sink):
/// while the callback runs on the solver's calling thread, the pool's
/// workers wait for the next step, and work the callback does may be run on
/// them (ThreadPool::run from that same thread) instead of on threads of its
/// own, which would contend with the waiting ones for the cores. Null on
/// any other thread, or outside such a callback.
ThreadPool* lent_pool() noexcept;

/// Lends `pool` to what runs on this thread while it lives (lent_pool()).
class LendPool {
 public:
  explicit LendPool(ThreadPool* pool) noexcept;
  ~LendPool();
  LendPool(const LendPool&) = delete;
  LendPool& operator=(const LendPool&) = delete;

 private:
  ThreadPool* previous_;
};

}  // namespace hjc::rt
