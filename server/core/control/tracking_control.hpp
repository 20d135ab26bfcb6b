#pragma once
// Tracking control (dissertation 2.4): the angular acceleration of every joint, and the
// pelvis' spatial and rotational acceleration, that make the figure approach its desired
// motion — computed directly, not through torques.
//
//  * Each joint DOF and each root coordinate follows a Ferguson curve to its next extremum
//    point on the desired trajectory (2.4.1, eqs. 2.4–2.6; core/control/ferguson.hpp), or, as a
//    switchable baseline, the PD law of eq. 2.3.
//  * Limbs under a supporting or spatial constraint (2.4.2) are driven through the pelvis'
//    acceleration and their swivel angle: the end effector's acceleration (held on its anchor
//    when supporting, following the desired end-effector trajectory when spatial) and the
//    swivel acceleration give the limb's 7 joint accelerations by acceleration-level analytic
//    IK (core/kinematics/limb_ik.hpp), so supporting feet stay put.
#include <array>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/motion/clip.hpp"

namespace kinedyn {

enum class TrackingLaw { Ferguson, Pd };

struct TrackingOptions {
  TrackingLaw law = TrackingLaw::Ferguson;
  double pd_kp = 225.0, pd_kv = 30.0;  // eq. 2.3 gains (critically damped at 15 rad/s)
  double min_horizon = 1.0 / 30.0;     // s: a target point closer than this is passed over
  double end_horizon = 0.1;            // s: shortest horizon to the clip's end (then held)
  double limb_horizon = 0.1;           // s: look-ahead of constrained limbs' end and swivel
  // s, 0: none.  The root's target point (position and rotation) is its next extremum (2.4.1)
  // or the desired state this far ahead, whichever is nearer.  Eq. 2.6 takes the extremum
  // "as long as the current state is close to the desired trajectory"; a root coordinate that
  // is constant over an action (the steps' pelvis rotation) has its next extremum at the
  // action's end, seconds away, and a Ferguson curve that long is a spring of 6/T² ≈ 1 s⁻²: a
  // pelvis pushed into a 4.5 rad/s pitch kept pitching to 70° (docs/reactions.md, session 9).
  double max_root_horizon = 0.0;
  double anchor_stiffness = 100.0;  // 1/s²: pull of a drifting supporting end back on its anchor
  double anchor_damping = 20.0;     // 1/s
};

/// Where a supporting limb's end segment is held (per character).
struct LimbAnchor {
  bool active = false;
  Vec3 position{0.0};
  Mat3 orientation{1.0};
};

struct TrackingState {
  std::array<LimbAnchor, kLimbCount> anchors{};
};

/// Scratch for one character (sized once).
struct TrackingWorkspace {
  explicit TrackingWorkspace(const Model& model);
  ClipSample target;     // desired motion at the root's rotational target point
  ClipSample lookahead;  // desired motion at now + limb_horizon
  BodyState lookahead_state;
  Kinematics lookahead_kin;  // of lookahead_state, only the chains to the constrained limbs
  std::vector<unsigned char> lookahead_chains;  // the constrained limbs' chains, this step
  Kinematics kin;  // the figure: positions, velocities, and accelerations with limb q̈ = 0
  BodyAcceleration bias;
  std::array<bool, kLimbCount> constrained{};
};

/// The part of a clip that constrains each limb.
ClipPart limb_clip_part(LimbId limb);

/// Updates the anchors from the clip's supporting constraints at time t: a limb that becomes
/// supporting is anchored where its end segment is now (a foot only once a sole vertex is
/// within 2 cm of the ground, then flat on it at its current heading); a limb whose support
/// ends is released.  `kin` holds the figure's positions.
void update_anchors(const Model& model, const Clip& clip, double t, const Kinematics& kin,
                    TrackingState& tracking);

/// A supporting foot's anchor that tilted with its sole (the simulator's Tipping regime) laid
/// flat again once the sole is back down: turned about `pivot` (a ground point on the edge it
/// tipped about) by the rotation that leaves it only its heading, at the flat foot's height.
/// Nothing for an inactive anchor or a limb that is not a leg.
void lay_foot_anchor_flat(const Model& model, LimbId limb, const Vec3& pivot, LimbAnchor& anchor);

/// θ̈_tracking: writes every component of `out` (root linear and angular, all joints).
void track_motion(const Model& model, const BodyState& state, const Clip& clip, double t,
                  const TrackingState& tracking, const TrackingOptions& options,
                  TrackingWorkspace& ws, BodyAcceleration& out);

/// The same, with the figure's kinematics computed in `figure` (kinematics_cache.hpp) instead
/// of ws.kin: a caller that hands it the Kinematics its dynamics use (simulate_step) has the
/// state's positions and velocities computed once for both.
void track_motion(const Model& model, const BodyState& state, const Clip& clip, double t,
                  const TrackingState& tracking, const TrackingOptions& options,
                  TrackingWorkspace& ws, Kinematics& figure, BodyAcceleration& out);

}  // namespace kinedyn
