#pragma once
// Re-runs a command log (command_log.hpp, written by kinedyn-server --record) without the
// network: the same worlds, the same commands at the same ticks, and every frame of every tick
// encoded as a subscriber of `kind` present from the world's first tick receives it.  The
// worlds are the server's (core World, the same model, action, clip and garment libraries, the
// same request-side construction of characters and actions), ticked back to back instead of on
// the clock, so the frames are a function of the log alone, whatever the thread count
// (docs/RELIABILITY.md, "Record and replay").
//
// Output: OUT/world-<id>.frames per world, its frames in tick order from tick 1, each a uint32
// little-endian length and the serialized kinedyn.v1.Frame.
#include <cstdint>
#include <string>
#include <vector>

#include "core/world/ids.hpp"
#include "net/subscription.hpp"

namespace kinedyn::net {

struct ReplayOptions {
  std::string log_path;
  std::string out_dir;
  int threads = 1;                // the world thread pool (>= 1)
  std::string data_dir;           // empty: the one the log names
  SubscriptionKind kind;          // the frames written (characters must be empty: all)
  bool allow_unfinished = false;  // replay a log without its end record (a crashed server)
};

struct ReplayedWorld {
  world::WorldId id = 0;
  std::string name;
  world::Tick last_tick = 0;
  std::uint64_t commands = 0;  // commands submitted to it
  std::uint64_t frame_bytes = 0;
  bool closed = false;  // by CloseWorld
  std::string file;
};

struct ReplaySummary {
  std::uint64_t records = 0;
  bool ended_cleanly = false;
  std::string data_dir;
  std::vector<ReplayedWorld> worlds;  // ascending by id
};

/// Runs the log; Error (naming the record and its byte offset) on a truncated or corrupt log,
/// or on a record the rebuilt state cannot take (a model or action the data no longer has).
ReplaySummary replay_log(const ReplayOptions& options);

}  // namespace kinedyn::net
