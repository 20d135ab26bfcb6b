#pragma once
// How the server asks glibc's malloc to hand memory back (docs/RELIABILITY.md, "Soak").
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace kinedyn::app {

struct AllocatorOptions {
  // glibc arenas (M_ARENA_MAX); 0: glibc's own limit (8 per core).
  int arenas = 2;
  // s between two malloc_trim(0) calls on a thread of its own; 0: never.
  double trim_seconds = 10.0;
};

/// Before any thread starts.
///  * The mmap threshold fixed at 128 KiB, so that every block of that size or more (a
///    character's synthesizer buffers, ~0.5 MB each) is its own mapping, returned to the kernel
///    when the character is despawned.  Without it glibc raises the threshold the first time such
///    a block is freed, and later characters' buffers come from the heaps of the request threads'
///    arenas, where a despawn leaves holes that small allocations split: resident memory grew
///    225 MB/h in the soak while the live heap stayed flat.
///  * At most `options.arenas` arenas.  glibc gives each thread that meets a locked arena a new
///    one, up to 8 per core: the server's 17 threads (gRPC's, the tick loop's, the thread pool's)
///    had 15, each keeping its own free chunks, so memory one thread freed was not reused by
///    another, and each arena's heap grew on its own.
/// Either does nothing when the environment already sets it (MALLOC_MMAP_THRESHOLD_,
/// MALLOC_ARENA_MAX, GLIBC_TUNABLES), and both nothing off glibc.
void configure_allocator(const AllocatorOptions& options);

/// Calls malloc_trim(0) every options.trim_seconds on its own thread: the free pages inside the
/// arenas' heaps (holes left between live chunks, which the heaps' tops cannot shrink past) go
/// back to the kernel.  It takes each arena's lock in turn while it walks that arena's free
/// chunks; the tick path does not allocate, so a tick never waits for it (request threads
/// may, for the walk of one arena: ~1 ms per trim measured, docs/RELIABILITY.md).
///
/// It also trims at once (at most every kMinHintGap) when the core hints that a despawn freed a
/// character (core/common/memory_released.hpp): the next spawn's reservations would otherwise
/// reuse the freed pages while they are still resident, and resident memory would climb with
/// every respawn towards everything the characters reserve (~3.6 MB each) rather than what they
/// write (docs/RELIABILITY.md, "Soak", session 9).  One trimmer at a time installs the hint's
/// handler; it must outlive the worlds (main.cpp: built before the server, destroyed after).
class AllocatorTrimmer {
 public:
  static constexpr double kMinHintGap = 0.1;  // s between two trims a hint asks for

  explicit AllocatorTrimmer(const AllocatorOptions& options);
  ~AllocatorTrimmer();  // stops the thread
  AllocatorTrimmer(const AllocatorTrimmer&) = delete;
  AllocatorTrimmer& operator=(const AllocatorTrimmer&) = delete;

  /// Asks for a trim now (what the memory_released() hint calls).  Takes the trimmer's mutex
  /// for a moment; never allocates.
  void hint();
  /// Trims so far, and how many of them a hint asked for (thread-safe).
  long trims() const { return trims_.load(std::memory_order_relaxed); }
  long hinted_trims() const { return hinted_trims_.load(std::memory_order_relaxed); }

 private:
  void run(double seconds);
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool hinted_ = false;
  std::atomic<long> trims_{0};
  std::atomic<long> hinted_trims_{0};
  std::thread thread_;
};

}  // namespace kinedyn::app
