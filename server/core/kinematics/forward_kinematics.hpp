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
  std::vector<Mat3> rotation;  // segment frame → world
  std::vector<Vec3> origin;    // joint position (segment frame origin)
  std::vector<Vec3> com;       // segment centre of mass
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
  // Names the positions held: a new value, unique in the process, each time a positions pass
  // writes them (a copy of a Kinematics holds the same positions and the same serial).  What is
  // derived from the positions alone keys on it (update_segment_inertias).  Never 0.
  std::uint64_t positions_serial = 0;
};

/// A fresh positions serial (per thread blocks of a process-wide counter: no contention).
std::uint64_t next_positions_serial();

/// Positions: rotation, origin, com, dof_axis, body_com.
void forward_kinematics(const Model& model, const BodyState& state, Kinematics& out);

/// Positions again after only some joint angles changed, the root unchanged: the segments
/// marked in `moved` (one flag per segment, `moved[0]` false) and their descendants are placed
/// anew, then body_com; the marks are spread to the descendants.  Bitwise the result of
/// forward_kinematics for `state` when `out` held the positions of a state that differs from it
/// only in the joint angles of marked segments.
void refresh_forward_kinematics(const Model& model, const BodyState& state,
                                std::vector<unsigned char>& moved, Kinematics& out);

/// Positions and velocities of the root and of the segments marked in `chains` only, a set
/// closed under parents (each marked segment's parent is the root or marked): what limb targets
/// need of a desired pose (tracking_control.cpp).  The other segments' values and body_com are
/// left as they were; the marked ones are bitwise those of the whole passes.
void forward_kinematics_of_chains(const Model& model, const BodyState& state,
                                  const std::vector<unsigned char>& chains, Kinematics& out);

/// Velocities (after forward_kinematics with the same state).
void forward_velocities(const Model& model, const BodyState& state, Kinematics& out);

/// Accelerations (after forward_velocities).
void forward_accelerations(const Model& model, const BodyState& state, const BodyAcceleration& acc,
                           Kinematics& out);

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
