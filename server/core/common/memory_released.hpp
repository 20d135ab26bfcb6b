#pragma once
// A hint that much heap memory was just freed — a despawned character's buffers (its
// synthesizer's target motions and reserved connective actions, ~3.6 MB of reservations of
// which a new character touches little) — so that the server's allocator policy can give the
// free pages back to the kernel before the next spawn reuses them (app/allocator_policy.hpp).
// Without that, a new character's reservations land on pages its predecessor had written, which
// are resident whether or not the new one ever writes them: resident memory then climbs with
// every respawn towards everything reserved instead of what the characters touch
// (docs/RELIABILITY.md, "Soak", session 9).
//
// The core knows nothing of the allocator: the server installs a handler; without one (tests,
// the replay tool) the hint does nothing.  Giving the hint neither allocates nor blocks for long
// (the tick thread gives it).
#include <atomic>

namespace kinedyn {

using MemoryReleasedHandler = void (*)();

/// The installed handler (nullptr: none).  A function-local static of constant initialization:
/// one for the whole program, usable before main.
inline std::atomic<MemoryReleasedHandler>& memory_released_handler() {
  static std::atomic<MemoryReleasedHandler> handler{nullptr};
  return handler;
}

/// Installs `handler` (nullptr: none).  The handler must stay callable until it is replaced.
inline void set_memory_released_handler(MemoryReleasedHandler handler) {
  memory_released_handler().store(handler, std::memory_order_release);
}

/// Gives the hint: calls the handler, if any.
inline void memory_released() {
  if (MemoryReleasedHandler h = memory_released_handler().load(std::memory_order_acquire)) h();
}

}  // namespace kinedyn
