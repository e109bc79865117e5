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

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hjc::rt {

struct Slab {
  std::size_t begin = 0, end = 0;           ///< owned layers of axis 0
  std::size_t halo_lo = 0, halo_hi = 0;     ///< halo layers read below begin / above end
};

/// Splits n0 layers into at most `parts` slabs of near-equal size (>= 1 layer each).
std::vector<Slab> make_slabs(std::size_t n0, std::size_t parts, std::size_t halo);

/// A fixed set of worker threads running one batch of tasks at a time.
/// run(k, f) calls f(task, worker) for task = 0..k-1, spread over the
/// workers (the calling thread is worker 0) and returns when all are done.
class ThreadPool {
 public:
  explicit ThreadPool(std::size_t threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  std::size_t size() const { return workers_.size() + 1; }
  void run(std::size_t tasks, const std::function<void(std::size_t task, std::size_t worker)>& f);

 private:
  void loop(std::size_t worker);

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(std::size_t, std::size_t)>* job_ = nullptr;
  std::size_t tasks_ = 0, next_ = 0, active_ = 0;
  std::size_t generation_ = 0;
  bool stop_ = false;
};

}  // namespace hjc::rt
