#pragma once
// Analytic inverse kinematics of a 7-DOF limb (dissertation 3.3.1, eq. 3.1; after Tolani,
// Goswami & Badler 2000): end-effector position + orientation + swivel angle ⇔ the limb's
// 7 joint angles (root joint 3, middle hinge 1, end joint 3), and the velocity- and
// acceleration-level forms the tracking controller uses for constrained limbs (2.4.2).
//
// Swivel angle: the rotation of the limb's plane about the axis from the root joint (hip /
// shoulder) to the end joint (ankle / wrist).  The plane is given by the middle hinge's axis,
// so the angle stays defined when the limb is straight.  It is measured about n (root → end)
// from u = normalize(n × b), b = the base segment's −Z (backward, a direction neither legs nor
// arms can point along), with v = n × u: the standing rest pose has swivel 0.
#include <array>

#include "core/kinematics/forward_kinematics.hpp"

namespace kinedyn {

struct LimbTarget {
  Vec3 position{0.0};     // world position of the end joint (ankle / wrist)
  Mat3 orientation{1.0};  // world rotation of the end segment (foot / hand)
  double swivel = 0.0;    // rad
};

struct LimbIkResult {
  std::array<double, 7> angles{};  // in Limb::dofs order
  bool reachable = true;      // false: the distance was out of reach; the closest pose is given
  bool within_limits = true;  // false: some angle lies outside its joint limits (not clamped)
};

/// Angles that put the limb's end at `target`, given the world pose of the limb's base
/// segment (pelvis / chest).  When the target is out of reach the hinge goes to full
/// extension (or full folding) and the rest of the solution still aims at the target.
LimbIkResult solve_limb_ik(const Model& model, LimbId limb, const Mat3& base_rotation,
                           const Vec3& base_origin, const LimbTarget& target);

/// The swivel angle of a limb at the pose in `k` (forward_kinematics done).
double limb_swivel(const Model& model, LimbId limb, const Kinematics& k);

/// The swivel angle's rate at the pose and rates of `state` (`k` holds its positions):
/// ∇φ · q̇ over the root and hinge DOFs (the base's motion does not change the swivel).
double limb_swivel_rate(const Model& model, LimbId limb, const BodyState& state,
                        const Kinematics& k);

/// Velocity level: the 7 joint rates that give the end segment world linear velocity `v`
/// (of the end joint), angular velocity `w` and swivel rate, with the base moving as in `k`
/// (positions and velocities done).  Returns false at a singular configuration (limb
/// straight or folded), where the rates are left at zero.
bool limb_ik_velocity(const Model& model, LimbId limb, const BodyState& state, const Kinematics& k,
                      const Vec3& v, const Vec3& w, double swivel_rate, std::array<double, 7>& qd);

/// The limb's part of the velocity level: rates that give the end joint velocity `v_rel` and the
/// end segment angular velocity `w_rel` relative to what the base's own motion gives them.
/// Linear in its inputs, so it also maps a change of the base's acceleration to the limb
/// accelerations that keep the end where it is (the pelvis Jacobian J_p of eq. 2.16).
bool limb_ik_relative_rates(const Model& model, LimbId limb, const Kinematics& k, const Vec3& v_rel,
                            const Vec3& w_rel, double swivel_rate, std::array<double, 7>& qd);

/// Acceleration level: the 7 joint accelerations for end-joint acceleration `a`, end-segment
/// angular acceleration `alpha` and swivel acceleration.  `k` must hold accelerations
/// computed with this limb's qdd = 0 (the bias: base motion and velocity products).
bool limb_ik_acceleration(const Model& model, LimbId limb, const BodyState& state,
                          const Kinematics& k, const Vec3& a, const Vec3& alpha,
                          double swivel_acceleration, std::array<double, 7>& qdd);

}  // namespace kinedyn
