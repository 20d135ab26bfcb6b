#pragma once
// Everything the service knows: sessions, worlds (each a core World plus its WorldHub),
// characters with their owners, the models, the thread pool and the tick loop.  The request
// handlers (requests.hpp) read and change it under `mutex`; the tick thread never takes it.
#include <grpcpp/server_context.h>

#include <array>
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "core/world/action_catalog.hpp"
#include "core/world/action_libraries.hpp"
#include "core/world/character_factory.hpp"
#include "core/world/character_synth.hpp"
#include "core/world/model_library.hpp"
#include "core/world/tick_loop.hpp"
#include "net/command_recorder.hpp"
#include "net/rate_limiter.hpp"
#include "net/server_options.hpp"
#include "net/session_activity.hpp"
#include "net/world_hub.hpp"

namespace kinedyn::net {

using SessionId = std::uint64_t;

struct Session {
  SessionId id = 0;
  std::string token;
  std::string client_name;
  std::string client;  // the peer's address without its port (client_address.hpp)
  RateLimiter limiter;
  int characters = 0;  // alive or queued, over all worlds (guarded by ServerState::mutex)
  // Touched by every authenticated request and by frames its streams deliver.
  std::shared_ptr<SessionActivity> activity = std::make_shared<SessionActivity>();

  Session(SessionId i, std::string t, std::string name, double rate, double burst)
      : id(i), token(std::move(t)), client_name(std::move(name)), limiter(rate, burst) {}
};

struct WorldEntry {
  std::shared_ptr<world::World> world;
  std::shared_ptr<WorldHub> hub;
  SessionId owner = 0;
  int characters = 0;  // alive or queued to spawn
};

struct CharacterEntry {
  world::WorldId world = 0;
  SessionId owner = 0;
  std::shared_ptr<const Model> model;
  std::array<double, world::kHandCount> loads{0.0, 0.0};  // kg held, as commanded
  // What the tick publishes of the character's synthesizer (3.4): RequestAction predicts from it.
  std::shared_ptr<world::SynthSnapshotCell> synth;
};

class ServerState {
 public:
  explicit ServerState(ServerOptions options);
  ~ServerState();

  const ServerOptions& options() const { return options_; }
  /// Random per process (OpenSessionResponse.server_instance).
  const std::string& instance() const { return instance_; }

  /// Starts the worlds' clock.
  void start();
  /// Stops accepting work and lets the tick in progress finish; ends every stream with
  /// `status`.  Returns the streams ended.
  int shut_down(const grpc::Status& status);
  bool shutting_down() const { return shutting_down_.load(); }

  /// The session of the request's `authorization: Bearer <token>`; UNAUTHENTICATED otherwise.
  std::shared_ptr<Session> authenticate(const grpc::ServerContextBase& ctx, grpc::Status& status);

  double uptime_s() const;

  // Guarded by `mutex`.
  std::mutex mutex;
  std::unordered_map<std::string, std::shared_ptr<Session>> sessions;  // by token
  std::unordered_map<SessionId, Session*> sessions_by_id;
  std::unordered_map<std::string, int> sessions_per_client;  // open sessions by Session::client
  std::map<world::WorldId, WorldEntry> worlds;
  std::unordered_map<world::CharacterId, CharacterEntry> characters;
  SessionId next_session = 1;
  world::WorldId next_world = 1;
  world::CharacterId next_character = 1;

  // Thread-safe on their own.
  world::ModelLibrary models;
  world::ActionCatalog actions;
  world::CharacterFactory factory;          // clips and garments of spawned characters
  world::ActionLibraries action_libraries;  // the actions each model's characters play (3.3)
  world::ThreadPool pool;
  world::TickLoop loop;
  std::shared_ptr<FrameBufferPool> buffers = std::make_shared<FrameBufferPool>();
  std::shared_ptr<FrameSender> sender = std::make_shared<FrameSender>();
  // --record: set by open_recorder() before the server starts, null when not recording.
  std::unique_ptr<CommandRecorder> recorder;

  /// Opens the --record log, if asked for (Error when it cannot be created).
  void open_recorder();

 private:
  const ServerOptions options_;
  const std::string instance_;
  std::atomic<bool> shutting_down_{false};
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

}  // namespace kinedyn::net
