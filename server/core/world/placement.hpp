#pragma once
// Where a character's motion is played in the world.  A clip (and the target motion the
// tracking control follows, 2.4) is authored in its own frame: standing at the origin, facing
// +Z.  Each character simulates in that frame and is placed in the world by a rotation about +Y
// and a horizontal translation, x_world = R x_local + offset.  The physics is invariant under
// exactly these motions (gravity along −Y, the ground plane y = 0), so simulating in the clip's
// frame and placing the result is exact, and one shared clip serves every character.
#include "core/model/state.hpp"

namespace kinedyn::world {

struct Placement {
  Quat rotation{1.0, 0.0, 0.0, 0.0};  // about +Y only
  Vec3 offset{0.0};                   // y = 0

  /// A placement turning the clip frame by `heading` rad about +Y, then moving it by `offset`.
  static Placement from_heading(double heading, const Vec3& offset);

  Vec3 point_to_world(const Vec3& p) const { return rotation * p + offset; }
  Vec3 point_to_local(const Vec3& p) const { return glm::inverse(rotation) * (p - offset); }
  Vec3 vector_to_world(const Vec3& v) const { return rotation * v; }
  Vec3 vector_to_local(const Vec3& v) const { return glm::inverse(rotation) * v; }
};

/// `world` = `local` placed (root pose and velocities; joint angles and rates copied).  The
/// states must have the same number of DOFs; nothing allocates.
void state_to_world(const Placement& p, const BodyState& local, BodyState& world);
/// The inverse of state_to_world.
void state_to_local(const Placement& p, const BodyState& world, BodyState& local);

}  // namespace kinedyn::world
