#pragma once
// Idle sessions (docs/RELIABILITY.md, "Security"): a client that died without CloseSession
// (killed, its host gone) leaves a session holding characters, worlds and a place under the
// per-client cap.  A session with no sign of life (session_activity.hpp: no request, no frame
// read from its streams) for --session-idle-seconds is closed as CloseSession would close it —
// its worlds closed, its characters despawned — after its streams are ended with
// UNAUTHENTICATED, saying why; its token is then unknown.
#include <condition_variable>
#include <mutex>
#include <thread>

#include "net/server_state.hpp"

namespace kinedyn::net {

/// Closes every session idle for `idle_seconds` or more at `now_ms` (SessionActivity::now_ms);
/// returns how many.
int reap_idle_sessions(ServerState& state, double idle_seconds, std::int64_t now_ms);

/// A thread that reaps every quarter of the idle time (between 50 ms and 5 s); none when
/// options().session_idle_seconds is 0.
class SessionReaper {
 public:
  explicit SessionReaper(ServerState& state);
  ~SessionReaper();
  SessionReaper(const SessionReaper&) = delete;
  SessionReaper& operator=(const SessionReaper&) = delete;

  void start();
  void stop();

 private:
  void run();
  ServerState& state_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace kinedyn::net
