#pragma once
// Encodes a world's current frame for one subscription kind (frames.proto, Frame), into bytes
// shared by all its subscribers.  The Frame message and its repeated fields are reused from
// tick to tick (protobuf keeps cleared elements), so steady ticks do not allocate here.
#include <string>
#include <vector>

#include "core/world/target_pose.hpp"
#include "core/world/world.hpp"
#include "kinedyn/v1/frames.pb.h"
#include "net/subscription.hpp"

namespace kinedyn::net {

class FrameEncoder {
 public:
  explicit FrameEncoder(SubscriptionKind kind);
  const SubscriptionKind& kind() const { return kind_; }

  /// Serializes the frame of `world` (between ticks or in its listener) into `out`.
  void encode(const world::World& world, std::string& out);

  /// The message of the last encode (for tests and benchmarks).
  const v1::Frame& message() const { return frame_; }

 private:
  void add_poses(const world::World& world);
  void add_events(const world::World& world);
  void add_diagnostics();
  void add_garments(const world::World& world);
  void add_targets(const world::World& world);
  /// Appends one character's pose record (root position, one rotation per segment) to the
  /// block of its model among the blocks `add_block` creates (Frame.poses or Frame.targets):
  /// one block per model in order of first appearance, ids ascending inside (as selected_ is).
  void append_pose(v1::PoseBlock* (v1::Frame::*add_block)(), const world::Character& c,
                   const Vec3& root, const Quat* rotation, double bound);

  SubscriptionKind kind_;
  v1::Frame frame_;
  std::vector<const world::Character*> selected_;
  struct BlockCursor {
    const Model* model;
    v1::PoseBlock* block;
    world::CharacterId last_id;
    bool any;
  };
  std::vector<BlockCursor> cursors_;
  // Per character with a garment, ascending by id: the topology version last sent (indices are
  // sent when it changes, and once a second).
  std::vector<std::pair<world::CharacterId, std::uint64_t>> topology_sent_;
  std::vector<float> floats_;  // scratch for packing
  // The target motion's sample scratch per body model, and the target pose (Frame.targets).
  std::vector<std::pair<const Model*, world::TargetPoseWorkspace>> target_ws_;
  std::vector<Quat> target_rotation_;
};

/// The wire EventKind of a core event kind.
v1::EventKind wire_event_kind(world::EventKind kind);

}  // namespace kinedyn::net
