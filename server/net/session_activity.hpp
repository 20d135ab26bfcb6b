#pragma once
// Whether a session is alive: when it last showed it — a request it made (any RPC or Play
// command), or a frame one of its streams delivered (a viewer that only reads is alive) — and
// whether it has been closed (CloseSession or the idle reaper, session_reaper.hpp).  Shared by
// the session and its streams, so a stream can tell that its session is gone.
#include <atomic>
#include <chrono>
#include <cstdint>

namespace kinedyn::net {

class SessionActivity {
 public:
  SessionActivity() { touch(); }
  /// Any thread: the session is alive now.
  void touch() { last_ms_.store(now_ms(), std::memory_order_relaxed); }
  /// Milliseconds since the last sign of life, at `now` (now_ms()).
  std::int64_t idle_ms(std::int64_t now) const {
    return now - last_ms_.load(std::memory_order_relaxed);
  }

  /// Set under ServerState::mutex when the session starts closing, before its worlds and
  /// characters are collected: a request holding the lock later (Spawn, CreateWorld, joining a
  /// stream) sees it and creates nothing for the closing session.
  void close() { closed_.store(true, std::memory_order_release); }
  bool closed() const { return closed_.load(std::memory_order_acquire); }

  static std::int64_t now_ms() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

 private:
  std::atomic<std::int64_t> last_ms_{0};
  std::atomic<bool> closed_{false};
};

}  // namespace kinedyn::net
