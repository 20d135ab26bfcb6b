// CreateWorld, ListWorlds, CloseWorld, and joining a world's stream.
#include "core/world/command_checks.hpp"
#include "net/log.hpp"
#include "net/requests.hpp"
#include "net/status.hpp"
#include "net/wire.hpp"

namespace kinedyn::net {

namespace {

constexpr double kDefaultHalfExtent = 64.0;

void fill_info(const WorldEntry& w, const Session& caller, v1::WorldInfo* out) {
  out->set_world_id(w.world->id());
  out->set_name(w.world->name());
  out->set_characters(w.characters);
  out->set_max_characters(w.world->settings().max_characters);
  out->set_subscribers(w.hub->subscribers());
  out->set_tick(w.hub->last_tick());
  out->set_tick_hz(w.world->settings().tick_hz);
  out->set_half_extent(w.world->settings().half_extent);
  out->set_owned(w.owner == caller.id);
}

}  // namespace

grpc::Status find_world_locked(ServerState& st, std::uint32_t world_id, WorldEntry*& out) {
  auto it = st.worlds.find(world_id);
  if (it == st.worlds.end()) return not_found("world_id: no world " + std::to_string(world_id));
  out = &it->second;
  return grpc::Status::OK;
}

grpc::Status submit_locked(WorldEntry& w, world::Command command, world::Tick& tick) {
  auto t = w.world->submit(std::move(command));
  if (!t)
    return resource_exhausted("world " + std::to_string(w.world->id()) +
                              ": this tick's command queue is full (" +
                              std::to_string(w.world->settings().max_commands_per_tick) + ")");
  tick = *t;
  return grpc::Status::OK;
}

grpc::Status create_world(ServerState& st, const Session& session,
                          const v1::CreateWorldRequest& req, v1::CreateWorldResponse& resp) {
  if (grpc::Status s = from_check(world::check_name("name", req.name())); !s.ok()) return s;
  const ServerOptions& o = st.options();
  world::WorldSettings settings;
  settings.tick_hz = o.tick_hz;
  settings.max_characters = o.max_characters_per_world;
  if (req.max_characters() > 0) {
    if (req.max_characters() > static_cast<std::uint32_t>(o.max_characters_per_world))
      return invalid_argument("max_characters: " + std::to_string(req.max_characters()) +
                              " is above the server's limit " +
                              std::to_string(o.max_characters_per_world));
    settings.max_characters = static_cast<int>(req.max_characters());
  }
  settings.half_extent = req.half_extent() == 0.0 ? kDefaultHalfExtent : req.half_extent();
  if (grpc::Status s = from_check(world::check_world_settings(settings)); !s.ok()) return s;
  if (st.shutting_down()) return unavailable("server shutting down");

  std::shared_ptr<world::World> w;
  std::shared_ptr<WorldHub> hub;
  {
    std::lock_guard<std::mutex> lock(st.mutex);
    if (session.activity->closed()) return session_closed(session.id);
    if (static_cast<int>(st.worlds.size()) >= o.max_worlds)
      return resource_exhausted("worlds: " + std::to_string(o.max_worlds) + " exist, the limit");
    const world::WorldId id = st.next_world++;
    w = std::make_shared<world::World>(id, req.name(), settings, &st.pool);
    hub = std::make_shared<WorldHub>(id, o.max_subscribers_per_world, st.buffers, st.sender);
    WorldEntry& e = st.worlds[id];
    e.world = w;
    e.hub = hub;
    e.owner = session.id;
    fill_info(e, session, resp.mutable_world());
    if (st.recorder) st.recorder->world_created(*w);
  }
  st.loop.add(w, hub);
  log(LogLevel::Info, "world_created",
      {{"world", w->id()},
       {"name", w->name()},
       {"session", session.id},
       {"max_characters", settings.max_characters}});
  return grpc::Status::OK;
}

grpc::Status list_worlds(ServerState& st, const Session& session, const v1::ListWorldsRequest&,
                         v1::ListWorldsResponse& resp) {
  std::lock_guard<std::mutex> lock(st.mutex);
  for (const auto& [id, w] : st.worlds) fill_info(w, session, resp.add_worlds());
  return grpc::Status::OK;
}

grpc::Status close_world(ServerState& st, const Session& session, const v1::CloseWorldRequest& req,
                         v1::CloseWorldResponse& resp) {
  WorldEntry removed;
  int characters = 0;
  {
    std::lock_guard<std::mutex> lock(st.mutex);
    WorldEntry* w = nullptr;
    if (grpc::Status s = find_world_locked(st, req.world_id(), w); !s.ok()) return s;
    if (w->owner != session.id)
      return permission_denied("world_id: world " + std::to_string(req.world_id()) +
                               " belongs to another session");
    // Its characters go with it: release their owners' counts.
    for (auto it = st.characters.begin(); it != st.characters.end();) {
      if (it->second.world != req.world_id()) {
        ++it;
        continue;
      }
      if (auto owner = st.sessions_by_id.find(it->second.owner); owner != st.sessions_by_id.end())
        --owner->second->characters;
      ++characters;
      it = st.characters.erase(it);
    }
    removed = std::move(*w);
    st.worlds.erase(req.world_id());
  }
  st.loop.remove(req.world_id());  // after this no tick of the world runs
  if (st.recorder) st.recorder->world_end(req.world_id(), removed.world->frame_tick(), true);
  const int ended = removed.hub->end_all(grpc::Status::OK);
  resp.set_characters_despawned(characters);
  resp.set_subscribers_ended(ended);
  log(LogLevel::Info, "world_closed",
      {{"world", req.world_id()},
       {"session", session.id},
       {"characters", characters},
       {"streams_ended", ended}});
  return grpc::Status::OK;
}

grpc::Status join_world(ServerState& st, const Session& session, std::uint32_t world_id,
                        const v1::Subscription& subscription, const char* field,
                        SubscriptionKind& kind, std::shared_ptr<WorldHub>& hub) {
  if (grpc::Status s = parse_subscription(subscription, field, kind); !s.ok()) return s;
  if (st.shutting_down()) return unavailable("server shutting down");
  std::lock_guard<std::mutex> lock(st.mutex);
  if (session.activity->closed()) return session_closed(session.id);
  WorldEntry* w = nullptr;
  if (grpc::Status s = find_world_locked(st, world_id, w); !s.ok()) return s;
  for (world::CharacterId id : kind.characters) {
    auto c = st.characters.find(id);
    if (c == st.characters.end() || c->second.world != world_id)
      return not_found(std::string(field) + ".character_ids: no character " + std::to_string(id) +
                       " in world " + std::to_string(world_id));
  }
  hub = w->hub;
  return grpc::Status::OK;
}

}  // namespace kinedyn::net
