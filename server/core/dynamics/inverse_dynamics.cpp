#include "core/dynamics/inverse_dynamics.hpp"

#include <algorithm>
#include <cstring>

#include "core/dynamics/input_checks.hpp"
#include "core/kinematics/kinematics_cache.hpp"

namespace kinedyn {

namespace {

// Which parts of eq. 2.8 a backward pass accumulates.
struct Terms {
  bool inertial = false;  // m a_c and I α + ω × I ω from ws.kin's velocities and accelerations
  bool gravity = false;   // -m g
  bool external = false;  // -f_ext
};

// The backward pass: each segment's own wrench, minus the external ones, summed from the leaves
// to the root (parent < child in the model, so descending indices visit children first); the
// torque of a DOF is the moment about its joint projected on its world axis.
void newton_euler_backward(const Model& model, const BodyLoads* loads, Terms terms,
                           DynamicsWorkspace& ws, Eigen::VectorXd& out) {
  const Kinematics& k = ws.kin;
  const int ns = model.segment_count();
  for (int i = 0; i < ns; ++i) {
    const double m = segment_body(model, loads, i).mass;
    Vec3 f(0.0), n(0.0);
    if (terms.inertial) {
      const Vec3& w = k.angular_velocity[i];
      f = m * point_acceleration(k, i, ws.com[i]);
      n = ws.inertia[i] * k.angular_acceleration[i] + glm::cross(w, ws.inertia[i] * w);
    }
    if (terms.gravity) f -= m * kGravity;
    ws.joint_force[i] = f;
    ws.joint_moment[i] = n + glm::cross(ws.com[i] - k.origin[i], f);
  }
  if (terms.external && loads) {
    for (const ExternalForce& e : loads->forces) {
      ws.joint_force[e.segment] -= e.force;
      ws.joint_moment[e.segment] -= glm::cross(e.point - k.origin[e.segment], e.force) + e.moment;
    }
  }
  for (int i = ns - 1; i > 0; --i) {
    const int p = model.segments[i].parent;
    ws.joint_force[p] += ws.joint_force[i];
    ws.joint_moment[p] +=
        ws.joint_moment[i] + glm::cross(k.origin[i] - k.origin[p], ws.joint_force[i]);
  }
  for (int d = 0; d < model.dof_count(); ++d)
    out[velocity_index(d)] = glm::dot(k.dof_axis[d], ws.joint_moment[model.dofs[d].segment]);
  for (int c = 0; c < 3; ++c) {
    out[c] = ws.joint_force[0][c];
    out[3 + c] = ws.joint_moment[0][c];
  }
}

}  // namespace

const BodyState& effective_state(const BodyState& state, Base base, DynamicsWorkspace& ws) {
  if (base == Base::Floating) return state;
  ws.state.root_position = state.root_position;
  ws.state.root_orientation = state.root_orientation;
  ws.state.root_linear_velocity = Vec3(0.0);
  ws.state.root_angular_velocity = Vec3(0.0);
  ws.state.q = state.q;  // same size: no allocation
  ws.state.qd = state.qd;
  return ws.state;
}

void update_segment_inertias(const Model& model, const BodyLoads* loads, DynamicsWorkspace& ws) {
  const Kinematics& k = ws.kin;
  // Same positions (serial) and same bodies: a load attached or released in between changes
  // loads->effective, compared bitwise; without loads the bodies are the immutable model's.
  const size_t n = model.segments.size();
  const bool same_bodies = loads
                               ? ws.inertia_loaded && loads->effective.size() == n &&
                                     std::memcmp(loads->effective.data(), ws.inertia_bodies.data(),
                                                 n * sizeof(MassProperties)) == 0
                               : !ws.inertia_loaded;
  if (ws.inertia_positions_serial == k.positions_serial && same_bodies) return;
  ws.inertia_positions_serial = k.positions_serial;
  ws.inertia_loaded = loads != nullptr;
  if (loads) std::copy(loads->effective.begin(), loads->effective.end(), ws.inertia_bodies.begin());
  for (int i = 0; i < model.segment_count(); ++i) {
    const MassProperties& b = segment_body(model, loads, i);
    const Mat3& r = k.rotation[i];
    ws.com[i] = k.origin[i] + r * b.com;
    // R I Rᵀ, symmetric: A = R I, then the six distinct entries of A Rᵀ.
    const Mat3 a = r * b.inertia;
    Mat3& out = ws.inertia[i];
    for (int row = 0; row < 3; ++row)
      for (int col = row; col < 3; ++col) {
        const double x = at(a, row, 0) * at(r, col, 0) + at(a, row, 1) * at(r, col, 1) +
                         at(a, row, 2) * at(r, col, 2);
        at(out, row, col) = x;
        at(out, col, row) = x;
      }
  }
}

const Eigen::VectorXd& inverse_dynamics(const Model& model, const BodyState& state,
                                        const BodyAcceleration& acc, const BodyLoads* loads,
                                        Base base, DynamicsWorkspace& ws) {
  check_workspace(model, ws);
  check_state(model, state);
  check_acceleration(model, acc);
  check_loads(model, loads);
  const BodyState& s = effective_state(state, base, ws);
  const BodyAcceleration* a = &acc;
  if (base == Base::Fixed) {
    ws.acc.root_linear = Vec3(0.0);
    ws.acc.root_angular = Vec3(0.0);
    ws.acc.qdd = acc.qdd;
    a = &ws.acc;
  }
  cached_forward_kinematics(model, s, ws.kin);
  cached_forward_velocities(model, s, ws.kin);
  cached_forward_accelerations(model, s, *a, ws.kin);
  update_segment_inertias(model, loads, ws);
  newton_euler_backward(model, loads, Terms{true, true, true}, ws, ws.tau);
  check_finite_result(ws.tau, "inverse dynamics torque");
  return ws.tau;
}

void bias_terms(const Model& model, const BodyState& state, const BodyLoads* loads, Base base,
                DynamicsWorkspace& ws) {
  check_workspace(model, ws);
  check_state(model, state);
  check_loads(model, loads);
  const BodyState& s = effective_state(state, base, ws);
  cached_forward_kinematics(model, s, ws.kin);
  cached_forward_velocities(model, s, ws.kin);
  cached_forward_accelerations(model, s, ws.zero_acc, ws.kin);
  update_segment_inertias(model, loads, ws);
  newton_euler_backward(model, loads, Terms{true, false, false}, ws, ws.coriolis);
  newton_euler_backward(model, loads, Terms{false, true, false}, ws, ws.gravity);
  newton_euler_backward(model, loads, Terms{false, false, true}, ws, ws.external);
  check_finite_result(ws.coriolis, "Coriolis term");
  check_finite_result(ws.gravity, "gravity term");
  check_finite_result(ws.external, "external force term");
}

}  // namespace kinedyn
