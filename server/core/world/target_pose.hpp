#pragma once
// The target (input) motion of a character as a frame reports it: the motion the tracking
// control (2.4) follows — the synthesizer's target motion (3.4), else the clip the character
// tracks — sampled at its motion clock, placed in the world as CharacterPose is (element 0 the
// root's world orientation, element i > 0 segment i's joint rotation relative to its parent).
// After a step, sim.motion_time is the instant the character's new state shows (the step
// advanced it by dt), so this is the desired posture of that instant, and where the next step
// tracks from.  Read between ticks (the frame encoder), never while the character steps.
#include "core/world/character.hpp"

namespace kinedyn::world {

/// The motion the simulator tracks for `c` (character_step.cpp steps along the same).
inline const Clip& tracked_motion(const Character& c) {
  return c.synth ? synth_target(c) : *c.clip;
}

/// Scratch for target_pose: sized for one model's clips on first use (then nothing allocates).
struct TargetPoseWorkspace {
  ClipSample sample;
};

/// The target posture of `c` now: root position (world, m) and the per-segment rotations in
/// `rotation` (resized to the model's segment count only when it differs).
void target_pose(const Character& c, TargetPoseWorkspace& ws, Vec3& root_position,
                 std::vector<Quat>& rotation);

}  // namespace kinedyn::world
