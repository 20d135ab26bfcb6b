#pragma once
// Every buffer the dynamics algorithms need, sized once from a Model (as Pinocchio's Data):
// after construction no algorithm in core/dynamics allocates.  One workspace per thread (or
// per character); it holds the results of the last call of each algorithm, documented with
// the function that writes them.
#include <Eigen/Core>
#include <vector>

#include "core/dynamics/generalized_coordinates.hpp"
#include "core/kinematics/forward_kinematics.hpp"

namespace kinedyn {

struct DynamicsWorkspace {
  explicit DynamicsWorkspace(const Model& model);

  int dof_count = 0;  // n
  int segment_count = 0;
  int coordinate_count() const { return kRootDofs + dof_count; }

  // Staging for the calls that take flat vectors or a fixed base (state copied, roots zeroed).
  BodyState state;
  BodyAcceleration acc;
  BodyAcceleration zero_acc;

  Kinematics kin;

  // Topology: segment a is an ancestor of (or equal to) b iff
  // preorder[a] <= preorder[b] <= subtree_last[a] (depth-first numbering).
  std::vector<int> preorder, subtree_last;
  // The segment whose subtree each generalized coordinate moves (0, the pelvis, for the root's).
  std::vector<int> coordinate_segment;
  // Per joint DOF d, the joint coordinates whose subtree contains d's: the DOFs before it (and
  // itself) in its joint, then every DOF of the joints up the chain, as generalized indices in
  // supporting_coordinates[supporting_begin[d], supporting_begin[d + 1]).  The mass matrix's
  // nonzero joint entries are exactly these pairs.
  std::vector<int> supporting_begin, supporting_coordinates;

  // Per segment, world frame, with loads: centre of mass and central inertia R I Rᵀ.
  std::vector<Vec3> com;
  std::vector<Mat3> inertia;
  // What com and inertia were last computed from: the positions of kin (their serial) and the
  // segments' mass properties with loads, so that update_segment_inertias does not compute them
  // again for the same inputs (inverse dynamics, the ZMP and the mass matrix of one step all
  // ask for them).
  std::uint64_t inertia_positions_serial = 0;  // 0: never computed
  bool inertia_loaded = false;                 // computed with loads (inertia_bodies)
  std::vector<MassProperties> inertia_bodies;

  // Newton–Euler (inverse_dynamics.hpp): per segment the force and the moment about the segment
  // origin that its parent exerts on its subtree through the joint.
  std::vector<Vec3> joint_force, joint_moment;

  // Composite bodies (composite_inertia.hpp), per segment's subtree, world frame, relative to
  // the pelvis origin o0: mass, first moment Σ m (c - o0), rotational inertia about o0 of the
  // rigid segments Σ [R I Rᵀ + m (|d|² I - d dᵀ)] with d = c - o0, and the part of it that is the
  // segments' own central inertias Σ R I Rᵀ (what the point-mass ZMP leaves out).
  std::vector<double> subtree_mass;
  std::vector<Vec3> subtree_first_moment;
  std::vector<Mat3> subtree_inertia;
  std::vector<Mat3> subtree_rotational_inertia;
  // Per generalized coordinate k: the twist of a unit rate of k (angular ω, velocity of the
  // point o0), and the momentum it gives the subtree it moves (linear L, angular K about o0,
  // rigid segments).  H(j, k) = ω_j·K_k + v_j·L_k when j moves a superset of k's subtree.
  std::vector<Vec3> motion_angular, motion_linear;
  std::vector<Vec3> momentum_linear, momentum_angular;

  // Results.
  Eigen::VectorXd tau;       // inverse_dynamics: 6 + n, generalized_coordinates.hpp layout
  Eigen::VectorXd coriolis;  // bias_terms: C(θ, θ̇)
  Eigen::VectorXd gravity;   // bias_terms: G(θ)
  Eigen::VectorXd external;  // bias_terms: F(θ) (external forces)
  Eigen::MatrixXd H;  // mass_matrix: (6 + n) × (6 + n), symmetric; read only (the zero entries
                      // between branches are set once, here, and never rewritten)
  bool H_has_root = false;  // whether H's root rows hold the last floating-base values
  Eigen::Matrix<double, 2, Eigen::Dynamic> zmp_jacobian;  // zmp_derivatives: rows x, z
  Eigen::VectorXd supported_tau;  // double_support: τ with the root wrench carried by the feet

  // Support polygon (support_polygon.hpp): ground points (x, z) of the touching sole vertices
  // and their convex hull.
  std::vector<glm::dvec2> contact_points;
  std::vector<int> contact_vertex;  // index into Model::sole
  std::vector<int> hull_order;      // scratch: sort order
  std::vector<int> hull_index;      // scratch: chain (indices into contact_points)
  std::vector<glm::dvec2> hull_points;
  std::vector<int> hull_sole_vertex;  // index into Model::sole
};

/// True when segment a is b or one of its ancestors.
inline bool is_ancestor_or_self(const DynamicsWorkspace& ws, int a, int b) {
  return ws.preorder[a] <= ws.preorder[b] && ws.preorder[b] <= ws.subtree_last[a];
}

}  // namespace kinedyn
