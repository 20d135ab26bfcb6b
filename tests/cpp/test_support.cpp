// Support polygon, MMP and tipping (2.3.3): convex hull and closest point on degenerate inputs
// (nothing, one point, collinear, duplicates, the ZMP inside), the humanoid's feet on the
// ground, the whole-body inertia about the MMP against a direct sum, and the direction a
// statically unbalanced figure tips.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/common/error.hpp"
#include "core/dynamics/balance.hpp"
#include "core/dynamics/support_polygon.hpp"
#include "core/math/rotation.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;
using P = glm::dvec2;

namespace {

std::vector<P> hull_of(const std::vector<P>& pts) {
  std::vector<int> order(pts.size()), chain(2 * pts.size() + 1);
  const int n = convex_hull(pts, order, chain);
  std::vector<P> out;
  for (int i = 0; i < n; ++i) out.push_back(pts[chain[i]]);
  return out;
}

double turn(P a, P b, P c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

}  // namespace

TEST(ConvexHull, SquareWithInteriorAndEdgePoints) {
  const std::vector<P> pts{{0, 0}, {1, 0},   {0.5, 0.5}, {1, 1},
                           {0, 1}, {0.5, 0}, {0.2, 0.7}, {1, 1}};
  const std::vector<P> h = hull_of(pts);
  ASSERT_EQ(h.size(), 4u);  // the edge midpoint, the duplicate and the interior points dropped
  for (size_t i = 0; i < h.size(); ++i) EXPECT_GT(turn(h[i], h[(i + 1) % 4], h[(i + 2) % 4]), 0.0);
  for (P corner : {P(0, 0), P(1, 0), P(1, 1), P(0, 1)})
    EXPECT_NE(std::find(h.begin(), h.end(), corner), h.end());
}

TEST(ConvexHull, DegenerateInputs) {
  EXPECT_EQ(hull_of({}).size(), 0u);
  EXPECT_EQ(hull_of({{0.3, 0.2}}).size(), 1u);
  EXPECT_EQ(hull_of({{0.3, 0.2}, {0.3, 0.2}, {0.3, 0.2}}).size(), 1u);
  const std::vector<P> line = hull_of({{0, 0}, {2, 1}, {1, 0.5}, {0.5, 0.25}, {2, 1}});
  ASSERT_EQ(line.size(), 2u);  // collinear: the two extremes
  EXPECT_EQ(line[0], P(0, 0));
  EXPECT_EQ(line[1], P(2, 1));
  EXPECT_EQ(hull_of({{0, 0}, {1, 1}}).size(), 2u);
}

TEST(ClosestPoint, InsideOutsideAndDegeneratePolygons) {
  const std::vector<P> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  PolygonPoint c = closest_point_in_polygon(square, P(0.3, 0.6));
  EXPECT_TRUE(c.inside);
  EXPECT_EQ(c.point, P(0.3, 0.6));
  c = closest_point_in_polygon(square, P(1.0, 0.4));  // on the boundary counts as inside
  EXPECT_TRUE(c.inside);
  c = closest_point_in_polygon(square, P(1.5, 0.4));  // beyond an edge: projected onto it
  EXPECT_FALSE(c.inside);
  EXPECT_NEAR(c.point.x, 1.0, 1e-15);
  EXPECT_NEAR(c.point.y, 0.4, 1e-15);
  EXPECT_NEAR(c.distance, 0.5, 1e-15);
  EXPECT_EQ(c.edge_begin, 1);
  EXPECT_EQ(c.edge_end, 2);
  c = closest_point_in_polygon(square, P(2.0, -1.0));  // beyond a corner: the corner
  EXPECT_EQ(c.point, P(1.0, 0.0));
  EXPECT_EQ(c.edge_begin, 1);
  EXPECT_EQ(c.edge_end, 1);
  // One foot's edge only (a segment) and a single contact point.
  const std::vector<P> seg{{0, 0}, {0, 2}};
  c = closest_point_in_polygon(seg, P(0.5, 1.0));
  EXPECT_FALSE(c.inside);
  EXPECT_EQ(c.point, P(0.0, 1.0));
  c = closest_point_in_polygon(seg, P(0.0, 1.5));
  EXPECT_TRUE(c.inside);
  c = closest_point_in_polygon(std::vector<P>{{0.1, 0.2}}, P(1.1, 0.2));
  EXPECT_EQ(c.point, P(0.1, 0.2));
  EXPECT_NEAR(c.distance, 1.0, 1e-15);
  EXPECT_THROW(closest_point_in_polygon(std::vector<P>{}, P(0, 0)), Error);
}

TEST(SupportPolygon, StandingOnBothFeetAndOnOne) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  BodyState s = BodyState::standing(m);
  forward_kinematics(m, s, ws.kin);
  SupportPolygon poly = support_polygon(m, 0.005, ws);
  EXPECT_EQ(poly.contact_count, 12);
  // Both feet: heels and toe tips of the two feet span the hull (outer corners only).
  EXPECT_GE(poly.count, 4);
  double min_x = 1e9, max_x = -1e9;
  for (const P& v : poly.vertices) min_x = std::min(min_x, v.x), max_x = std::max(max_x, v.x);
  EXPECT_LT(min_x, -0.1);  // right foot (−x)
  EXPECT_GT(max_x, 0.1);   // left foot

  s.q[m.find_dof("l_hip_x")] = -0.6;  // left leg swung forward: off the ground
  forward_kinematics(m, s, ws.kin);
  poly = support_polygon(m, 0.005, ws);
  EXPECT_EQ(poly.contact_count, 6);
  for (int v : poly.sole_vertex) {
    const int seg = m.sole[v].segment;
    EXPECT_TRUE(seg == m.find_segment("r_foot") || seg == m.find_segment("r_toes"));
  }
  s.root_position.y += 0.5;  // jumping: no support
  forward_kinematics(m, s, ws.kin);
  EXPECT_EQ(support_polygon(m, 0.005, ws).count, 0);
}

// A figure rocked back on its heels touches the ground only along the heels' edge; the
// footprint it comes back down on is still the whole of both soles (support_polygon.hpp).
TEST(SoleFootprint, ATiltedFigureKeepsTheFootprintOfItsSoles) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  BodyState s = BodyState::standing(m);
  // Rotate the standing figure 0.1 rad backward about its heels' edge (z = −0.05 under the
  // ankles), as the Tipping regime does.
  const Vec3 pivot(0.0, 0.0, -0.05);
  const Quat q = quat_from_rotation_vector(Vec3(-0.1, 0.0, 0.0));
  s.root_position = pivot + to_mat3(q) * (s.root_position - pivot);
  s.root_orientation = q * s.root_orientation;
  forward_kinematics(m, s, ws.kin);
  const SupportPolygon touching = support_polygon(m, 0.005, ws);
  ASSERT_EQ(touching.count, 2);  // the heels' edge
  for (const P& v : touching.vertices) EXPECT_NEAR(v.y, -0.05, 1e-3);

  std::vector<unsigned char> feet(m.segments.size(), 0);
  for (const char* f : {"r_foot", "r_toes", "l_foot", "l_toes"}) feet[m.find_segment(f)] = 1;
  SoleFootprint fp(m);
  sole_footprint(m, ws.kin, feet, fp);
  ASSERT_GE(fp.count, 4);
  double min_z = 1e9, max_z = -1e9, min_x = 1e9, max_x = -1e9;
  for (const P& v : fp.polygon()) {
    min_z = std::min(min_z, v.y), max_z = std::max(max_z, v.y);
    min_x = std::min(min_x, v.x), max_x = std::max(max_x, v.x);
  }
  // Heel to toe tip (0.258 m flat) foreshortened by cos 0.1, both feet across.
  EXPECT_NEAR(min_z, -0.05, 1e-3);
  EXPECT_NEAR(max_z - min_z, 0.258 * std::cos(0.1), 2e-3);
  EXPECT_NEAR(min_x, -0.135, 1e-6);
  EXPECT_NEAR(max_x, 0.135, 1e-6);
  // A ZMP 3 cm in front of the heels is off the touching edge but over the footprint: the
  // soles come back down (the simulator's Tipping branch), the balance control has nothing to do.
  EXPECT_FALSE(closest_point_in_polygon(touching.vertices, P(0.0, -0.02)).inside);
  EXPECT_TRUE(closest_point_in_polygon(fp.polygon(), P(0.0, -0.02)).inside);

  // Only the right foot marked: its sole alone.
  std::fill(feet.begin(), feet.end(), 0);
  feet[m.find_segment("r_foot")] = 1;
  sole_footprint(m, ws.kin, feet, fp);
  for (const P& v : fp.polygon()) EXPECT_LT(v.x, -0.04);
  EXPECT_THROW(sole_footprint(m, ws.kin, std::span<const unsigned char>(feet.data(), 2), fp),
               Error);
}

TEST(Balance, StandingIsBalanced) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  const Balance b = evaluate_balance(m, BodyState::standing(m), BodyAcceleration::zero(m), nullptr,
                                     BalanceOptions{}, ws);
  EXPECT_TRUE(b.supported);
  EXPECT_TRUE(b.balanced);
  EXPECT_EQ(b.mmp, b.zmp.point);
  EXPECT_EQ(b.edge_begin, -1);
  EXPECT_EQ(b.tipping_acceleration, Vec3(0.0));
  EXPECT_NEAR(b.moment_about_mmp.x, 0.0, 1e-9);
  EXPECT_NEAR(b.moment_about_mmp.z, 0.0, 1e-9);
}

TEST(Balance, LeaningForwardTipsAboutTheToesWithTheWholeBodyInertia) {
  // The whole body leans 20° forward about the ankles (pelvis pitched, ankles compensating so
  // that the feet stay flat on the ground): statically, the ZMP (the centre of mass) is ahead of
  // the toes, so the figure tips forward about the MMP on the front edge of the polygon.
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  BodyState s = BodyState::standing(m);
  const double lean = 0.35;
  s.root_orientation = glm::angleAxis(lean, Vec3(1.0, 0.0, 0.0));
  s.q[m.find_dof("r_ankle_x")] = -lean;
  s.q[m.find_dof("l_ankle_x")] = -lean;
  forward_kinematics(m, s, ws.kin);
  double lowest = 1e9;
  for (const SoleVertex& v : m.sole)
    lowest = std::min(lowest, world_point(ws.kin, v.segment, v.point).y);
  s.root_position.y -= lowest;
  const Balance b =
      evaluate_balance(m, s, BodyAcceleration::zero(m), nullptr, BalanceOptions{}, ws);
  ASSERT_TRUE(b.supported);
  ASSERT_FALSE(b.balanced);
  double front = -1e9;
  for (const P& v : b.polygon.vertices) front = std::max(front, v.y);
  EXPECT_GT(b.zmp.point.y, front);
  EXPECT_NEAR(b.mmp.y, front, 1e-12);
  EXPECT_NE(b.edge_begin, -1);
  const int seg = b.supporting_segment;
  EXPECT_TRUE(seg == m.find_segment("r_toes") || seg == m.find_segment("l_toes"));
  EXPECT_EQ(b.polygon.contact_count, 12);
  // Static: the support moment about the MMP is the weight's lever arm; tipping forward is a
  // positive rotation about +x (the head moves toward +z).
  const Vec3 c = ws.kin.body_com;
  EXPECT_NEAR(b.moment_about_mmp.x, -(c.z - b.mmp.y) * 70.0 * 9.81, 1e-9);
  EXPECT_GT(b.tipping_acceleration.x, 0.0);
  // Inertia about the MMP against a direct sum over the segments.
  const Vec3 p(b.mmp.x, 0.0, b.mmp.y);
  Mat3 direct(0.0);
  for (int i = 0; i < m.segment_count(); ++i) {
    const auto& body = m.segments[i].body;
    const Vec3 d = world_point(ws.kin, i, body.com) - p;
    const Mat3& r = ws.kin.rotation[i];
    direct += r * body.inertia * glm::transpose(r);
    for (int a = 0; a < 3; ++a)
      for (int e = 0; e < 3; ++e)
        at(direct, a, e) += body.mass * ((a == e ? glm::dot(d, d) : 0.0) - d[a] * d[e]);
  }
  for (int a = 0; a < 3; ++a)
    for (int e = 0; e < 3; ++e) EXPECT_NEAR(at(b.inertia_about_mmp, a, e), at(direct, a, e), 1e-10);
  // And α solves I α = −T_h.
  const Vec3 back = b.inertia_about_mmp * b.tipping_acceleration;
  EXPECT_NEAR(back.x, -b.moment_about_mmp.x, 1e-9);
  EXPECT_NEAR(back.y, 0.0, 1e-9);
  EXPECT_NEAR(back.z, -b.moment_about_mmp.z, 1e-9);
}

TEST(Balance, AirborneIsUnsupported) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  BodyState s = BodyState::standing(m);
  s.root_position.y += 0.3;
  const Balance b =
      evaluate_balance(m, s, BodyAcceleration::zero(m), nullptr, BalanceOptions{}, ws);
  EXPECT_FALSE(b.supported);
  EXPECT_FALSE(b.balanced);
  EXPECT_EQ(b.polygon.count, 0);
  BalanceOptions bad;
  bad.contact_height = std::nan("");
  EXPECT_THROW(evaluate_balance(m, s, BodyAcceleration::zero(m), nullptr, bad, ws), Error);
}
