#pragma once
// A fixed pool of worker threads for the per-character and per-garment steps of a tick.  Sized
// once (to the cores by default); parallel_for hands out index ranges and the calling thread
// works too, so a pool of N threads has N - 1 workers.  Dispatching allocates nothing: the body
// is passed by reference, never copied into a std::function.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "core/common/parallel_for.hpp"

namespace kinedyn::world {

class ThreadPool final : public ParallelRunner {
 public:
  /// `threads` >= 1 counts the caller of parallel_for; 0 means std::thread::hardware_concurrency.
  explicit ThreadPool(int threads = 0);
  ~ThreadPool() override;
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  // parallel_for(count, body) (ParallelRunner): body(i) for every i in [0, count), spread over
  // the pool; returns when all are done.  One parallel_for runs at a time (callers from several
  // threads take turns), so a body must not call parallel_for on the same pool.

 protected:
  void run(int count, RangeFn fn, void* ctx) override;

 private:
  void worker_loop();
  void work_on_current_job();

  std::vector<std::thread> workers_;
  std::mutex run_mutex_;  // one job at a time
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable finished_;
  bool stopping_ = false;
  std::uint64_t generation_ = 0;
  // The current job.
  RangeFn fn_ = nullptr;
  void* ctx_ = nullptr;
  int count_ = 0;
  int chunk_ = 1;
  std::atomic<int> next_{0};
  std::atomic<int> done_{0};
  int active_workers_ = 0;  // workers still inside the current job
};

}  // namespace kinedyn::world
