#include "net/server_state.hpp"

#include "net/random_hex.hpp"
#include "net/status.hpp"

namespace kinedyn::net {

namespace {

// "" if getrandom fails: then a client cannot tell a restart from a closed session, and says so.
std::string random_instance() {
  std::string s;
  return random_hex128(s) ? s : std::string();
}

}  // namespace

ServerState::ServerState(ServerOptions options)
    : models(options.data_dir),
      actions(options.data_dir),
      factory(options.data_dir),
      action_libraries(options.data_dir),
      pool(options.threads),
      options_(std::move(options)),
      instance_(random_instance()) {}

ServerState::~ServerState() { loop.stop(); }

void ServerState::start() { loop.start(); }

void ServerState::open_recorder() {
  if (!options_.record_path.empty() && !recorder)
    recorder = std::make_unique<CommandRecorder>(options_, pool.size());
}

int ServerState::shut_down(const grpc::Status& status) {
  shutting_down_ = true;
  loop.stop();  // returns after the tick in progress
  std::vector<std::shared_ptr<WorldHub>> hubs;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (auto& [id, w] : worlds) hubs.push_back(w.hub);
    // The loop has stopped: every world's last frame is final.
    if (recorder) {
      for (auto& [id, w] : worlds) recorder->world_end(id, w.world->frame_tick(), false);
      recorder->finish();
    }
  }
  int ended = 0;
  for (auto& h : hubs) ended += h->end_all(status);
  return ended;
}

std::shared_ptr<Session> ServerState::authenticate(const grpc::ServerContextBase& ctx,
                                                   grpc::Status& status) {
  const auto& md = ctx.client_metadata();
  auto it = md.find("authorization");
  if (it == md.end()) {
    status = unauthenticated("authorization: missing; send \"Bearer <token>\" from OpenSession");
    return nullptr;
  }
  const std::string value(it->second.data(), it->second.size());
  const std::string prefix = "Bearer ";
  if (value.compare(0, prefix.size(), prefix) != 0) {
    status = unauthenticated("authorization: expected \"Bearer <token>\"");
    return nullptr;
  }
  const std::string token = value.substr(prefix.size());
  std::lock_guard<std::mutex> lock(mutex);
  auto s = sessions.find(token);
  if (s == sessions.end()) {
    status = unauthenticated("authorization: unknown or closed session token");
    return nullptr;
  }
  status = grpc::Status::OK;
  s->second->activity->touch();
  return s->second;
}

double ServerState::uptime_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

}  // namespace kinedyn::net
