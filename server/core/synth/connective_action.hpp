#pragma once
// Connective actions (dissertation 3.4.3, Figure 3.4; used by the reactions of 3.5.1 and
// 3.5.3): a short keyframed motion generated from an initial posture (the current action's
// terminal posture, or the character's current posture) to a terminal posture (the next
// action's initial posture, or a protective step's target).
//
//  * Joints outside the constrained legs are interpolated between the two postures (cubic
//    Hermite, with the initial and terminal rates as end velocities).
//  * The base foot (a supporting foot common to both ends) stays fixed.  When the other foot
//    has to move (the flying foot) the root and the flying foot follow four keyframes:
//    (a) the initial posture; (b) the root over the base foot's contact polygon, at the point
//    of it closest to the flying foot, at a constant mid height; (c) the flying foot in the
//    air at a constant mid height, placed so that its distance to the root is the terminal
//    posture's; (d) the terminal posture.  Legs are solved by analytic IK (3.3.1) along them.
//  * Duration (eq. 3.5): each joint, the root and the flying foot get the shortest time that
//    keeps their velocity at or under max(terminal velocity of the current action, maximum
//    velocity of the next action, C); the root/foot phases (a→b, b→c, c→d) from their
//    distances; the action lasts the largest of these, rounded up to whole frames.  A cubic
//    Hermite with end velocities v0, v1 has speed Δ·6s(1−s)/T + v0·h10'(s) + v1·h11'(s); with
//    v0 = v1 = 0 its peak is 1.5 Δ/T, so T = 1.5 Δ / v_max.
#include <array>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/motion/clip.hpp"
#include "core/synth/action.hpp"
#include "core/synth/transition.hpp"

namespace kinedyn::synth {

using PartConstraints = std::array<Constraint, kClipPartCount>;

struct ConnectiveInput {
  BodyState from;  // initial posture; its velocities are the current action's terminal ones
  PartConstraints from_constraints{Constraint::Spatial, Constraint::Supporting,
                                   Constraint::Supporting, Constraint::Angular,
                                   Constraint::Angular};
  BodyState to;  // terminal posture; its velocities are the next action's initial ones
  PartConstraints to_constraints{Constraint::Spatial, Constraint::Supporting,
                                 Constraint::Supporting, Constraint::Angular, Constraint::Angular};
  const VelocityProfile* next = nullptr;  // the next action's maxima (eq. 3.5); null: none
  int base_limb = -1;    // LimbId of the base foot; -1: chosen (a common supporting foot)
  int flying_limb = -1;  // LimbId of the flying foot; -1: chosen (the other foot if it moves)
};

/// The longest connective action a character generates, s: eq. 3.5 gives a duration from how far
/// apart the postures are, without a bound; a character's buffers (its target motions, its
/// generated actions) are sized for this one, and a longer one is refused (Unreachable), never
/// cut short.  At the slowest of eq. 3.5's bounds (C = 1.5 rad/s, 0.6 m/s) 4 s move a joint by
/// 4 rad (T = 1.5 Δ / v) or the root by 1.6 m: farther than a character reaches from where it
/// stands.
inline constexpr double kMaxConnectiveDuration = 4.0;

struct ConnectiveOptions {
  double c_angular = 1.5;            // rad/s, C of eq. 3.5 for joint angles and the root's rotation
  double c_spatial = 0.6;            // m/s, C of eq. 3.5 for the root and the end effectors
  double root_mid_drop = 0.02;       // m: root height at (b), (c) below the lower end's height
  double foot_lift = 0.08;           // m: the flying foot's height at (c) above its lower end
  double polygon_margin = 0.02;      // m: the root's point (b) lies this far inside the base sole
  double move_threshold = 0.01;      // m: a foot that moves less than this does not fly
  double min_duration = 2.0 / 30.0;  // s
  double frame_time = 1.0 / 30.0;
  double max_duration = kMaxConnectiveDuration;  // s; longer: refused (Unreachable)
  // true: `out` is built (build_clip: splines, extrema), ready to sample or wrap in an Action.
  // false: only its frames, constraints and durations (what the synthesizer copies into the
  // target motion, which it builds once) — most of the cost of a built clip is its fitting.
  bool build = true;
};

struct ConnectiveResult {
  bool ok = false;
  RejectReason reason = RejectReason::None;
  const char* message = "";              // static text: why not, when !ok
  int base_limb = -1, flying_limb = -1;  // LimbId, -1: none
  double duration = 0.0;                 // s, whole frames (Ttotal of the action)
  std::array<double, 4> key_times{};  // (a), (b), (c), (d); (b) = (c) = (a) without a flying foot
  double landing_time = 0.0;          // s: the flying foot is on the ground again ((d))
  // eq. 3.5's parts: the shortest durations that keep each kind of velocity under its bound.
  double joint_duration = 0.0;  // the largest over the interpolated joints
  int limiting_dof = -1;        // the DOF that gave joint_duration
  double root_duration = 0.0;   // root phases (a→b) + (c→d), and its rotation
  double foot_duration = 0.0;   // flying foot phases (b→c) + (c→d)
};

/// Frames of the longest connective action `options` allow (max_duration at frame_time).
int connective_frame_bound(const ConnectiveOptions& options = {});

/// Scratch for one character (sized once).
struct ConnectiveWorkspace {
  explicit ConnectiveWorkspace(const Model& model);
  Kinematics kin_from, kin_to, kin;
  ClipBuildScratch build;  // options.build: the clip built in place (connective_frame_bound)
  BodyState pose;
  Eigen::VectorXd v_limit;               // per DOF, rad/s
  std::array<double, 2> ankle_height{};  // standing height of each ankle (right, left leg), m
};

/// Generates the connective action into `out` (frames at options.frame_time, constraints,
/// Ttotal, Tinit = landing time (or Ttotal/3 without a flying foot), Tterm = 0; built with
/// build_clip when options.build).  `out.name` becomes "connective".  No kinedyn::Error for
/// unreachable postures: the result says why (reason Unreachable / NoCommonSupport /
/// InvalidRequest); a duration above options.max_duration is Unreachable (`duration` says how
/// long it would have been).  Allocates nothing when `out` is reserved for
/// connective_frame_bound(options) frames (reserve_clip) and holds the model's DOF names.
ConnectiveResult generate_connective_action(const Model& model, const ConnectiveInput& in,
                                            const ConnectiveOptions& options,
                                            ConnectiveWorkspace& ws, Clip& out);

/// The terminal posture of a protective step (3.5.1, Figure 3.5): the root at `root_position`
/// / `root_orientation` (eq. 3.7), the flying leg's ankle over `foot_position` (x, z; eq. 3.8)
/// at its standing height, the foot flat and turned to `foot_heading` (rad about +Y), the base foot
/// where it is in `current`, legs by IK with `current`'s swivel angles, and every other joint from
/// `upper_body` (the current action's terminal posture).  Velocities zero.  False when a leg cannot
/// reach.
bool step_terminal_posture(const Model& model, const BodyState& current,
                           const BodyState& upper_body, LimbId flying_leg,
                           const Vec3& root_position, const Quat& root_orientation,
                           const Vec3& foot_position, double foot_heading, ConnectiveWorkspace& ws,
                           BodyState& out);

}  // namespace kinedyn::synth
