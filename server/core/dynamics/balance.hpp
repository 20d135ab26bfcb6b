#pragma once
// Balance of a supported figure (2.3.3, Figure 2.3): ZMP against the support polygon.  Inside,
// the figure is balanced and the supporting segment does not rotate.  Outside, the figure
// rotates about the minimum moment point (MMP, the polygon's closest point to the ZMP), driven
// by the moment the ground cannot supply there, with the whole body's rotational inertia about
// the MMP: I_MMP α = −T_h(MMP), T_h the horizontal part of the support moment (the ground can
// push but not pull; the vertical part is left to friction).
#include "core/dynamics/body_loads.hpp"
#include "core/dynamics/dynamics_workspace.hpp"
#include "core/dynamics/support_polygon.hpp"
#include "core/dynamics/zero_moment_point.hpp"

namespace kinedyn {

struct BalanceOptions {
  double contact_height = 0.005;  // m: sole vertices at or below this height touch the ground
  ZmpModel zmp_model = ZmpModel::PointMass;
  // false: the ZMP without its derivatives (zero_moment_point, then the composite inertias):
  // ws.zmp_jacobian and the coordinates' momenta are left as they were, for zmp_jacobian_of
  // when they turn out to be needed.  Everything in Balance is the same either way.
  bool zmp_jacobian = true;
};

struct Balance {
  Zmp zmp;                      // with ws.zmp_jacobian filled (zmp_derivatives) unless not asked
  SupportPolygon polygon;       // views into the workspace
  bool supported = false;       // some sole vertex touches the ground and the ZMP is defined
  bool balanced = false;        // supported and the ZMP is inside the polygon (Figure 2.3 (a))
  glm::dvec2 mmp{0.0};          // == zmp.point when balanced
  int edge_begin = -1;          // Model::sole indices of the polygon edge (or vertex, both equal)
  int edge_end = -1;            // the MMP lies on; -1 when balanced or unsupported
  int supporting_segment = -1;  // segment of the touching sole vertex nearest the MMP
  Vec3 moment_about_mmp{0.0};   // support moment T(MMP) (zero horizontal part when balanced)
  Mat3 inertia_about_mmp{0.0};  // whole-body rotational inertia about the MMP, world
  Vec3 tipping_acceleration{0.0};  // α about the MMP, world; zero when balanced / unsupported
};

/// Everything above for the given state and accelerations (FK, ZMP and its derivatives,
/// composite inertias, support polygon, MMP).
Balance evaluate_balance(const Model& model, const BodyState& state, const BodyAcceleration& acc,
                         const BodyLoads* loads, const BalanceOptions& options,
                         DynamicsWorkspace& ws);

}  // namespace kinedyn
