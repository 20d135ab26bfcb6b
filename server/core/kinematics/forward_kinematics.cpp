#include "core/kinematics/forward_kinematics.hpp"

#include <atomic>
#include <cmath>

#include "core/math/sin_cos.hpp"

namespace kinedyn {

BodyState BodyState::standing(const Model& model) {
  BodyState s;
  s.root_position = Vec3(0.0, model.standing_root_height, 0.0);
  s.q = Eigen::VectorXd::Zero(model.dof_count());
  s.qd = Eigen::VectorXd::Zero(model.dof_count());
  return s;
}

BodyAcceleration BodyAcceleration::zero(const Model& model) {
  BodyAcceleration a;
  a.qdd = Eigen::VectorXd::Zero(model.dof_count());
  return a;
}

std::uint64_t next_positions_serial() {
  static std::atomic<std::uint64_t> next_block{1};
  constexpr std::uint64_t kBlock = std::uint64_t(1) << 32;
  thread_local std::uint64_t next = 0, end = 0;
  if (next == end) {
    next = next_block.fetch_add(1, std::memory_order_relaxed) * kBlock;
    end = next + kBlock;
  }
  return next++;
}

Kinematics::Kinematics(const Model& model)
    : stamp(model), positions_serial(next_positions_serial()) {
  const size_t n = model.segments.size();
  rotation.assign(n, Mat3(1.0));
  origin.assign(n, Vec3(0.0));
  com.assign(n, Vec3(0.0));
  angular_velocity.assign(n, Vec3(0.0));
  linear_velocity.assign(n, Vec3(0.0));
  angular_acceleration.assign(n, Vec3(0.0));
  linear_acceleration.assign(n, Vec3(0.0));
  dof_axis.assign(model.dofs.size(), Vec3(0.0));
  dof_frame_angular_velocity.assign(model.dofs.size(), Vec3(0.0));
  dof_cos.assign(model.dofs.size(), 1.0);
  dof_sin.assign(model.dofs.size(), 0.0);
}

Mat3 joint_rotation(const Model& model, int segment, const Eigen::VectorXd& q) {
  const Segment& s = model.segments[segment];
  Mat3 r(1.0);
  for (int k = 0; k < s.dof_count; ++k) {
    const int d = s.first_dof + k;
    double sn, c;
    sin_cos_all(&q[d], 1, &sn, &c);
    r = rotate_about_axis(r, model.dofs[d].axis, c, sn);
  }
  return r;
}

Mat3 joint_rotation(const Model& model, int segment, const Kinematics& k) {
  const Segment& s = model.segments[segment];
  Mat3 r(1.0);
  for (int i = 0; i < s.dof_count; ++i) {
    const int d = s.first_dof + i;
    r = rotate_about_axis(r, model.dofs[d].axis, k.dof_cos[d], k.dof_sin[d]);
  }
  return r;
}

namespace {

// The sines and cosines of one segment's joint angles, kept in the kinematics.
inline void turn_segment_dofs(const Segment& s, const BodyState& state, Kinematics& out) {
  sin_cos_all(state.q.data() + s.first_dof, s.dof_count, out.dof_sin.data() + s.first_dof,
              out.dof_cos.data() + s.first_dof);
}

// One segment's frame from its parent's and its joint angles, whose sines and cosines are
// already in `out` (the body of the positions pass).
inline void place_segment(const Model& model, int i, Kinematics& out) {
  const Segment& s = model.segments[i];
  const Mat3& rp = out.rotation[s.parent];
  out.origin[i] = out.origin[s.parent] + rp * s.joint_offset;
  Mat3 r = rp;
  for (int k = 0; k < s.dof_count; ++k) {
    const int d = s.first_dof + k;
    const int a = static_cast<int>(model.dofs[d].axis);
    out.dof_axis[d] = r[a];  // the axis column of the frame it turns in
    r = rotate_about_axis(r, model.dofs[d].axis, out.dof_cos[d], out.dof_sin[d]);
  }
  out.rotation[i] = r;
  out.com[i] = out.origin[i] + r * s.body.com;
}

// The whole-body centre of mass, summed in segment order (the same sum, bit for bit, whether
// every segment was placed or only some).
inline void sum_body_com(const Model& model, Kinematics& out) {
  double mass = model.segments[0].body.mass;
  Vec3 weighted = out.com[0] * mass;
  for (int i = 1; i < model.segment_count(); ++i) {
    mass += model.segments[i].body.mass;
    weighted += out.com[i] * model.segments[i].body.mass;
  }
  out.body_mass = mass;
  out.body_com = weighted / mass;
}

}  // namespace

void forward_kinematics(const Model& model, const BodyState& state, Kinematics& out) {
  out.stamp.positions = out.stamp.velocities = out.stamp.accelerations = false;
  out.positions_serial = next_positions_serial();
  out.rotation[0] = to_mat3(state.root_orientation);
  out.origin[0] = state.root_position;
  out.com[0] = out.origin[0] + out.rotation[0] * model.segments[0].body.com;
  // All angles in one vectorised pass (the same values as segment by segment).
  sin_cos_all(state.q.data(), model.dof_count(), out.dof_sin.data(), out.dof_cos.data());
  for (int i = 1; i < model.segment_count(); ++i) place_segment(model, i, out);
  sum_body_com(model, out);
}

void refresh_forward_kinematics(const Model& model, const BodyState& state,
                                std::vector<unsigned char>& moved, Kinematics& out) {
  out.stamp.positions = out.stamp.velocities = out.stamp.accelerations = false;
  out.positions_serial = next_positions_serial();
  // Topological order: a parent is settled before its children, so one pass spreads the marks.
  for (int i = 1; i < model.segment_count(); ++i) {
    moved[i] = moved[i] || moved[model.segments[i].parent];
    if (moved[i]) {
      turn_segment_dofs(model.segments[i], state, out);
      place_segment(model, i, out);
    }
  }
  sum_body_com(model, out);
}

namespace {

// One segment's velocities from its parent's (the body of the velocities pass).
inline void move_segment(const Model& model, const BodyState& state, int i, Kinematics& out) {
  const Segment& s = model.segments[i];
  const Vec3& wp = out.angular_velocity[s.parent];
  out.linear_velocity[i] =
      out.linear_velocity[s.parent] + glm::cross(wp, out.origin[i] - out.origin[s.parent]);
  Vec3 w = wp;
  for (int k = 0; k < s.dof_count; ++k) {
    const int d = s.first_dof + k;
    out.dof_frame_angular_velocity[d] = w;
    w += out.dof_axis[d] * state.qd[d];
  }
  out.angular_velocity[i] = w;
}

}  // namespace

void forward_velocities(const Model& model, const BodyState& state, Kinematics& out) {
  out.stamp.velocities = out.stamp.accelerations = false;
  out.angular_velocity[0] = state.root_angular_velocity;
  out.linear_velocity[0] = state.root_linear_velocity;
  for (int i = 1; i < model.segment_count(); ++i) move_segment(model, state, i, out);
}

void forward_kinematics_of_chains(const Model& model, const BodyState& state,
                                  const std::vector<unsigned char>& chains, Kinematics& out) {
  out.stamp.positions = out.stamp.velocities = out.stamp.accelerations = false;
  out.positions_serial = next_positions_serial();
  out.rotation[0] = to_mat3(state.root_orientation);
  out.origin[0] = state.root_position;
  out.com[0] = out.origin[0] + out.rotation[0] * model.segments[0].body.com;
  out.angular_velocity[0] = state.root_angular_velocity;
  out.linear_velocity[0] = state.root_linear_velocity;
  for (int i = 1; i < model.segment_count(); ++i)
    if (chains[i]) {
      turn_segment_dofs(model.segments[i], state, out);
      place_segment(model, i, out);
      move_segment(model, state, i, out);
    }
}

void forward_accelerations(const Model& model, const BodyState& state, const BodyAcceleration& acc,
                           Kinematics& out) {
  out.stamp.accelerations = false;
  out.angular_acceleration[0] = acc.root_angular;
  out.linear_acceleration[0] = acc.root_linear;
  for (int i = 1; i < model.segment_count(); ++i) {
    const Segment& s = model.segments[i];
    const Vec3& wp = out.angular_velocity[s.parent];
    const Vec3& ap = out.angular_acceleration[s.parent];
    const Vec3 r = out.origin[i] - out.origin[s.parent];
    out.linear_acceleration[i] =
        out.linear_acceleration[s.parent] + glm::cross(ap, r) + glm::cross(wp, glm::cross(wp, r));
    Vec3 a = ap;
    for (int k = 0; k < s.dof_count; ++k) {
      const int d = s.first_dof + k;
      // d/dt (axis θ̇) = axis θ̈ + (ω_frame × axis) θ̇.
      a += out.dof_axis[d] * acc.qdd[d] +
           glm::cross(out.dof_frame_angular_velocity[d], out.dof_axis[d]) * state.qd[d];
    }
    out.angular_acceleration[i] = a;
  }
}

Vec3 point_velocity(const Kinematics& k, int segment, const Vec3& p) {
  return k.linear_velocity[segment] +
         glm::cross(k.angular_velocity[segment], p - k.origin[segment]);
}

Vec3 point_acceleration(const Kinematics& k, int segment, const Vec3& p) {
  const Vec3 r = p - k.origin[segment];
  const Vec3& w = k.angular_velocity[segment];
  return k.linear_acceleration[segment] + glm::cross(k.angular_acceleration[segment], r) +
         glm::cross(w, glm::cross(w, r));
}

}  // namespace kinedyn
