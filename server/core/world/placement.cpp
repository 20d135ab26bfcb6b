#include "core/world/placement.hpp"

#include <cmath>

namespace kinedyn::world {

Placement Placement::from_heading(double heading, const Vec3& offset) {
  Placement p;
  p.rotation = Quat(std::cos(0.5 * heading), 0.0, std::sin(0.5 * heading), 0.0);
  p.offset = Vec3(offset.x, 0.0, offset.z);
  return p;
}

void state_to_world(const Placement& p, const BodyState& local, BodyState& world) {
  world.root_position = p.point_to_world(local.root_position);
  world.root_orientation = glm::normalize(p.rotation * local.root_orientation);
  world.root_linear_velocity = p.vector_to_world(local.root_linear_velocity);
  world.root_angular_velocity = p.vector_to_world(local.root_angular_velocity);
  world.q = local.q;
  world.qd = local.qd;
}

void state_to_local(const Placement& p, const BodyState& world, BodyState& local) {
  const Quat inv = glm::inverse(p.rotation);
  local.root_position = inv * (world.root_position - p.offset);
  local.root_orientation = glm::normalize(inv * world.root_orientation);
  local.root_linear_velocity = inv * world.root_linear_velocity;
  local.root_angular_velocity = inv * world.root_angular_velocity;
  local.q = world.q;
  local.qd = world.qd;
}

}  // namespace kinedyn::world
