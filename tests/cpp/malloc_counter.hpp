#pragma once
// Counts every heap allocation while g_counting is set, for the tests that prove a per-tick path
// allocates nothing (DESIGN.md).  Eigen takes its buffers from malloc, not operator new, so malloc
// itself is replaced (glibc lets a program interpose it; __libc_* are glibc's own) and operator
// new, which calls malloc, is counted with it.  Only a test binary of its own includes this, from
// exactly one file.  Under AddressSanitizer, which owns malloc, nothing is replaced:
// kMallocCounting is false and the tests skip their counts.
#include <atomic>
#include <cerrno>
#include <cstddef>

inline std::atomic<long> g_allocations{0};
inline std::atomic<bool> g_counting{false};

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kMallocCounting = false;
#else
inline constexpr bool kMallocCounting = true;
inline void count_allocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  count_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count_allocation();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t n) {
  count_allocation();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count_allocation();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  count_allocation();
  void* p = __libc_memalign(alignment, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

/// Allocations made by `f()`.
template <class F>
long allocations_in(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}
