#pragma once
// Dynamic control (dissertation 2.5): comfort and balance control of the joint angular
// accelerations, in the order of 2.5.3.
//
//  1. θ̈_tracking from the tracking controller (tracking_control.hpp).
//  2. Joint stresses (eq. 2.9) from inverse dynamics (eq. 2.8, with loads, external forces and
//     the double-support split for the legs) and the strength model (eq. 2.2); balance from the
//     ZMP (eqs. 2.11–2.12) against the support polygon.  Nothing violated → θ̈_tracking out.
//  3. Passive control of the upper body (eqs. 2.17, 2.18): each stressed joint reduces its own
//     acceleration, first ignoring, then including the others' inertial coupling.
//  4. Active control of the arms (4 DOF: x and z of both shoulders), then of the back (3 DOF):
//     for every stressed composite joint the minimum-norm acceleration of the part that removes
//     its stress through the mass-matrix submatrix (eqs. 2.19–2.21), and the one that moves the
//     ZMP to the MMP (eqs. 2.13–2.14); the largest of them acts.  Passive control is then
//     recomputed with them.
//  5. The lower body through the pelvis' spatial acceleration (3 DOF, eq. 2.22, the legs
//     following by the leg IK Jacobian J_p so the supporting feet stay put), for the stressed
//     leg joints and balance, the largest acting.
//  6. θ̈_output = θ̈_tracking + Δθ̈ (eqs. 2.7, 2.16).
//
// All accelerations are generalized (6 + n, core/dynamics/generalized_coordinates.hpp).  The
// torque and ZMP changes of a candidate are linear in it (τ = H θ̈ + C + G + F; the ZMP's
// Jacobian), so each step updates them without re-running inverse dynamics; the ZMP of the
// output is then evaluated exactly once for the simulator.
#include <array>

#include "core/dynamics/balance.hpp"
#include "core/dynamics/body_loads.hpp"
#include "core/dynamics/double_support.hpp"
#include "core/dynamics/dynamics_workspace.hpp"

namespace kinedyn {

enum class ControlReason : unsigned char { None, Comfort, Balance };

/// What one part's active control did this step.
struct PartControl {
  ControlReason reason = ControlReason::None;
  int joint_segment = -1;  // the stressed composite joint relieved (Comfort)
  double magnitude = 0.0;  // |Δθ̈| of the part's own coordinates
};

struct DynamicControlOptions {
  bool enabled = true;
  double contact_height = 0.005;  // m, sole vertices touching the ground
  double pinv_damping = 1e-6;     // relative Tikhonov term of the pseudo-inverses
  ZmpModel zmp_model = ZmpModel::PointMass;
  double min_ground_force = 0.3;  // × body weight: active control never asks the ground for less
  // Trust regions of the active controls (eqs. 2.19–2.22 are linearisations; far from the
  // current state a min-norm answer can be enormous, e.g. a pelvis thrown up at 50 g to pull
  // the ZMP under the centre of mass).  A correction is shortened to these; what it cannot do
  // within them is left to the simulator (tipping) and the reaction generator (3.5).
  double max_upper_correction = 100.0;  // rad/s², |Δθ̈| of the arms' or the back's coordinates
  double max_pelvis_correction = 4.9;   // m/s² (0.5 g), |Δa| of the pelvis' spatial acceleration
  // The figure is tipping on the edge of its soles (the simulator's Tipping regime): balance is
  // judged against the supporting feet's footprint (sole_footprint), the area the soles come
  // back down on, instead of the edge that touches now (support_polygon.hpp says why).
  bool footprint_support = false;
};

/// Diagnostics of one step (the renderer and the server draw these, Figures 2.7–2.9).
struct ControlDiagnostics {
  explicit ControlDiagnostics(const Model& model);
  Eigen::VectorXd torque;            // n: required joint torques for the output (legs: split)
  Eigen::VectorXd stress;            // n: τ_stress of eq. 2.9 for the tracking acceleration
  Eigen::VectorXd tau_max, tau_min;  // n: available torques (eq. 2.2)
  double max_stress_ratio = 0.0;     // max over DOFs of |τ| / available, for θ̈_tracking
  int stressed_dofs = 0;             // DOFs over their strength with θ̈_tracking
  bool passive = false;              // passive control changed some upper-body joint
  PartControl arms, back, pelvis;
  Eigen::VectorXd delta_passive, delta_arms, delta_back, delta_pelvis;  // 6 + n each
  bool supported = false, balanced_tracking = true, balanced_output = true;
  glm::dvec2 zmp_tracking{0.0}, zmp{0.0}, mmp{0.0};  // zmp, mmp: of the output
};

/// Scratch for one character.
struct DynamicControlWorkspace {
  explicit DynamicControlWorkspace(const Model& model);
  DynamicsWorkspace dyn;
  BodyAcceleration acc;
  Eigen::VectorXd a, tau, bias, before, delta, tmp, force_row;  // 6 + n
  Eigen::MatrixXd torque_of_part, zmp_of_part, directions;
  std::vector<int> upper_dofs, leg_dofs;  // model DOF indices
  std::array<int, 4> arm_dofs{};          // r_shoulder_x, r_shoulder_z, l_shoulder_x, l_shoulder_z
  Balance output_balance;                 // the output's balance, for the simulator
  // With footprint_support: the supporting feet's footprint and whether the output's ZMP is
  // over it (then the ground's moment about the touching edge turns the soles back down).
  SoleFootprint footprint;
  std::vector<unsigned char> footprint_segments;
  bool output_over_footprint = false;
  SupportWeights weights;
};

/// Steps 2–6: turns `acc` (θ̈_tracking in, θ̈_output out) under `loads`; fills `diag`.
/// `support` says which limbs are supporting (their feet must stay put under pelvis control).
void dynamic_control(const Model& model, const BodyState& state, const BodyLoads* loads,
                     const std::array<bool, kLimbCount>& supporting,
                     const DynamicControlOptions& options, DynamicControlWorkspace& ws,
                     BodyAcceleration& acc, ControlDiagnostics& diag);

}  // namespace kinedyn
