#include "core/sim/impulse_response.hpp"

#include <cmath>
#include <sstream>

#include "core/common/error.hpp"
#include "core/sim/capsule_distance.hpp"
#include "core/sim/point_jacobian.hpp"

namespace kinedyn {

namespace {

std::string describe(const Vec3& v) {
  std::ostringstream s;
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

// The message is built only when there is an error: the valid path allocates nothing.
[[noreturn]] void fail(const Model& model, int segment, const std::string& reason) {
  throw Error("impulse on segment '" + model.segments[segment].name + "': " + reason);
}

}  // namespace

int segment_index_or_throw(const Model& model, const std::string& name) {
  const int s = model.find_segment(name);
  if (s < 0) throw Error("unknown segment '" + name + "' (model '" + model.name + "')");
  return s;
}

ImpulseResult apply_impulse(const Model& model, BodyState& state, const BodyLoads* loads,
                            int segment, const Vec3& point, const Vec3& impulse,
                            const SupportingSegments& support, const ImpulseLimits& limits,
                            InverseInertia& ws, double joint_impedance) {
  limits.validate();
  if (segment < 0 || segment >= model.segment_count())
    throw Error("impulse: segment index " + std::to_string(segment) +
                " is out of range (the model has " + std::to_string(model.segment_count()) +
                " segments)");
  if (!is_finite(impulse)) fail(model, segment, "impulse " + describe(impulse) + " is not finite");
  if (!is_finite(point)) fail(model, segment, "point " + describe(point) + " is not finite");
  const double magnitude = glm::length(impulse);
  if (magnitude > limits.max_impulse)
    fail(model, segment,
         "|impulse| = " + std::to_string(magnitude) + " N·s exceeds the limit of " +
             std::to_string(limits.max_impulse) + " N·s");
  if (!prepare_inverse_inertia(model, state, loads, support, ws, joint_impedance))
    fail(model, segment, "the mass matrix is not positive definite");
  const Kinematics& kin = ws.dynamics.kin;
  // The point must be on (or near) the segment: a point far away would turn a small impulse
  // into a huge moment about the segment.
  const Capsule& cap = model.segments[segment].capsule;
  const Vec3 a = world_point(kin, segment, cap.p0), b = world_point(kin, segment, cap.p1);
  const SegmentClosest c = closest_points_of_segments(a, b, point, point);
  const double off = std::sqrt(c.distance2) - cap.radius;
  if (off > limits.max_point_distance)
    fail(model, segment,
         "point " + describe(point) + " is " + std::to_string(off) +
             " m from the segment's surface, beyond the limit of " +
             std::to_string(limits.max_point_distance) + " m");

  point_jacobian(model, kin, segment, point, ws.jacobian);
  const Eigen::Vector3d p(impulse.x, impulse.y, impulse.z);
  ws.generalized_impulse.noalias() = ws.jacobian.transpose() * p;  // Jᵀ p
  apply_inverse_inertia(ws, ws.generalized_impulse, ws.velocity_change);
  if (!ws.velocity_change.allFinite()) fail(model, segment, "the velocity change is not finite");

  generalized_velocity(state, ws.velocity);
  ws.velocity += ws.velocity_change;
  set_generalized_velocity(ws.velocity, state);

  ImpulseResult r;
  const Eigen::Vector3d du = ws.jacobian * ws.velocity_change;
  r.point_velocity_change = Vec3(du[0], du[1], du[2]);
  r.ground_count = support_impulses(ws, ws.generalized_impulse, r.ground);
  return r;
}

}  // namespace kinedyn
