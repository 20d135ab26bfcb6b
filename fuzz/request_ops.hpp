#pragma once
// The input language of fuzz_requests: a sequence of records
//   [op: 1 byte][length: 2 bytes, little endian][length bytes: the op's protobuf message]
// each one RPC's decoded request, as the gRPC layer would hand it to its handler.  Ids 1..8
// in world_id / character_id fields name the worlds and characters made earlier in the same
// input (in creation order), so that an input means the same thing whatever ran before it.
#include <cstdint>
#include <string>

namespace kinedyn::fuzz {

enum class RequestOp : std::uint8_t {
  OpenSession,
  CloseSession,
  CreateWorld,
  ListWorlds,
  CloseWorld,
  Spawn,
  Despawn,
  ListActions,
  UploadClip,
  RequestAction,
  ApplyImpulse,
  ApplyForce,
  AttachLoad,
  ReleaseLoad,
  GetStats,
  StreamFrames,  // StreamFramesRequest: the checks before a stream joins (join_world)
  Play,          // PlayRequest: a join, or a command run as the Play stream runs it
  Tick,          // every world ticks once (no message)
  UseSession,    // the following ops come from session (first byte of the message) mod count
  Reap,          // every session closed as idle (session_reaper.hpp); later ops still use them
  Count
};

inline void append_record(std::string& out, RequestOp op, const std::string& message) {
  out += static_cast<char>(op);
  out += static_cast<char>(message.size() & 0xff);
  out += static_cast<char>((message.size() >> 8) & 0xff);
  out += message;
}

}  // namespace kinedyn::fuzz
