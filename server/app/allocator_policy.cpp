#include "app/allocator_policy.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "core/common/memory_released.hpp"
#include "net/log.hpp"

namespace kinedyn::app {

void configure_allocator(const AllocatorOptions& options) {
#if defined(__GLIBC__)
  const bool tunables = std::getenv("GLIBC_TUNABLES") != nullptr;
  // glibc's initial value; setting it explicitly turns off the dynamic adjustment (mallopt(3)).
  if (!tunables && !std::getenv("MALLOC_MMAP_THRESHOLD_")) mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  if (!tunables && !std::getenv("MALLOC_ARENA_MAX") && options.arenas > 0)
    mallopt(M_ARENA_MAX, options.arenas);
#else
  (void)options;
#endif
}

namespace {
// The trimmer the memory_released() hint wakes (at most one runs: main's).
std::atomic<AllocatorTrimmer*> g_hinted{nullptr};
void hint_trimmer() {
  if (AllocatorTrimmer* t = g_hinted.load(std::memory_order_acquire)) t->hint();
}
}  // namespace

AllocatorTrimmer::AllocatorTrimmer(const AllocatorOptions& options) {
#if defined(__GLIBC__)
  if (options.trim_seconds > 0) {
    thread_ = std::thread([this, s = options.trim_seconds] { run(s); });
    AllocatorTrimmer* none = nullptr;
    if (g_hinted.compare_exchange_strong(none, this)) set_memory_released_handler(&hint_trimmer);
  }
#else
  (void)options;
#endif
}

AllocatorTrimmer::~AllocatorTrimmer() {
  AllocatorTrimmer* self = this;
  if (g_hinted.compare_exchange_strong(self, nullptr)) set_memory_released_handler(nullptr);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void AllocatorTrimmer::hint() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    hinted_ = true;
  }
  wake_.notify_one();
}

void AllocatorTrimmer::run(double seconds) {
#if defined(__GLIBC__)
  using Clock = std::chrono::steady_clock;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  const auto gap =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kMinHintGap));
  // A summary at info level every 10 minutes and at the end (every trim at debug level: a line
  // every period would be noise in a production log); the heap's figures every minute.
  const auto summary_every = std::chrono::minutes(10);
  const auto heap_every = std::chrono::minutes(1);
  long released = 0;
  double total_ms = 0.0, longest_ms = 0.0;
  auto summary = [&] {
    const long n = trims_.load(std::memory_order_relaxed);
    net::log(net::LogLevel::Info, "malloc_trim",
             {{"trims", n},
              {"hinted", hinted_trims_.load(std::memory_order_relaxed)},
              {"released", released},
              {"mean_ms", n ? total_ms / n : 0.0},
              {"longest_ms", longest_ms}});
  };
  // What the allocator holds (mallinfo2): in use (the live heap, arenas and mmapped chunks),
  // free inside the arenas, mmapped.  Resident memory above `in_use_mb` is free memory not yet
  // returned; a live heap that grows is real growth, not the allocator's.
  auto heap = [] {
    const struct mallinfo2 m = mallinfo2();
    constexpr double mb = 1.0 / (1024.0 * 1024.0);
    net::log(net::LogLevel::Info, "malloc_heap",
             {{"in_use_mb", static_cast<double>(m.uordblks + m.hblkhd) * mb},
              {"free_mb", static_cast<double>(m.fordblks) * mb},
              {"mmapped_mb", static_cast<double>(m.hblkhd) * mb}});
  };
  Clock::time_point next_periodic = Clock::now() + period;
  Clock::time_point last_trim = Clock::now() - gap;
  Clock::time_point next_summary = Clock::now() + summary_every;
  Clock::time_point next_heap = Clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    // Until the period ends, or a hint comes (and kMinHintGap has passed since the last trim).
    wake_.wait_until(lock, next_periodic, [this] { return stop_ || hinted_; });
    if (stop_) break;
    bool by_hint = false;
    if (Clock::now() < next_periodic) {  // a hint
      if (Clock::now() < last_trim + gap) {
        wake_.wait_until(lock, last_trim + gap, [this] { return stop_; });
        if (stop_) break;
      }
      by_hint = true;
    }
    hinted_ = false;
    lock.unlock();
    const auto t0 = Clock::now();
    const int r = malloc_trim(0);
    const auto t1 = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    trims_.fetch_add(1, std::memory_order_relaxed);
    if (by_hint) hinted_trims_.fetch_add(1, std::memory_order_relaxed);
    released += r != 0;
    total_ms += ms;
    longest_ms = std::max(longest_ms, ms);
    net::log(net::LogLevel::Debug, "malloc_trim",
             {{"ms", ms}, {"released", r}, {"hinted", by_hint}});
    last_trim = t1;
    next_periodic = t1 + period;
    if (t1 >= next_heap) {
      heap();
      next_heap = t1 + heap_every;
    }
    if (t1 >= next_summary) {
      summary();
      next_summary = t1 + summary_every;
    }
    lock.lock();
  }
  if (trims_.load(std::memory_order_relaxed)) summary();
#else
  (void)seconds;
#endif
}

}  // namespace kinedyn::app
