#pragma once
// How the server asks glibc's malloc to hand memory back (docs/RELIABILITY.md, "Soak").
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
class AllocatorTrimmer {
 public:
  explicit AllocatorTrimmer(const AllocatorOptions& options);
  ~AllocatorTrimmer();  // stops the thread
  AllocatorTrimmer(const AllocatorTrimmer&) = delete;
  AllocatorTrimmer& operator=(const AllocatorTrimmer&) = delete;

 private:
  void run(double seconds);
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace kinedyn::app
