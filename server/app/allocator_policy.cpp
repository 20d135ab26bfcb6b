#include "app/allocator_policy.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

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

AllocatorTrimmer::AllocatorTrimmer(const AllocatorOptions& options) {
#if defined(__GLIBC__)
  if (options.trim_seconds > 0) thread_ = std::thread([this, s = options.trim_seconds] { run(s); });
#else
  (void)options;
#endif
}

AllocatorTrimmer::~AllocatorTrimmer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void AllocatorTrimmer::run(double seconds) {
#if defined(__GLIBC__)
  const auto period = std::chrono::duration<double>(seconds);
  // A summary at info level every 10 minutes and at the end (every trim at debug level: a line
  // every period would be noise in a production log).
  const long per_summary = std::max(1L, static_cast<long>(600.0 / seconds));
  long trims = 0, released = 0;
  double total_ms = 0.0, longest_ms = 0.0;
  auto summary = [&] {
    net::log(net::LogLevel::Info, "malloc_trim",
             {{"trims", trims},
              {"released", released},
              {"mean_ms", trims ? total_ms / trims : 0.0},
              {"longest_ms", longest_ms}});
  };
  std::unique_lock<std::mutex> lock(mutex_);
  while (!wake_.wait_for(lock, period, [this] { return stop_; })) {
    lock.unlock();
    const auto t0 = std::chrono::steady_clock::now();
    const int r = malloc_trim(0);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++trims;
    released += r != 0;
    total_ms += ms;
    longest_ms = std::max(longest_ms, ms);
    net::log(net::LogLevel::Debug, "malloc_trim", {{"ms", ms}, {"released", r}});
    if (trims % per_summary == 0) summary();
    lock.lock();
  }
  if (trims) summary();
#else
  (void)seconds;
#endif
}

}  // namespace kinedyn::app
