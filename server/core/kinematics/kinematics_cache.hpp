#pragma once
// Forward kinematics once per state: the passes of forward_kinematics.hpp, skipped when the
// Kinematics already holds them for bitwise the same inputs (KinematicsStamp).  The results
// are then exactly those a recomputation would give (the passes are deterministic functions of
// the model and their inputs), so sharing one Kinematics between the algorithms of a step
// changes no result.  The inputs are compared by value, never by identity: whatever changes a
// state (integration, an impulse, the collision stage) is seen without being told.
#include "core/kinematics/forward_kinematics.hpp"

namespace kinedyn {

/// forward_kinematics unless `out` holds the positions of this state.
void cached_forward_kinematics(const Model& model, const BodyState& state, Kinematics& out);

/// forward_velocities unless `out` holds them (after cached_forward_kinematics, same state).
void cached_forward_velocities(const Model& model, const BodyState& state, Kinematics& out);

/// forward_accelerations unless `out` holds them for `acc` (after cached_forward_velocities).
void cached_forward_accelerations(const Model& model, const BodyState& state,
                                  const BodyAcceleration& acc, Kinematics& out);

/// Forgets what `k` holds: the next cached pass computes (benchmarks of a whole algorithm).
inline void forget_kinematics(Kinematics& k) {
  k.stamp.positions = k.stamp.velocities = k.stamp.accelerations = false;
}

}  // namespace kinedyn
