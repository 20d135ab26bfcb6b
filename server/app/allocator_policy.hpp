#pragma once
// How the server asks glibc's malloc to hand memory back (docs/RELIABILITY.md, "Soak").

namespace kinedyn::app {

/// Fixes glibc's mmap threshold at 128 KiB, so that every block of that size or more (a
/// character's synthesizer buffers, ~0.5 MB each) is its own mapping, returned to the kernel
/// when the character is despawned.  Without it glibc raises the threshold the first time such a
/// block is freed, and later characters' buffers come from the heaps of the request threads'
/// arenas, where a despawn leaves holes that small allocations split: resident memory grew
/// 225 MB/h in the soak while the live heap stayed flat.  Does nothing when the environment
/// already sets the threshold (MALLOC_MMAP_THRESHOLD_ or GLIBC_TUNABLES) or off glibc.
void configure_allocator();

}  // namespace kinedyn::app
