// The server's allocator trimmer (server/app/allocator_policy.hpp): a memory_released() hint (a
// despawn, core/common/memory_released.hpp) gives the free pages inside the heap back to the
// kernel at once, so that the next spawn's reservations do not land on pages still resident
// (docs/RELIABILITY.md, "Soak", session 9).  Residency is read with mincore(2) on the very pages
// the freed buffers occupied.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <thread>
#include <vector>

#include "app/allocator_policy.hpp"
#include "core/common/memory_released.hpp"

namespace {

using kinedyn::app::AllocatorOptions;
using kinedyn::app::AllocatorTrimmer;

// Pages of [p, p + n) wholly inside it, and how many of them are resident.
struct Residency {
  long pages = 0;
  long resident = 0;
};
Residency residency(const char* p, std::size_t n) {
  const std::uintptr_t page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) / page * page;
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + n) / page * page;
  Residency r;
  if (end <= begin) return r;
  std::vector<unsigned char> v((end - begin) / page);
  if (mincore(reinterpret_cast<void*>(begin), end - begin, v.data()) != 0) return r;
  r.pages = static_cast<long>(v.size());
  for (unsigned char c : v) r.resident += c & 1;
  return r;
}

bool wait_for(const std::function<bool()>& done) {
  // Generous: the trimmer thread may be scheduled late on a loaded machine (this is not a
  // speed check, only that the hint is acted on).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

TEST(AllocatorTrimmer, AHintReturnsTheFreedPagesBetweenLiveChunksToTheKernel) {
#if defined(__SANITIZE_ADDRESS__) || !defined(__GLIBC__)
  GTEST_SKIP() << "glibc's malloc only (ASan owns malloc)";
#else
  kinedyn::app::configure_allocator(AllocatorOptions{});  // the server's: 128 KiB mmap threshold
  // Buffers below the mmap threshold (so they come from the heap, as most of a character's do),
  // each followed by a small chunk that stays live: freeing the buffers leaves holes in the
  // middle of the heap, which neither free() nor the heap's top can give back.
  constexpr int kBuffers = 64;
  constexpr std::size_t kBytes = 96 * 1024;
  std::vector<char*> buffers(kBuffers), pins(kBuffers);
  for (int i = 0; i < kBuffers; ++i) {
    buffers[i] = static_cast<char*>(std::malloc(kBytes));
    pins[i] = static_cast<char*>(std::malloc(64));
    ASSERT_NE(buffers[i], nullptr);
    std::memset(buffers[i], 1, kBytes);  // written: resident, as a predecessor's buffers are
    std::memset(pins[i], 2, 64);
    asm volatile("" : : "r"(buffers[i]), "r"(pins[i]) : "memory");  // the writes happen
  }
  std::vector<char*> freed(buffers);  // the addresses, read by mincore after the free
  for (char* b : buffers) std::free(b);
  Residency before;
  for (char* p : freed) {
    const Residency r = residency(p, kBytes);
    before.pages += r.pages;
    before.resident += r.resident;
  }
  ASSERT_GT(before.pages, kBuffers * 20);
  // Freed but still resident: what a new character's reservations would be placed on.
  EXPECT_GT(before.resident, before.pages * 9 / 10);

  AllocatorOptions o;
  o.trim_seconds = 3600.0;  // no periodic trim during the test: only the hint's
  AllocatorTrimmer trimmer(o);
  EXPECT_EQ(trimmer.trims(), 0);
  kinedyn::memory_released();
  ASSERT_TRUE(wait_for([&] { return trimmer.hinted_trims() == 1; }));
  EXPECT_EQ(trimmer.trims(), 1);
  Residency after;
  for (char* p : freed) {
    const Residency r = residency(p, kBytes);
    after.pages += r.pages;
    after.resident += r.resident;
  }
  EXPECT_EQ(after.pages, before.pages);
  EXPECT_LT(after.resident, after.pages / 10);  // given back (a few pages may be reused since)
  for (char* p : pins) std::free(p);
#endif
}

TEST(AllocatorTrimmer, HintsWithinTheMinimumGapAreFoldedIntoOneTrim) {
#if !defined(__GLIBC__)
  GTEST_SKIP() << "glibc only";
#else
  AllocatorOptions o;
  o.trim_seconds = 3600.0;
  AllocatorTrimmer trimmer(o);
  kinedyn::memory_released();
  ASSERT_TRUE(wait_for([&] { return trimmer.hinted_trims() == 1; }));
  // Ten more at once (microseconds apart): one more trim, kMinHintGap after the first — two
  // should the test thread be descheduled for the whole gap between two of them, never ten.
  for (int i = 0; i < 10; ++i) kinedyn::memory_released();
  ASSERT_TRUE(wait_for([&] { return trimmer.hinted_trims() >= 2; }));
  std::this_thread::sleep_for(std::chrono::duration<double>(3 * AllocatorTrimmer::kMinHintGap));
  EXPECT_LE(trimmer.hinted_trims(), 3);
  EXPECT_EQ(trimmer.trims(), trimmer.hinted_trims());
#endif
}

TEST(AllocatorTrimmer, OnlyARunningTrimmerTakesTheHintAndItLetsGoWhenDestroyed) {
  kinedyn::set_memory_released_handler(nullptr);
  {
    AllocatorOptions off;
    off.trim_seconds = 0.0;  // --malloc-trim-seconds 0: no thread, no handler
    AllocatorTrimmer trimmer(off);
    EXPECT_EQ(kinedyn::memory_released_handler().load(), nullptr);
    kinedyn::memory_released();  // nothing to call: does nothing
    EXPECT_EQ(trimmer.trims(), 0);
  }
#if defined(__GLIBC__)
  {
    AllocatorOptions on;
    on.trim_seconds = 3600.0;
    AllocatorTrimmer trimmer(on);
    EXPECT_NE(kinedyn::memory_released_handler().load(), nullptr);
  }
  EXPECT_EQ(kinedyn::memory_released_handler().load(), nullptr);
#endif
}
