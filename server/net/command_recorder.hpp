#pragma once
// kinedyn-server --record FILE: every command that reaches a world, with the tick at which the
// world applies it, in the order the world queued it, plus what a replay needs besides (world
// creation, clip uploads, where each world stopped).  The request handlers call it right after
// World::submit, under ServerState::mutex, so the log's order per world is the queue's order;
// its own mutex orders the rest (uploads).  A write that fails stops the recording (logged once):
// the file then has no end record and a replay rejects it.
#include <memory>
#include <mutex>
#include <string>

#include "core/world/world.hpp"
#include "kinedyn/v1/actions.pb.h"
#include "kinedyn/v1/record.pb.h"
#include "kinedyn/v1/worlds.pb.h"
#include "net/command_log.hpp"
#include "net/server_options.hpp"

namespace kinedyn::net {

class CommandRecorder {
 public:
  /// Creates the log (Error if it cannot be written).  `threads`: the world pool's size.
  CommandRecorder(const ServerOptions& options, int threads);

  void world_created(const world::World& w);
  void spawn(world::WorldId w, world::Tick t, world::CharacterId id, const v1::SpawnRequest& req);
  void despawn(world::WorldId w, world::Tick t, world::CharacterId id);
  void action(world::WorldId w, world::Tick t, const v1::RequestActionRequest& req);
  void impulse(world::WorldId w, world::Tick t, const world::ImpulseCommand& c);
  void force(world::WorldId w, world::Tick t, const world::ForceCommand& c);
  void load(world::WorldId w, world::Tick t, const world::LoadCommand& c);
  void upload(const v1::UploadClipRequest& req);
  /// The world's last frame (after CloseWorld, or at shutdown with closed = false).
  void world_end(world::WorldId w, world::Tick last_tick, bool closed);
  /// Writes the end record and closes the file; later calls are ignored.
  void finish();

 private:
  void write(v1::LogRecord& r);

  std::mutex mutex_;
  std::unique_ptr<CommandLogWriter> writer_;
  std::uint64_t sequence_ = 0;
  std::string path_;
};

}  // namespace kinedyn::net
