// Writes the seed corpus of fuzz_requests (request_ops.hpp) into the directory given: typical
// sessions built from the shipped data (a world, the humanoid, the shipped actions and
// garments, a small shipped BVH uploaded as a clip) and every op once with an empty message.
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "core/common/data_dir.hpp"
#include "kinedyn/v1/animation.pb.h"
#include "request_ops.hpp"

namespace {

using namespace kinedyn;
using fuzz::RequestOp;

v1::Vec3 vec(double x, double y, double z) {
  v1::Vec3 v;
  v.set_x(x);
  v.set_y(y);
  v.set_z(z);
  return v;
}

std::string world(double half_extent = 0.0) {
  v1::CreateWorldRequest r;
  r.set_name("arena");
  r.set_half_extent(half_extent);
  return r.SerializeAsString();
}

std::string spawn(std::uint32_t world_id, double x, const char* garment = "") {
  v1::SpawnRequest r;
  r.set_world_id(world_id);
  r.set_model("humanoid");
  *r.mutable_position() = vec(x, 0.0, 0.0);
  r.set_heading(0.5);
  r.set_garment(garment);
  return r.SerializeAsString();
}

std::string impulse(std::uint32_t id, const char* segment, double x) {
  v1::ApplyImpulseRequest r;
  r.set_character_id(id);
  r.set_segment(segment);
  *r.mutable_point() = vec(0.0, 0.1, 0.0);
  *r.mutable_impulse() = vec(x, 0.0, 0.0);
  return r.SerializeAsString();
}

std::string action(std::uint32_t id, const char* name, v1::Timing timing) {
  v1::RequestActionRequest r;
  r.set_character_id(id);
  r.set_action(name);
  r.set_transition(v1::TRANSITION_BLEND);
  r.set_timing(timing);
  return r.SerializeAsString();
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const std::string& dir, const std::string& name, const std::string& bytes) {
  std::ofstream(dir + "/" + name, std::ios::binary) << bytes;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_request_seeds DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  using fuzz::append_record;

  {  // A world, a character that squats, is pushed, holds and drops a load, then leaves.
    std::string s;
    append_record(s, RequestOp::CreateWorld, world());
    append_record(s, RequestOp::Spawn, spawn(1, 0.0));
    append_record(s, RequestOp::Tick, "");
    append_record(s, RequestOp::RequestAction, action(1, "squat", v1::TIMING_IMMEDIATE));
    append_record(s, RequestOp::Tick, "");
    append_record(s, RequestOp::ApplyImpulse, impulse(1, "head", 40.0));
    v1::AttachLoadRequest load;
    load.set_character_id(1);
    load.set_hand(v1::HAND_RIGHT);
    load.set_mass(5.0);
    append_record(s, RequestOp::AttachLoad, load.SerializeAsString());
    append_record(s, RequestOp::Tick, "");
    v1::ReleaseLoadRequest release;
    release.set_character_id(1);
    release.set_hand(v1::HAND_RIGHT);
    append_record(s, RequestOp::ReleaseLoad, release.SerializeAsString());
    v1::ApplyForceRequest force;
    force.set_character_id(1);
    force.set_segment("chest");
    *force.mutable_force() = vec(0.0, 0.0, 300.0);
    force.set_duration(0.2);
    append_record(s, RequestOp::ApplyForce, force.SerializeAsString());
    append_record(s, RequestOp::Tick, "");
    v1::DespawnRequest despawn;
    despawn.set_character_id(1);
    append_record(s, RequestOp::Despawn, despawn.SerializeAsString());
    append_record(s, RequestOp::Tick, "");
    v1::CloseWorldRequest close;
    close.set_world_id(1);
    append_record(s, RequestOp::CloseWorld, close.SerializeAsString());
    write(dir, "session_lifecycle", s);
  }
  {  // Two sessions: the second watches, plays and is refused the first one's character.
    std::string s;
    append_record(s, RequestOp::CreateWorld, world(20.0));
    append_record(s, RequestOp::Spawn, spawn(1, 0.0, "cape"));
    append_record(s, RequestOp::Spawn, spawn(1, 2.0, "apron"));
    append_record(s, RequestOp::Tick, "");
    append_record(s, RequestOp::UseSession, std::string(1, '\1'));
    append_record(s, RequestOp::ApplyImpulse, impulse(1, "head", 100.0));
    v1::StreamFramesRequest watch;
    watch.set_world_id(1);
    watch.mutable_subscription()->add_character_ids(2);
    watch.mutable_subscription()->set_pose_encoding(v1::POSE_ENCODING_QUANTIZED);
    append_record(s, RequestOp::StreamFrames, watch.SerializeAsString());
    v1::PlayRequest join;
    join.mutable_join()->set_world_id(1);
    append_record(s, RequestOp::Play, join.SerializeAsString());
    v1::PlayRequest play;
    play.mutable_command()->set_request_id(7);
    *play.mutable_command()->mutable_spawn() = v1::SpawnRequest();
    play.mutable_command()->mutable_spawn()->set_model("humanoid");
    *play.mutable_command()->mutable_spawn()->mutable_position() = vec(-2.0, 0.0, 1.0);
    append_record(s, RequestOp::Play, play.SerializeAsString());
    append_record(s, RequestOp::Tick, "");
    v1::PlayRequest kick;
    kick.mutable_command()->set_request_id(8);
    v1::RequestActionRequest r;
    r.ParseFromString(action(3, "kick", v1::TIMING_AFTER_CURRENT));
    *kick.mutable_command()->mutable_request_action() = r;
    append_record(s, RequestOp::Play, kick.SerializeAsString());
    append_record(s, RequestOp::Tick, "");
    v1::GetStatsRequest stats;
    stats.set_world_id(1);
    append_record(s, RequestOp::GetStats, stats.SerializeAsString());
    append_record(s, RequestOp::ListWorlds, "");
    append_record(s, RequestOp::CloseSession, "");
    append_record(s, RequestOp::Tick, "");
    write(dir, "two_sessions", s);
  }
  {  // A shipped BVH uploaded as a clip, then played.
    std::string s;
    v1::UploadClipRequest up;
    up.set_name("fuzz_clip");
    up.set_bvh(read(kinedyn::source_dir() + "/tests/fixtures/bvh/valid_small.bvh"));
    append_record(s, RequestOp::UploadClip, up.SerializeAsString());
    append_record(s, RequestOp::ListActions, "");
    append_record(s, RequestOp::CreateWorld, world());
    append_record(s, RequestOp::Spawn, spawn(1, 0.0));
    append_record(s, RequestOp::RequestAction, action(1, "fuzz_clip", v1::TIMING_IMMEDIATE));
    append_record(s, RequestOp::Tick, "");
    write(dir, "upload_clip", s);
  }
  {  // Both sessions closed as idle with a character each, then used: they must create nothing.
    std::string s;
    append_record(s, RequestOp::CreateWorld, world());
    append_record(s, RequestOp::Spawn, spawn(1, 0.0));
    append_record(s, RequestOp::UseSession, std::string(1, '\1'));
    append_record(s, RequestOp::Spawn, spawn(1, 2.0));
    append_record(s, RequestOp::Tick, "");
    append_record(s, RequestOp::Reap, "");
    append_record(s, RequestOp::Spawn, spawn(1, 0.0));
    append_record(s, RequestOp::CreateWorld, world());
    append_record(s, RequestOp::Tick, "");
    write(dir, "reaped", s);
  }
  for (int op = 0; op < static_cast<int>(RequestOp::Count); ++op) {
    std::string s;
    append_record(s, static_cast<RequestOp>(op), "");
    write(dir, "op_" + std::to_string(op), s);
  }
  return 0;
}
