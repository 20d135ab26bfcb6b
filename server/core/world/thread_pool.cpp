#include "core/world/thread_pool.hpp"

#include <algorithm>

namespace kinedyn::world {

ThreadPool::ThreadPool(int threads) {
  if (threads <= 0) threads = std::max(1u, std::thread::hardware_concurrency());
  workers_.reserve(threads - 1);
  for (int i = 0; i + 1 < threads; ++i) workers_.emplace_back([this] { worker_loop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::work_on_current_job() {
  const int threads = size();
  int begin = next_.load(std::memory_order_relaxed);
  for (;;) {
    if (begin >= count_) return;
    // Chunks shrink toward the end of the job (guided): once fewer than 8 chunks per thread are
    // left, a chunk is an eighth of a thread's share of what remains, down to one item, so the
    // threads finish within about one item of each other.  With fixed chunks the last one
    // (15 characters at N = 1,000; a fallen figure costs ten standing ones) kept one thread
    // working alone for up to a few milliseconds, in every parallel stage of the tick.
    const int remaining = count_ - begin;
    const int take = std::max(1, std::min(chunk_, remaining / (8 * threads)));
    if (!next_.compare_exchange_weak(begin, begin + take, std::memory_order_relaxed)) continue;
    const int end = begin + take;
    fn_(ctx_, begin, end);
    done_.fetch_add(take, std::memory_order_acq_rel);
    begin = next_.load(std::memory_order_relaxed);
  }
}

void ThreadPool::worker_loop() {
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      ++active_workers_;
    }
    work_on_current_job();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --active_workers_;
    }
    finished_.notify_all();
  }
}

void ThreadPool::run(int count, RangeFn fn, void* ctx) {
  std::lock_guard<std::mutex> job(run_mutex_);
  if (workers_.empty() || count == 1) {
    fn(ctx, 0, count);
    return;
  }
  {
    std::unique_lock<std::mutex> lock(mutex_);
    // A worker that woke too late for the previous job may still be looking at its (finished)
    // fields; let it leave before they change.
    finished_.wait(lock, [&] { return active_workers_ == 0; });
    fn_ = fn;
    ctx_ = ctx;
    count_ = count;
    // Many chunks per thread balance uneven items (a fallen character costs ten standing ones,
    // docs/loadtest.md): a thread that finishes early takes over chunks of about 1/32 of its
    // share, not a quarter of it.  A chunk of 1,000 characters' step is still ~15 characters
    // (~0.5 ms), so the atomic counter costs nothing measurable; the last chunks are smaller
    // (work_on_current_job).
    chunk_ = std::max(1, count / (size() * 32));
    next_.store(0, std::memory_order_relaxed);
    done_.store(0, std::memory_order_relaxed);
    ++generation_;
  }
  wake_.notify_all();
  work_on_current_job();
  // Wait until every index is done and no worker is still reading this job's fields.
  std::unique_lock<std::mutex> lock(mutex_);
  finished_.wait(lock, [&] {
    return done_.load(std::memory_order_acquire) == count_ && active_workers_ == 0;
  });
}

}  // namespace kinedyn::world
