#include "net/session_reaper.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "net/log.hpp"
#include "net/requests.hpp"
#include "net/status.hpp"

namespace kinedyn::net {

namespace {

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

}  // namespace

int reap_idle_sessions(ServerState& st, double idle_seconds, std::int64_t now_ms) {
  if (idle_seconds <= 0.0 || st.shutting_down()) return 0;
  const auto limit_ms = static_cast<std::int64_t>(std::llround(idle_seconds * 1000.0));
  std::vector<std::shared_ptr<Session>> idle;
  {
    // authenticate() touches a session under this lock: a request that found the token before
    // the scan made the session younger than `now_ms` (not idle), one after it finds no token.
    std::lock_guard<std::mutex> lock(st.mutex);
    for (const auto& [token, s] : st.sessions)
      if (!s->activity->closed() && s->activity->idle_ms(now_ms) >= limit_ms) idle.push_back(s);
    if (idle.empty()) return 0;
    for (const auto& s : idle) {
      s->activity->close();  // no world, character or stream is made for it from now on
      st.sessions.erase(s->token);
    }
  }
  for (const auto& s : idle) {
    const double idle_s = static_cast<double>(s->activity->idle_ms(now_ms)) / 1000.0;
    const grpc::Status why = unauthenticated(
        "session " + std::to_string(s->id) + " closed: no request and no frame read for " +
        seconds_text(idle_seconds) + " s (--session-idle-seconds); open a new session");
    // Its streams in any world end saying why (its own worlds' other streams end when
    // close_session closes them).
    v1::CloseSessionResponse resp;
    close_session(st, *s, why, resp);
    log(LogLevel::Info, "session_reaped",
        {{"session", s->id},
         {"client", s->client_name},
         {"idle_s", idle_s},
         {"streams_ended", resp.streams_ended()},
         {"characters_despawned", resp.characters_despawned()},
         {"worlds_closed", resp.worlds_closed()}});
  }
  return static_cast<int>(idle.size());
}

SessionReaper::SessionReaper(ServerState& state) : state_(state) {}

SessionReaper::~SessionReaper() { stop(); }

void SessionReaper::start() {
  if (state_.options().session_idle_seconds <= 0.0 || thread_.joinable()) return;
  thread_ = std::thread([this] { run(); });
}

void SessionReaper::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SessionReaper::run() {
  const double idle = state_.options().session_idle_seconds;
  const auto period = std::chrono::milliseconds(
      static_cast<std::int64_t>(std::clamp(idle / 4.0, 0.05, 5.0) * 1000.0));
  std::unique_lock<std::mutex> lock(mutex_);
  while (!wake_.wait_for(lock, period, [this] { return stopping_; })) {
    lock.unlock();
    try {
      reap_idle_sessions(state_, idle, SessionActivity::now_ms());
    } catch (const std::exception& e) {
      log(LogLevel::Error, "session_reaper_failed", {{"reason", e.what()}});
    }
    lock.lock();
  }
}

}  // namespace kinedyn::net
