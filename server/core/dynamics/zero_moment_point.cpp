#include "core/dynamics/zero_moment_point.hpp"

#include "core/dynamics/composite_inertia.hpp"
#include "core/dynamics/input_checks.hpp"
#include "core/dynamics/inverse_dynamics.hpp"
#include "core/kinematics/kinematics_cache.hpp"

namespace kinedyn {

namespace {

// Below this vertical force (relative to the body's weight) the ZMP is taken as undefined.
constexpr double kMinimumSupportFraction = 1e-9;

void run_kinematics(const Model& model, const BodyState& state, const BodyAcceleration& acc,
                    const BodyLoads* loads, DynamicsWorkspace& ws) {
  check_workspace(model, ws);
  check_state(model, state);
  check_acceleration(model, acc);
  check_loads(model, loads);
  cached_forward_kinematics(model, state, ws.kin);
  cached_forward_velocities(model, state, ws.kin);
  cached_forward_accelerations(model, state, acc, ws.kin);
  update_segment_inertias(model, loads, ws);
}

}  // namespace

Zmp zmp_from_kinematics(const Model& model, const BodyLoads* loads, ZmpModel zmp_model,
                        const DynamicsWorkspace& ws) {
  const Kinematics& k = ws.kin;
  Zmp z;
  z.reference = Vec3(k.origin[0].x, 0.0, k.origin[0].z);
  double weight = 0.0;
  for (int i = 0; i < model.segment_count(); ++i) {
    const double m = segment_body(model, loads, i).mass;
    const Vec3 f = m * (point_acceleration(k, i, ws.com[i]) - kGravity);
    z.force += f;
    z.moment += glm::cross(ws.com[i] - z.reference, f);
    if (zmp_model == ZmpModel::RigidBody) {
      const Vec3& w = k.angular_velocity[i];
      z.moment += ws.inertia[i] * k.angular_acceleration[i] + glm::cross(w, ws.inertia[i] * w);
    }
    weight += m;
  }
  if (loads)
    for (const ExternalForce& e : loads->forces) {
      z.force -= e.force;
      z.moment -= glm::cross(e.point - z.reference, e.force) + e.moment;
    }
  weight *= -kGravity.y;
  z.valid = z.force.y > kMinimumSupportFraction * weight;
  if (z.valid) {
    z.point =
        glm::dvec2(z.reference.x + z.moment.z / z.force.y, z.reference.z - z.moment.x / z.force.y);
  } else {
    z.point = glm::dvec2(z.reference.x, z.reference.z);
  }
  if (!is_finite(z.force) || !is_finite(z.moment) || !is_finite(z.point.x) || !is_finite(z.point.y))
    fail_non_finite("zero moment point");
  return z;
}

Zmp zero_moment_point(const Model& model, const BodyState& state, const BodyAcceleration& acc,
                      const BodyLoads* loads, ZmpModel zmp_model, DynamicsWorkspace& ws) {
  run_kinematics(model, state, acc, loads, ws);
  return zmp_from_kinematics(model, loads, zmp_model, ws);
}

Zmp zmp_derivatives(const Model& model, const BodyState& state, const BodyAcceleration& acc,
                    const BodyLoads* loads, ZmpModel zmp_model, DynamicsWorkspace& ws) {
  run_kinematics(model, state, acc, loads, ws);
  const Zmp z = zmp_from_kinematics(model, loads, zmp_model, ws);
  if (!z.valid) {
    ws.zmp_jacobian.setZero();
    return z;
  }
  composite_inertias(model, loads, ws);
  zmp_jacobian_of(model, z, zmp_model, ws);
  return z;
}

void zmp_jacobian_of(const Model& model, const Zmp& z, ZmpModel zmp_model, DynamicsWorkspace& ws) {
  coordinate_momenta(model, ws);
  const Vec3 q_to_root = ws.kin.origin[0] - z.reference;
  const double dx = z.point.x - z.reference.x, dz = z.point.y - z.reference.z;
  const double inv = 1.0 / z.force.y;
  for (int k = 0; k < ws.coordinate_count(); ++k) {
    const Vec3& dF = ws.momentum_linear[k];
    Vec3 dT = ws.momentum_angular[k] + glm::cross(q_to_root, dF);  // about Q instead of o0
    if (zmp_model == ZmpModel::PointMass)  // the segments' central inertias do not count
      dT -= ws.subtree_rotational_inertia[ws.coordinate_segment[k]] * ws.motion_angular[k];
    ws.zmp_jacobian(0, k) = (dT.z - dx * dF.y) * inv;
    ws.zmp_jacobian(1, k) = (-dT.x - dz * dF.y) * inv;
  }
  check_finite_result(ws.zmp_jacobian, "ZMP derivatives");
}

}  // namespace kinedyn
