#include "runtime/parallel.hpp"

#include <algorithm>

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

ThreadPool::ThreadPool(std::size_t threads) {
  const std::size_t extra = threads > 1 ? threads - 1 : 0;
  workers_.reserve(extra);
  for (std::size_t w = 0; w < extra; ++w) workers_.emplace_back([this, w] { loop(w + 1); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::run(std::size_t tasks, const std::function<void(std::size_t, std::size_t)>& f) {
  if (workers_.empty() || tasks <= 1) {
    for (std::size_t k = 0; k < tasks; ++k) f(k, 0);
    return;
  }
  {
    std::lock_guard lock(mu_);
    job_ = &f;
    tasks_ = tasks;
    next_ = 0;
    active_ = workers_.size();
    ++generation_;
  }
  start_cv_.notify_all();
  // the calling thread works too
  for (;;) {
    std::size_t k;
    {
      std::lock_guard lock(mu_);
      if (next_ >= tasks_) break;
      k = next_++;
    }
    f(k, 0);
  }
  std::unique_lock lock(mu_);
  done_cv_.wait(lock, [this] { return active_ == 0; });
  job_ = nullptr;
}

void ThreadPool::loop(std::size_t worker) {
  std::size_t seen = 0;
  for (;;) {
    std::unique_lock lock(mu_);
    start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    while (next_ < tasks_) {
      const std::size_t k = next_++;
      lock.unlock();
      (*job_)(k, worker);
      lock.lock();
    }
    if (--active_ == 0) done_cv_.notify_all();
  }
}

}  // namespace hjc::rt
