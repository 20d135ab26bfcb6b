#include "core/world/target_pose.hpp"

#include "core/math/rotation.hpp"

namespace kinedyn::world {

void target_pose(const Character& c, TargetPoseWorkspace& ws, Vec3& root_position,
                 std::vector<Quat>& rotation) {
  const Model& m = *c.model;
  const Clip& clip = tracked_motion(c);
  if (ws.sample.q.size() != clip.dof_count()) ws.sample = ClipSample::for_clip(clip);
  sample_clip(clip, c.sim.motion_time, ws.sample);
  // The clip's frame placed in the world, as state_to_world places the simulated state.
  root_position = c.placement.point_to_world(ws.sample.root_position);
  const int segments = m.segment_count();
  if (static_cast<int>(rotation.size()) != segments) rotation.resize(segments);
  rotation[0] = glm::normalize(c.placement.rotation * ws.sample.root_orientation);
  for (int i = 1; i < segments; ++i) rotation[i] = to_quat(joint_rotation(m, i, ws.sample.q));
}

}  // namespace kinedyn::world
