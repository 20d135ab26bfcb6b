#pragma once
// Forward kinematics of every segment (3.3.1, 2.4.2): world pose, linear and angular velocity
// and acceleration, and the whole-body centre of mass.  Three passes, each needing the one
// before: positions, then velocities, then accelerations.  Nothing allocates after
// Kinematics is constructed for a model.
#include <vector>

#include "core/kinematics/kinematics_stamp.hpp"
#include "core/model/state.hpp"

namespace kinedyn {

struct Kinematics {
  explicit Kinematics(const Model& model);

  // Per segment, world frame.
  std::vector<Mat3> rotation;    // segment frame → world
  std::vector<Vec3> origin;      // joint position (segment frame origin)
  std::vector<Vec3> com;         // segment centre of mass
  std::vector<Vec3> angular_velocity;
  std::vector<Vec3> linear_velocity;  // of the origin
  std::vector<Vec3> angular_acceleration;
  std::vector<Vec3> linear_acceleration;  // of the origin
  // Per DOF: world rotation axis, and the angular velocity of the frame it turns in (the
  // parent's plus the DOFs before it in the same joint).
  std::vector<Vec3> dof_axis;
  std::vector<Vec3> dof_frame_angular_velocity;
  // Per DOF: cos and sin of its angle (positions pass), for the joint rotations of a frame.
  std::vector<double> dof_cos, dof_sin;

  Vec3 body_com{0.0};  // whole-body centre of mass
  double body_mass = 0.0;

  // The inputs of the passes above, for kinematics_cache.hpp.
  KinematicsStamp stamp;
};

/// Positions: rotation, origin, com, dof_axis, body_com.
void forward_kinematics(const Model& model, const BodyState& state, Kinematics& out);

/// Velocities (after forward_kinematics with the same state).
void forward_velocities(const Model& model, const BodyState& state, Kinematics& out);

/// Accelerations (after forward_velocities).
void forward_accelerations(const Model& model, const BodyState& state,
                           const BodyAcceleration& acc, Kinematics& out);

/// World position of a point given in a segment's frame.
inline Vec3 world_point(const Kinematics& k, int segment, const Vec3& local) {
  return k.origin[segment] + k.rotation[segment] * local;
}

/// Velocity and acceleration of a point fixed in a segment (world).
Vec3 point_velocity(const Kinematics& k, int segment, const Vec3& world_p);
Vec3 point_acceleration(const Kinematics& k, int segment, const Vec3& world_p);

/// The local rotation of a segment's joint from its angles: R = R_a0(θ0) R_a1(θ1) R_a2(θ2).
Mat3 joint_rotation(const Model& model, int segment, const Eigen::VectorXd& q);

/// The same from the cos and sin the positions pass kept (bitwise the same result, without
/// evaluating them again).
Mat3 joint_rotation(const Model& model, int segment, const Kinematics& k);

}  // namespace kinedyn
