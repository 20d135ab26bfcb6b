#pragma once
// Cloth–body collision (4.4.4) against capsules, by state correction:
//  (a, c) a particle inside a capsule is moved to the nearest point of its surface (plus the
//         cloth's thickness, the margin);
//  (b, d) a face that intersects a capsule while its corners do not penetrate is moved out
//         with its corners, along the direction from the capsule's axis to the face;
//  a particle in contact keeps only the tangential part of its velocity relative to the
//  capsule's surface (and loses some of it to friction on impact); the contact is recorded
//  in the state so that the next substep constrains its acceleration (cloth_forces.hpp).
#include "core/cloth/cloth_settings.hpp"
#include "core/cloth/cloth_state.hpp"
#include "core/cloth/cloth_workspace.hpp"

namespace kinedyn {

struct CollisionReport {
  int vertex_corrections = 0;
  int face_corrections = 0;
  double max_penetration = 0.0;  // m, deepest free particle inside a capsule afterwards
};

/// Collides the state against ws.capsules (with surface velocities from ws.capsule_v0/v1);
/// faces only when `faces` (and settings.face_collision).
void collide_cloth(const ClothModel& model, const ClothStepSettings& settings, ClothState& state,
                   ClothWorkspace& ws, CollisionReport& report, bool faces = true);

/// Deepest free particle inside any of `capsules` the garment collides with (0 when none
/// is inside), m.
double max_penetration(const ClothModel& model, const std::vector<Vec3>& x,
                       const std::vector<BodyCapsule>& capsules);

}  // namespace kinedyn
