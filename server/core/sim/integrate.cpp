#include "core/sim/integrate.hpp"

#include <algorithm>

#include "core/math/rotation.hpp"

namespace kinedyn {

void integrate_euler(const BodyAcceleration& acc, double dt, BodyState& s) {
  s.qd += acc.qdd * dt;
  s.q += s.qd * dt;
  s.root_linear_velocity += acc.root_linear * dt;
  s.root_position += s.root_linear_velocity * dt;
  s.root_angular_velocity += acc.root_angular * dt;
  s.root_orientation =
      glm::normalize(quat_from_rotation_vector(s.root_angular_velocity * dt) * s.root_orientation);
}

int apply_joint_limits(const Model& model, BodyState& s) {
  int stopped = 0;
  for (int d = 0; d < model.dof_count(); ++d) {
    const Dof& dof = model.dofs[d];
    if (s.q[d] > dof.upper) {
      s.q[d] = dof.upper;
      s.qd[d] = std::min(s.qd[d], 0.0);
      ++stopped;
    } else if (s.q[d] < dof.lower) {
      s.q[d] = dof.lower;
      s.qd[d] = std::max(s.qd[d], 0.0);
      ++stopped;
    }
  }
  return stopped;
}

}  // namespace kinedyn
