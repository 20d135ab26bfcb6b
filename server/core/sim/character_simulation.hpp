#pragma once
// One character's controller + simulator step (dissertation Figure 2.1 and 2.3.3): tracking
// control, dynamic control, then the simulator in one of three regimes chosen from the
// contacts and the ZMP (DESIGN.md, "How the simulator moves a character"):
//
//  * Balanced: supported and the ZMP inside the support polygon.  Euler integration of the
//    output accelerations; supporting limbs are re-solved onto their anchors (no sliding).
//  * Tipping: supported but the ZMP outside.  The whole figure, supporting feet included,
//    additionally rotates about the MMP on the polygon's edge as a rigid body: its rotational
//    acceleration from the moment about the MMP and the whole-body inertia about it
//    (core/dynamics/balance.hpp).  The tilt lifts part of the soles, so the polygon shrinks to
//    the edge and the same computation says whether it tips back or further.  Beyond
//    `fall_angle` the support is lost.
//  * Unsupported: nothing touches the ground.  The root moves as a free body: its acceleration
//    from the six unactuated rows of the floating-base dynamics, H_rr a_r = −(H_rj θ̈ + b_r),
//    given the controller's joint accelerations, each held to its strength (eq. 2.2).
//  * Lying: a fallen figure playing its stand-up action (3.5.2, CharacterSimulation::lying).
//    The ground holds it at its lying contacts (hips, hands, knees, feet), as supporting feet
//    hold a standing figure: the tracking accelerations are integrated (Euler), supporting feet
//    are held on their anchors, and the collision stage keeps the body out of the floor.  The
//    balanced and tipping regimes cannot judge a figure that rests on more than its feet, and
//    as a free body its muscles would only throw it about.  It ends when whoever set `lying`
//    clears `fell` (the stand-up has ended on its feet).
//
// Ground contact of falling figures and collisions between figures are the collision stage's
// (collision_pipeline.hpp), run after this step for all figures of a world.
#include <Eigen/Cholesky>

#include "core/control/dynamic_control.hpp"
#include "core/control/tracking_control.hpp"
#include "core/sim/collision_settings.hpp"
#include "core/sim/impulse_response.hpp"
#include "core/sim/impulse_tipping.hpp"

namespace kinedyn {

enum class SupportRegime : unsigned char { Balanced, Tipping, Unsupported, Lying };
const char* regime_name(SupportRegime r);

struct SimulationSettings {
  double dt = 1.0 / 30.0;
  bool dynamic_control = true;  // false: tracking control only (2.4)
  TrackingOptions tracking;
  DynamicControlOptions dynamic;
  double fall_angle = 0.5;  // rad of tipping after which the feet lose the ground
  double fall_tilt = 1.0;   // rad: an unsupported figure whose pelvis tilts further has fallen
  double max_substep_rotation = 0.2;  // rad: free flight substeps so that no part turns more
  int max_substeps = 64;
  double free_joint_damping = 6.0;  // 1/s: joint tissue damping rate in free flight
  // Velocity bounds in free flight (a thrown human: joints under 40 rad/s, tumbling under
  // 25 rad/s, under 50 m/s); hits are counted, see CharacterSimulation::velocity_bound_hits.
  double max_joint_rate = 40.0, max_root_rate = 25.0, max_root_speed = 50.0;
  // On the ground (balanced, tipping, lying) the pelvis follows its commanded acceleration;
  // legs cannot push it harder than about 3 g, nor turn it faster than this (a reaction that
  // switches the target abruptly, e.g. a fall during a kick, asked for 170 m/s² and launched the
  // figure at 900 m/s).  Hits are counted in velocity_bound_hits.
  double max_supported_root_acceleration = 30.0;           // m/s²
  double max_supported_root_angular_acceleration = 100.0;  // rad/s²
};

/// Per-character simulation state.
struct CharacterSimulation {
  explicit CharacterSimulation(const Model& model);
  BodyState body;
  TrackingState tracking;
  BodyLoads loads;
  double motion_time = 0.0;  // time in the desired motion
  SupportRegime regime = SupportRegime::Balanced;
  Vec3 tip_pivot{0.0};     // world point on the ground the figure tips about
  Vec3 tip_velocity{0.0};  // angular velocity of the tipping rotation, world
  double tip_angle = 0.0;  // rad, accumulated about the first tipping axis
  Vec3 tip_axis{0.0};
  // The frame of the tipping soles: the rigid motion the tipping has given the figure and its
  // anchors since its soles were flat, x_sim = R x_flat + t (identity unless Tipping).  The
  // tracking follows the desired motion in this frame: the figure's muscles hold its pose
  // relative to its feet, they cannot undo a rotation about the sole's edge by pulling the
  // pelvis back in the world (that rotation is the ground's and gravity's, eq. of Figure 2.3).
  Quat tip_frame_rotation{1.0, 0.0, 0.0, 0.0};
  Vec3 tip_frame_translation{0.0};
  // The support was lost (tipped past fall_angle, or knocked over past fall_tilt): the figure
  // is a free body until whoever plays its stand-up action clears this (3.5.2).
  bool fell = false;
  // Set with `fell` by the reaction generator when the fallen figure starts its stand-up: the
  // Lying regime until `fell` is cleared; then, standing on the feet the stand-up placed, the
  // pelvis does not rise beyond their reach (keep_supporting_feet_in_reach) until the next
  // action starts (the world's step clears it) or the figure leaves the ground.
  bool lying = false;
  long velocity_bound_hits = 0;  // free-flight velocity bounds applied (SimulationSettings)
  // How fast the figure moved when its last step began (after that tick's impulses): the state
  // the collision stage left it in.  A figure lying on the floor is judged at rest by these
  // (the reaction generator, 3.5.2): at the end of a free-flight step gravity has just given
  // its whole body g·dt = 0.33 m/s downward, which only the floor's contacts, after the step,
  // take away again.
  Vec3 start_linear_velocity{0.0}, start_angular_velocity{0.0};  // the root's
  double start_max_joint_rate = 0.0;                             // max |q̇|, rad/s
};

struct SimulationWorkspace {
  explicit SimulationWorkspace(const Model& model);
  TrackingWorkspace tracking;
  DynamicControlWorkspace dynamic;
  ControlDiagnostics diagnostics;
  Kinematics kin;
  BodyAcceleration acc;
  BodyAcceleration tracking_acc;  // θ̈_tracking of the last step (the diagnostics' "input")
  Eigen::Matrix<double, 6, 6> root_inertia;
  Eigen::VectorXd free_tau;  // 6 + n
  Eigen::VectorXd velocity;  // 6 + n
  // Free-body forward dynamics (Unsupported regime): (H + h C) a = rhs.
  Eigen::VectorXd free_rhs, free_acc;  // 6 + n
  Eigen::MatrixXd free_matrix;         // (6 + n)²
  InertiaFactorization free_factor;    // of free_matrix (H + h C keeps H's tree sparsity);
  // free_solver only if free_factor finds it not positive definite.
  Eigen::LDLT<Eigen::MatrixXd> free_solver;
  InverseInertia inverse_inertia;
  ImpulseLimits impulse_limits;
  ImpactSupport impact_support;  // whether and how an impulse tips a standing figure
  BodyState before_impulse;
  // The figure and its anchors in the tipping soles' frame (CharacterSimulation), for tracking.
  BodyState tip_state;
  TrackingState tip_tracking;
  // The last simulate_step ended in free flight: dynamic.dyn.H is the floating-base H of the
  // state it ended in (the momentum projection's), for the collision stage to reuse.
  bool final_mass_matrix = false;
};

/// Advances the character by settings.dt along `clip` (its desired motion) from
/// sim.motion_time.  No allocation.
void simulate_step(const Model& model, const Clip& clip, const SimulationSettings& settings,
                   CharacterSimulation& sim, SimulationWorkspace& ws);

/// Starts (or adds to) the Tipping regime with an impulse's rotation about the polygon's edge;
/// nothing when it does not tip.  The pivot and axis are in the simulation's frame.
void start_tipping(CharacterSimulation& sim, const TippingImpulse& tip);

/// The supporting segments (anchored feet) for the collision stage and impulses.
int supporting_segments(const Model& model, const CharacterSimulation& sim, int* out, int max);

/// An external impulse (N·s, world) at a world point of a segment (2.3.3), through the
/// figure's inverse inertia held at its supporting feet (collision_inverse_inertia.hpp).  The
/// ground can push but not pull: a foot whose share of the ground's impulse would pull it down
/// lets go (its anchor is released) and the impulse is applied again without it.  An impulse
/// whose moment the soles cannot hold tips the figure about the support polygon's edge
/// (impulse_tipping.hpp): the Tipping regime starts.  Throws kinedyn::Error for bad input
/// before anything changes.
void apply_external_impulse(const Model& model, CharacterSimulation& sim, int segment,
                            const Vec3& point, const Vec3& impulse, SimulationWorkspace& ws);

}  // namespace kinedyn
