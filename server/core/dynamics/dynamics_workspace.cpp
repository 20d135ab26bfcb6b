#include "core/dynamics/dynamics_workspace.hpp"

namespace kinedyn {

namespace {

// Depth-first numbering over Segment::children, so that subtrees are intervals whatever the
// order of the segments in the model file (which only guarantees parent < child).
void number_subtrees(const Model& model, std::vector<int>& pre, std::vector<int>& last) {
  std::vector<int> stack{0};
  std::vector<size_t> next_child(model.segments.size(), 0);
  int counter = 0;
  pre[0] = counter++;
  while (!stack.empty()) {
    const int s = stack.back();
    const auto& kids = model.segments[s].children;
    if (next_child[s] < kids.size()) {
      const int c = kids[next_child[s]++];
      pre[c] = counter++;
      stack.push_back(c);
    } else {
      last[s] = counter - 1;
      stack.pop_back();
    }
  }
}

}  // namespace

DynamicsWorkspace::DynamicsWorkspace(const Model& model)
    : dof_count(model.dof_count()),
      segment_count(model.segment_count()),
      state(BodyState::standing(model)),
      acc(BodyAcceleration::zero(model)),
      zero_acc(BodyAcceleration::zero(model)),
      kin(model) {
  const size_t ns = model.segments.size();
  const int nv = coordinate_count();
  preorder.assign(ns, 0);
  subtree_last.assign(ns, 0);
  number_subtrees(model, preorder, subtree_last);
  coordinate_segment.assign(nv, 0);
  for (int d = 0; d < dof_count; ++d) coordinate_segment[velocity_index(d)] = model.dofs[d].segment;
  supporting_begin.assign(dof_count + 1, 0);
  for (int d = 0; d < dof_count; ++d) {
    supporting_begin[d] = static_cast<int>(supporting_coordinates.size());
    const int own = model.dofs[d].segment;
    for (int e = model.segments[own].first_dof; e <= d; ++e)
      supporting_coordinates.push_back(velocity_index(e));
    for (int s = model.segments[own].parent; s > 0; s = model.segments[s].parent)
      for (int e = model.segments[s].first_dof;
           e < model.segments[s].first_dof + model.segments[s].dof_count; ++e)
        supporting_coordinates.push_back(velocity_index(e));
  }
  supporting_begin[dof_count] = static_cast<int>(supporting_coordinates.size());

  com.assign(ns, Vec3(0.0));
  inertia.assign(ns, Mat3(0.0));
  inertia_bodies.assign(ns, MassProperties{});
  joint_force.assign(ns, Vec3(0.0));
  joint_moment.assign(ns, Vec3(0.0));
  subtree_mass.assign(ns, 0.0);
  subtree_first_moment.assign(ns, Vec3(0.0));
  subtree_inertia.assign(ns, Mat3(0.0));
  subtree_rotational_inertia.assign(ns, Mat3(0.0));
  motion_angular.assign(nv, Vec3(0.0));
  motion_linear.assign(nv, Vec3(0.0));
  momentum_linear.assign(nv, Vec3(0.0));
  momentum_angular.assign(nv, Vec3(0.0));

  tau = Eigen::VectorXd::Zero(nv);
  coriolis = Eigen::VectorXd::Zero(nv);
  gravity = Eigen::VectorXd::Zero(nv);
  external = Eigen::VectorXd::Zero(nv);
  H = Eigen::MatrixXd::Zero(nv, nv);
  zmp_jacobian = Eigen::Matrix<double, 2, Eigen::Dynamic>::Zero(2, nv);
  supported_tau = Eigen::VectorXd::Zero(nv);

  contact_points.assign(model.sole.size(), glm::dvec2(0.0));
  contact_vertex.assign(model.sole.size(), -1);
  hull_order.assign(model.sole.size(), 0);
  hull_index.assign(2 * model.sole.size() + 1, 0);
  hull_points.assign(model.sole.size(), glm::dvec2(0.0));
  hull_sole_vertex.assign(model.sole.size(), -1);
}

}  // namespace kinedyn
