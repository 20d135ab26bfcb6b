#include "core/sim/ground_depenetration.hpp"

#include <algorithm>

#include "core/dynamics/generalized_coordinates.hpp"
#include "core/math/rotation.hpp"
#include "core/sim/integrate.hpp"

namespace kinedyn {

namespace {

// rad: no joint is turned further than this by one step's depenetration (the displacement is
// linearized; a light limb's large Λ K would otherwise turn it past any physical pose).
constexpr double kMaxJointDisplacement = 0.3;

// Holds the joint part of Δx within what the joints' limits and the linearization allow.
void project(const Model& model, const BodyState& s, Eigen::VectorXd& dx) {
  for (int d = 0; d < model.dof_count(); ++d) {
    const Dof& dof = model.dofs[d];
    const double lo = std::max(dof.lower - s.q[d], -kMaxJointDisplacement);
    const double hi = std::min(dof.upper - s.q[d], kMaxJointDisplacement);
    double& x = dx[kRootDofs + d];
    x = std::clamp(x, std::min(lo, 0.0), std::max(hi, 0.0));
  }
}

}  // namespace

bool ground_depenetration(const Model& model, const BodyState& state,
                          std::span<const Contact> contacts, std::span<ContactRow> rows,
                          std::span<const int> indices, int figure, int iterations,
                          Eigen::VectorXd& dx) {
  dx.setZero();
  bool deep = false;
  for (int k : indices) {
    rows[k].lift = 0.0;
    const Contact& c = contacts[k];
    deep = deep || (c.figure_b == kGround && c.figure_a == figure && rows[k].active && c.depth > 0);
  }
  if (!deep) return false;
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    for (int k : indices) {
      const Contact& c = contacts[k];
      ContactRow& r = rows[k];
      if (c.figure_b != kGround || c.figure_a != figure || !r.active) continue;
      // Normal displacement of the contact's material point: nᵀ J Δx (the ground's n is +y).
      const double moved = r.Jt_a.col(1).dot(dx);
      const double lift = std::max(0.0, r.lift + (c.depth - moved) / r.w_normal);
      const double d = lift - r.lift;
      if (d == 0.0) continue;
      r.lift = lift;
      dx.noalias() += d * r.K_a.col(1);
      // A joint at its limit does not turn on (projected Gauss–Seidel: the sweeps that follow
      // see the point moved only by the joints that can, and ask them for more).
      project(model, state, dx);
      changed = true;
    }
    if (!changed) break;
  }
  return true;
}

void displace_state(const Model& model, const Eigen::VectorXd& dx, BodyState& s) {
  s.root_position += Vec3(dx[0], dx[1], dx[2]);
  s.root_orientation =
      glm::normalize(quat_from_rotation_vector(Vec3(dx[3], dx[4], dx[5])) * s.root_orientation);
  s.q += dx.tail(s.q.size());
  apply_joint_limits(model, s);
}

}  // namespace kinedyn
