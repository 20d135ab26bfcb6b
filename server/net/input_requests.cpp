// ApplyImpulse, ApplyForce, AttachLoad, ReleaseLoad: checked here, queued for the next tick.
#include "core/world/command_checks.hpp"
#include "net/requests.hpp"
#include "net/status.hpp"
#include "net/wire.hpp"

namespace kinedyn::net {

namespace {

// The segment index on the character's model, or INVALID_ARGUMENT naming `segment`.
grpc::Status segment_of(const CharacterEntry& c, const std::string& name, int& segment) {
  std::string error;
  segment = world::check_segment(*c.model, name, error);
  return from_check(error);
}

}  // namespace

grpc::Status apply_impulse(ServerState& st, const Session& session,
                           const v1::ApplyImpulseRequest& req, v1::ApplyImpulseResponse& resp) {
  const world::InputLimits limits;
  const Vec3 point = from_wire(req.point()), impulse = from_wire(req.impulse());
  if (grpc::Status s = from_check(world::check_point(point, limits)); !s.ok()) return s;
  if (grpc::Status s = from_check(world::check_impulse(impulse, limits)); !s.ok()) return s;
  std::lock_guard<std::mutex> lock(st.mutex);
  CharacterEntry* c = nullptr;
  WorldEntry* w = nullptr;
  if (grpc::Status s = find_own_character_locked(st, session, req.character_id(), c, w); !s.ok())
    return s;
  world::ImpulseCommand cmd;
  cmd.character = req.character_id();
  if (grpc::Status s = segment_of(*c, req.segment(), cmd.impulse.segment); !s.ok()) return s;
  cmd.impulse.point = point;
  cmd.impulse.impulse = impulse;
  world::Tick tick = 0;
  if (grpc::Status s = submit_locked(*w, cmd, tick); !s.ok()) return s;
  if (st.recorder) st.recorder->impulse(w->world->id(), tick, cmd);
  resp.set_tick(tick);
  return grpc::Status::OK;
}

grpc::Status apply_force(ServerState& st, const Session& session, const v1::ApplyForceRequest& req,
                         v1::ApplyForceResponse& resp) {
  const world::InputLimits limits;
  const Vec3 point = from_wire(req.point()), force = from_wire(req.force());
  if (grpc::Status s = from_check(world::check_point(point, limits)); !s.ok()) return s;
  if (grpc::Status s = from_check(world::check_force(force, req.duration(), limits)); !s.ok())
    return s;
  std::lock_guard<std::mutex> lock(st.mutex);
  CharacterEntry* c = nullptr;
  WorldEntry* w = nullptr;
  if (grpc::Status s = find_own_character_locked(st, session, req.character_id(), c, w); !s.ok())
    return s;
  world::ForceCommand cmd;
  cmd.character = req.character_id();
  if (grpc::Status s = segment_of(*c, req.segment(), cmd.force.segment); !s.ok()) return s;
  cmd.force.point = point;
  cmd.force.force = force;
  cmd.force.duration = req.duration();
  world::Tick tick = 0;
  if (grpc::Status s = submit_locked(*w, cmd, tick); !s.ok()) return s;
  if (st.recorder) st.recorder->force(w->world->id(), tick, cmd);
  resp.set_tick(tick);
  return grpc::Status::OK;
}

grpc::Status attach_load(ServerState& st, const Session& session, const v1::AttachLoadRequest& req,
                         v1::AttachLoadResponse& resp) {
  world::Hand hand;
  if (grpc::Status s = check_hand(req.hand(), hand); !s.ok()) return s;
  if (grpc::Status s = from_check(world::check_load_mass(req.mass(), world::InputLimits{}));
      !s.ok())
    return s;
  std::lock_guard<std::mutex> lock(st.mutex);
  CharacterEntry* c = nullptr;
  WorldEntry* w = nullptr;
  if (grpc::Status s = find_own_character_locked(st, session, req.character_id(), c, w); !s.ok())
    return s;
  double& held = c->loads[static_cast<int>(hand)];
  if (held > 0.0)
    return failed_precondition("hand: " + v1::Hand_Name(req.hand()) + " already holds " +
                               std::to_string(held) + " kg; release it first");
  world::Tick tick = 0;
  const world::LoadCommand cmd{req.character_id(), hand, req.mass()};
  if (grpc::Status s = submit_locked(*w, cmd, tick); !s.ok()) return s;
  if (st.recorder) st.recorder->load(w->world->id(), tick, cmd);
  held = req.mass();
  resp.set_tick(tick);
  return grpc::Status::OK;
}

grpc::Status release_load(ServerState& st, const Session& session,
                          const v1::ReleaseLoadRequest& req, v1::ReleaseLoadResponse& resp) {
  world::Hand hand;
  if (grpc::Status s = check_hand(req.hand(), hand); !s.ok()) return s;
  std::lock_guard<std::mutex> lock(st.mutex);
  CharacterEntry* c = nullptr;
  WorldEntry* w = nullptr;
  if (grpc::Status s = find_own_character_locked(st, session, req.character_id(), c, w); !s.ok())
    return s;
  double& held = c->loads[static_cast<int>(hand)];
  if (held <= 0.0)
    return failed_precondition("hand: " + v1::Hand_Name(req.hand()) + " holds no load");
  world::Tick tick = 0;
  const world::LoadCommand cmd{req.character_id(), hand, 0.0};
  if (grpc::Status s = submit_locked(*w, cmd, tick); !s.ok()) return s;
  if (st.recorder) st.recorder->load(w->world->id(), tick, cmd);
  resp.set_tick(tick);
  resp.set_mass(held);
  held = 0.0;
  return grpc::Status::OK;
}

}  // namespace kinedyn::net
