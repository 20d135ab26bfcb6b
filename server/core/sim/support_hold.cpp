#include "core/sim/support_hold.hpp"

#include <algorithm>
#include <cmath>

#include "core/kinematics/kinematics_cache.hpp"
#include "core/kinematics/limb_ik.hpp"

namespace kinedyn {

bool hold_supporting_limbs(const Model& model, const TrackingState& tracking, BodyState& state,
                           Kinematics& k) {
  bool any = false;
  for (const auto& a : tracking.anchors) any = any || a.active;
  if (!any) return true;
  bool reachable = true;
  cached_forward_kinematics(model, state, k);
  for (int li = 0; li < kLimbCount; ++li) {
    const LimbAnchor& a = tracking.anchors[li];
    if (!a.active) continue;
    const Limb& limb = model.limbs[li];
    LimbTarget target{a.position, a.orientation, limb_swivel(model, limb.id, k)};
    const LimbIkResult r = solve_limb_ik(model, limb.id, k.rotation[limb.base_segment],
                                         k.origin[limb.base_segment], target);
    reachable = reachable && r.reachable;
    for (int i = 0; i < 7; ++i) state.q[limb.dofs[i]] = r.angles[i];
  }
  cached_forward_kinematics(model, state, k);
  cached_forward_velocities(model, state, k);
  for (int li = 0; li < kLimbCount; ++li) {
    const LimbAnchor& a = tracking.anchors[li];
    if (!a.active) continue;
    const Limb& limb = model.limbs[li];
    std::array<double, 7> qd{};
    limb_ik_velocity(model, limb.id, state, k, Vec3(0.0), Vec3(0.0),
                     limb_swivel_rate(model, limb.id, state, k), qd);
    for (int i = 0; i < 7; ++i) state.qd[limb.dofs[i]] = qd[i];
  }
  return reachable;
}

double keep_supporting_feet_in_reach(const Model& model, const TrackingState& tracking,
                                     BodyState& state, Kinematics& k, double reach) {
  double drop = 0.0;
  bool any = false;
  for (int leg = 0; leg < 2; ++leg) any = any || tracking.anchors[leg].active;
  if (!any) return 0.0;
  cached_forward_kinematics(model, state, k);
  for (int leg = 0; leg < 2; ++leg) {
    const LimbAnchor& a = tracking.anchors[leg];
    if (!a.active) continue;
    const Limb& limb = model.limbs[leg];
    const double length = reach * (glm::length(model.segments[limb.segments[1]].joint_offset) +
                                   glm::length(model.segments[limb.segments[2]].joint_offset));
    const Vec3 hip = k.origin[limb.segments[0]];
    const double h = std::hypot(hip.x - a.position.x, hip.z - a.position.z);
    if (h >= length) continue;  // out of reach sideways: no height helps
    const double top = a.position.y + std::sqrt(length * length - h * h);
    drop = std::max(drop, hip.y - top);
  }
  if (drop <= 1e-9) return 0.0;  // within reach (a straight standing leg is exactly at it)
  state.root_position.y -= drop;
  state.root_linear_velocity.y = std::min(state.root_linear_velocity.y, 0.0);
  return drop;
}

}  // namespace kinedyn
