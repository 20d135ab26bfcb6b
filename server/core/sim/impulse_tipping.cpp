#include "core/sim/impulse_tipping.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/dynamics/support_polygon.hpp"
#include "core/dynamics/zero_moment_point.hpp"
#include "core/sim/point_jacobian.hpp"

namespace kinedyn {

namespace {

using GroundImpulse = std::array<SupportImpulse, SupportingSegments::kMax>;

struct Wrench {
  Vec3 force{0.0};
  Vec3 moment{0.0};  // about the reference point
};

/// The ground's impulse summed over the supporting segments, as a wrench about `o`.
Wrench total_about(const GroundImpulse& g, int count, const Vec3& o) {
  Wrench w;
  for (int i = 0; i < count; ++i) {
    w.force += g[i].force;
    w.moment += g[i].moment + glm::cross(g[i].point - o, g[i].force);
  }
  return w;
}

/// Its moment about the ground line through q along e.
double moment_about_line(const GroundImpulse& g, int count, const Vec3& q, const Vec3& e) {
  return glm::dot(e, total_about(g, count, q).moment);
}

}  // namespace

TippingImpulse tip_from_impulse(const Model& model, BodyState& state, const BodyLoads* loads,
                                const Eigen::Ref<const Eigen::VectorXd>& f,
                                const ImpactSupport& options, InverseInertia& ws) {
  TippingImpulse none;
  if (!options.tipping || ws.support.count == 0 || ws.constraint_rows == 0) return none;
  GroundImpulse held{};
  const int count = support_impulses(ws, f, held);
  if (count == 0) return none;

  // 1. The centre of pressure of the held impulse plus the weight over the impact.
  double mass = model.mass;
  if (loads)
    for (const Load& l : loads->loads) mass += l.mass;
  const double weight = mass * -kGravity.y * options.duration;  // N·s
  const Vec3 com = ws.dynamics.kin.body_com;
  const Vec3 static_zmp(com.x, 0.0, com.z);
  Wrench w = total_about(held, count, static_zmp);
  w.force.y += weight;  // the weight's reaction acts at static_zmp: no moment about it
  // The ground would have to pull the figure down as a whole: it leaves the ground (the
  // callers release feet that would be pulled), there is no edge to tip about.
  if (!(w.force.y > 0.0)) return none;
  const glm::dvec2 cop(static_zmp.x + w.moment.z / w.force.y,
                       static_zmp.z - w.moment.x / w.force.y);
  const SupportPolygon polygon = support_polygon(model, options.contact_height, ws.dynamics);
  if (polygon.count == 0) return none;
  const PolygonPoint nearest = closest_point_in_polygon(polygon.vertices, cop);
  if (nearest.inside || !(nearest.distance > 0.0)) return none;

  // 2. The edge, and the rotation about it.
  const Vec3 q(nearest.point.x, 0.0, nearest.point.y);
  const glm::dvec2 out = (cop - nearest.point) / nearest.distance;  // outward, unit
  const Vec3 u(out.x, 0.0, out.y);
  const Vec3 e(u.z, 0.0, -u.x);  // up × u: a rotation about e turns the figure towards u
  // What the weight lets the ground hold about the edge: W times the static ZMP's distance
  // inside it (none when the centre of mass is already beyond the edge).
  const double hold = weight * std::max(0.0, -glm::dot(u, static_zmp - q));
  const double asked = moment_about_line(held, count, q, e);
  if (asked + hold >= 0.0) return none;

  // H T, T the unit rotation about (q, e): root velocity e × (root − q), root rate e.
  const Vec3 lin = glm::cross(e, state.root_position - q);
  Eigen::Matrix<double, 6, 1> T;
  T << lin.x, lin.y, lin.z, e.x, e.y, e.z;
  ws.rigid_momentum.noalias() = ws.dynamics.H.leftCols<6>() * T;
  GroundImpulse resisted{};
  support_impulses(ws, ws.rigid_momentum, resisted);
  const double per_rate = moment_about_line(resisted, count, q, e);
  if (!(per_rate < 0.0)) return none;  // a rigid rotation the ground would not resist
  const double rate = (asked + hold) / per_rate;
  if (!(rate > 0.0) || !std::isfinite(rate)) return none;

  // The held part takes only what the rotation leaves: Δu = M_c⁻¹ (f − ω H T).
  apply_inverse_inertia(ws, ws.rigid_momentum, ws.tip_correction);
  generalized_velocity(state, ws.velocity);
  ws.velocity -= rate * ws.tip_correction;
  set_generalized_velocity(ws.velocity, state);
  return TippingImpulse{true, q, e, rate};
}

}  // namespace kinedyn
