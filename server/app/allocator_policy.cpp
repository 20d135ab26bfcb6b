#include "app/allocator_policy.hpp"

#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace kinedyn::app {

void configure_allocator() {
#if defined(__GLIBC__)
  if (std::getenv("MALLOC_MMAP_THRESHOLD_") || std::getenv("GLIBC_TUNABLES")) return;
  // glibc's initial value; setting it explicitly turns off the dynamic adjustment (mallopt(3)).
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
#endif
}

}  // namespace kinedyn::app
