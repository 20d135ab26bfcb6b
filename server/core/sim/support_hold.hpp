#pragma once
// Supporting limbs stay put (2.3.3, DESIGN.md "supported and balanced"): after integration,
// each anchored limb is re-solved by analytic IK so that its end segment sits exactly on its
// anchor, and its rates are set by velocity-level IK so that the end does not move.  This
// removes the first-order drift of Euler integration: a supporting foot never slides.
#include "core/control/tracking_control.hpp"

namespace kinedyn {

/// `k` is scratch (positions and velocities are recomputed).  Returns false if some anchor
/// was out of reach (the limb is then left at its closest pose).
bool hold_supporting_limbs(const Model& model, const TrackingState& tracking, BodyState& state,
                           Kinematics& k);

/// Legs cannot stretch: lowers the root (and stops its rise) until the hip of every supporting
/// leg is within `reach` × the leg's length (thigh + shank) of its anchor, so that
/// hold_supporting_limbs can keep the feet where they are.  A target motion whose pelvis is
/// higher than the planted feet allow (a stand-up placed on feet that lie wider apart than its
/// own) would otherwise pull the feet off the ground.  Returns how far it lowered the root (m).
double keep_supporting_feet_in_reach(const Model& model, const TrackingState& tracking,
                                     BodyState& state, Kinematics& k, double reach = 1.0);

}  // namespace kinedyn
