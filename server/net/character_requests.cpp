// Spawn and Despawn.
#include "core/common/error.hpp"
#include "core/world/command_checks.hpp"
#include "net/log.hpp"
#include "net/requests.hpp"
#include "net/wire.hpp"

namespace kinedyn::net {

grpc::Status find_own_character_locked(ServerState& st, const Session& session,
                                       std::uint32_t character_id, CharacterEntry*& character,
                                       WorldEntry*& world) {
  auto it = st.characters.find(character_id);
  if (it == st.characters.end())
    return not_found("character_id: no character " + std::to_string(character_id));
  if (it->second.owner != session.id)
    return permission_denied("character_id: character " + std::to_string(character_id) +
                             " belongs to another session");
  character = &it->second;
  if (grpc::Status s = find_world_locked(st, it->second.world, world); !s.ok()) return s;
  return grpc::Status::OK;
}

grpc::Status spawn(ServerState& st, const Session& session, const v1::SpawnRequest& req,
                   v1::SpawnResponse& resp) {
  if (grpc::Status s = from_check(world::check_name("model", req.model())); !s.ok()) return s;
  if (grpc::Status s = from_check(world::check_heading(req.heading())); !s.ok()) return s;
  if (!req.garment().empty())
    if (grpc::Status s = from_check(world::check_name("garment", req.garment())); !s.ok()) return s;
  std::shared_ptr<const Model> model;
  try {
    model = st.models.get(req.model());
  } catch (const Error& e) {
    return internal_error(std::string("model: ") + e.what());
  }
  if (!model) {
    std::string available;
    for (const auto& n : st.models.names()) available += (available.empty() ? "" : ", ") + n;
    return not_found("model: no model '" + req.model() + "' (available: " + available + ")");
  }
  const Vec3 position = from_wire(req.position());
  const ServerOptions& o = st.options();
  if (grpc::Status s = from_check(world::check_spawn_position(position, 1e300)); !s.ok()) return s;
  // The character (its clip and garment) is built before the lock: loading may take a while.
  // Its id is given under the lock; ids are only labels until the spawn is queued.
  world::SpawnResult built =
      world::build_character(st.factory, 0, model, position, req.heading(), req.garment());
  switch (built.problem) {
    case world::SpawnProblem::None:
      break;
    case world::SpawnProblem::InvalidArgument:
      return invalid_argument(built.message);
    case world::SpawnProblem::NotFound:
      return not_found(built.message);
    case world::SpawnProblem::Internal:
      return internal_error(built.message);
  }

  // The motion synthesizer (3.4) starts in the still posture; it is built before the lock (the
  // model's action library may load now).  Without a fitting `still` the character has none
  // and its action requests are rejected.
  std::unique_ptr<world::CharacterSynth> synth;
  try {
    const auto lib = st.action_libraries.for_model(model)->current();
    if (auto still = lib->find("still")) {
      synth = std::make_unique<world::CharacterSynth>(*model, still, lib->longest_action());
      world::publish_synth_snapshot(*synth, 0.0, 0, 0);
    }
  } catch (const Error& e) {
    log(LogLevel::Warn, "no_synthesizer", {{"model", model->name}, {"reason", e.what()}});
  }

  std::lock_guard<std::mutex> lock(st.mutex);
  WorldEntry* w = nullptr;
  if (grpc::Status s = find_world_locked(st, req.world_id(), w); !s.ok()) return s;
  if (grpc::Status s =
          from_check(world::check_spawn_position(position, w->world->settings().half_extent));
      !s.ok())
    return s;
  auto owner = st.sessions_by_id.find(session.id);
  if (owner == st.sessions_by_id.end() || session.activity->closed())
    return session_closed(session.id);
  Session& self = *owner->second;
  if (self.characters >= o.max_characters_per_session)
    return resource_exhausted("characters per session: session " + std::to_string(session.id) +
                              " has " + std::to_string(self.characters) + " of " +
                              std::to_string(o.max_characters_per_session));
  if (w->characters >= w->world->settings().max_characters)
    return resource_exhausted("characters per world: world " + std::to_string(req.world_id()) +
                              " has " + std::to_string(w->characters) + " of " +
                              std::to_string(w->world->settings().max_characters));
  const world::CharacterId id = st.next_character;
  world::Tick tick = 0;
  built.character->id = id;
  built.character->synth = std::move(synth);
  std::shared_ptr<world::SynthSnapshotCell> cell =
      built.character->synth ? built.character->synth->cell : nullptr;
  if (grpc::Status s = submit_locked(*w, world::SpawnCommand{std::move(built.character)}, tick);
      !s.ok())
    return s;
  if (st.recorder) st.recorder->spawn(req.world_id(), tick, id, req);
  ++st.next_character;
  st.characters[id] = CharacterEntry{req.world_id(), session.id, model, {0.0, 0.0}, cell};
  ++self.characters;
  ++w->characters;
  resp.set_character_id(id);
  resp.set_spawn_tick(tick);
  log(LogLevel::Debug, "spawned",
      {{"character", id}, {"world", req.world_id()}, {"session", session.id}, {"tick", tick}});
  return grpc::Status::OK;
}

grpc::Status despawn(ServerState& st, const Session& session, const v1::DespawnRequest& req,
                     v1::DespawnResponse& resp) {
  std::lock_guard<std::mutex> lock(st.mutex);
  CharacterEntry* c = nullptr;
  WorldEntry* w = nullptr;
  if (grpc::Status s = find_own_character_locked(st, session, req.character_id(), c, w); !s.ok())
    return s;
  world::Tick tick = 0;
  if (grpc::Status s = submit_locked(*w, world::DespawnCommand{req.character_id()}, tick); !s.ok())
    return s;
  if (st.recorder) st.recorder->despawn(w->world->id(), tick, req.character_id());
  if (auto owner = st.sessions_by_id.find(c->owner); owner != st.sessions_by_id.end())
    --owner->second->characters;
  --w->characters;
  st.characters.erase(req.character_id());
  resp.set_tick(tick);
  log(LogLevel::Debug, "despawned",
      {{"character", req.character_id()}, {"session", session.id}, {"tick", tick}});
  return grpc::Status::OK;
}

}  // namespace kinedyn::net
