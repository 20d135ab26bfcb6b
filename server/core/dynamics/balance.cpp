#include "core/dynamics/balance.hpp"

#include "core/common/error.hpp"
#include "core/dynamics/composite_inertia.hpp"

namespace kinedyn {

namespace {

int nearest_contact_segment(const Model& model, const DynamicsWorkspace& ws, int contact_count,
                            glm::dvec2 p) {
  int best = -1;
  double best_d = 1e300;
  for (int i = 0; i < contact_count; ++i) {
    const double d = glm::length(ws.contact_points[i] - p);
    if (d < best_d) best_d = d, best = model.sole[ws.contact_vertex[i]].segment;
  }
  return best;
}

}  // namespace

Balance evaluate_balance(const Model& model, const BodyState& state, const BodyAcceleration& acc,
                         const BodyLoads* loads, const BalanceOptions& options,
                         DynamicsWorkspace& ws) {
  if (!is_finite(options.contact_height)) throw Error("balance: contact_height must be finite");
  Balance b;
  if (options.zmp_jacobian) {
    b.zmp = zmp_derivatives(model, state, acc, loads, options.zmp_model, ws);
  } else {
    b.zmp = zero_moment_point(model, state, acc, loads, options.zmp_model, ws);
    if (b.zmp.valid) composite_inertias(model, loads, ws);  // whole_body_inertia_about below
  }
  b.polygon = support_polygon(model, options.contact_height, ws);
  b.supported = b.polygon.count > 0 && b.zmp.valid;
  if (!b.supported) return b;
  const PolygonPoint c = closest_point_in_polygon(b.polygon.vertices, b.zmp.point);
  b.balanced = c.inside;
  b.mmp = c.point;
  if (!c.inside) {
    b.edge_begin = b.polygon.sole_vertex[c.edge_begin];
    b.edge_end = b.polygon.sole_vertex[c.edge_end];
  }
  b.supporting_segment = nearest_contact_segment(model, ws, b.polygon.contact_count, b.mmp);
  const Vec3 p(b.mmp.x, 0.0, b.mmp.y);
  b.moment_about_mmp = support_moment(b.zmp, p);
  b.inertia_about_mmp = whole_body_inertia_about(ws, p);
  if (!b.balanced) {
    const Vec3 unbalanced(-b.moment_about_mmp.x, 0.0, -b.moment_about_mmp.z);
    b.tipping_acceleration = glm::inverse(b.inertia_about_mmp) * unbalanced;
  }
  return b;
}

}  // namespace kinedyn
