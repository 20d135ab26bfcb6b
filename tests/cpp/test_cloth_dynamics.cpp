// Cloth dynamics (4.4): the integrators against closed forms and against each other, the
// elastic (eq. 4.1) and bending forces, Provot's constraint on elongated edges, attachments,
// air drag, and a hanging skirt coming to rest.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/cloth/cloth_forces.hpp"
#include "core/cloth/cloth_step.hpp"
#include "core/cloth/skirt.hpp"
#include "core/cloth/stretch_constraint.hpp"
#include "core/common/error.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;

namespace {

const ClothBodyFrame& standing() {
  static const ClothBodyFrame f = standing_body_frame(test::humanoid());
  return f;
}

/// A body frame with no capsules (nothing to collide with) and the standing segment poses,
/// optionally shifted by `offset`.
ClothBodyFrame empty_body(const Vec3& offset = Vec3(0.0)) {
  ClothBodyFrame f = standing();
  f.capsules.clear();
  for (SegmentPose& p : f.segments) p.origin += offset;
  return f;
}

ClothMaterial bare_material() {
  ClothMaterial m;
  m.edge_damping = m.k_bend = m.air_drag = m.air_friction = 0.0;
  return m;
}

ClothModel mesh_model(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& faces,
                      const std::vector<int>& pinned, const ClothMaterial& mat) {
  ClothMeshInput mesh;
  mesh.positions = x;
  mesh.faces = faces;
  if (!pinned.empty()) mesh.pins.push_back({"pelvis", pinned, 0});
  return build_cloth_model(mesh, test::humanoid(), standing(), mat, "test", "test");
}

/// Runs `frames` frames on a static body; returns the state.
ClothState run(const ClothModel& m, const ClothStepSettings& st, int frames,
               const ClothBodyFrame& body) {
  ClothState s = make_cloth_state(m, body);
  ClothWorkspace ws(m, static_cast<int>(body.capsules.size()));
  for (int k = 0; k < frames; ++k) step_cloth(m, st, body, body, s, ws);
  return s;
}

}  // namespace

TEST(ClothDynamics, FreeFallMatchesClosedForms) {
  // A free triangle at rest length: the springs exert nothing, only gravity acts.
  const ClothModel m = mesh_model({Vec3(0, 2, 0), Vec3(0.3, 2, 0), Vec3(0, 2, 0.3)}, {{0, 1, 2}},
                                  {}, bare_material());
  ClothStepSettings st;
  const int frames = 30;  // 1 s
  const double t = frames * st.frame_dt, g = 9.81, h = st.frame_dt / st.substeps;
  st.integrator = ClothIntegrator::RungeKutta4;
  ClothState s = run(m, st, frames, empty_body());
  // RK4 integrates a constant acceleration exactly.
  EXPECT_NEAR(s.x[0].y, 2.0 - 0.5 * g * t * t, 1e-10);
  EXPECT_NEAR(s.v[0].y, -g * t, 1e-10);
  // Semi-implicit Euler: v_n = -g n h, x_n = x_0 - g h² n (n + 1) / 2 = x_0 - g t (t + h) / 2.
  st.integrator = ClothIntegrator::Euler;
  s = run(m, st, frames, empty_body());
  EXPECT_NEAR(s.x[1].y, 2.0 - 0.5 * g * t * (t + h), 1e-10);
  EXPECT_NEAR(s.v[1].y, -g * t, 1e-10);
  EXPECT_NEAR(s.x[2].z, 0.3, 1e-12);
}

TEST(ClothDynamics, RungeKuttaIsFourthOrderAndEulerFirstOrder) {
  // One free particle held by two springs from two pinned ones, displaced from rest: a
  // nonlinear oscillator.  Errors against a fine RK4 solution at 2 s, halving the substep.
  ClothMaterial mat = bare_material();
  mat.k_elastic = 5.0;
  const ClothModel m0 = mesh_model({Vec3(-0.2, 1.2, 0.3), Vec3(0.2, 1.2, 0.3), Vec3(0, 1.0, 0.3)},
                                   {{0, 2, 1}}, {0, 1}, mat);
  ClothModel m = m0;
  m.edges[0].rest_length *= 0.8;  // the particle starts stretched away from rest
  ClothStepSettings st;
  st.gravity = Vec3(0.0);
  st.max_stretch = 10.0;  // the constraint stays out of the way
  auto final_x = [&](ClothIntegrator integrator, int substeps) {
    st.integrator = integrator;
    st.substeps = substeps;
    return run(m, st, 60, empty_body()).x[2];
  };
  const Vec3 ref = final_x(ClothIntegrator::RungeKutta4, 256);
  const double rk_coarse = glm::length(final_x(ClothIntegrator::RungeKutta4, 4) - ref);
  const double rk_fine = glm::length(final_x(ClothIntegrator::RungeKutta4, 8) - ref);
  EXPECT_GT(rk_coarse, 1e-9);  // the motion is not trivially integrated
  EXPECT_NEAR(std::log2(rk_coarse / rk_fine), 4.0, 0.4);
  const double eu_coarse = glm::length(final_x(ClothIntegrator::Euler, 32) - ref);
  const double eu_fine = glm::length(final_x(ClothIntegrator::Euler, 64) - ref);
  EXPECT_NEAR(std::log2(eu_coarse / eu_fine), 1.0, 0.3);
}

TEST(ClothForces, ElasticForceIsEquation41) {
  const ClothModel m = mesh_model({Vec3(0, 1, 0), Vec3(0.5, 1, 0), Vec3(0, 1.5, 0)}, {{0, 1, 2}},
                                  {}, bare_material());
  std::vector<Vec3> x = m.rest_positions;
  x[1] = Vec3(0.6, 1.0, 0.8);  // edge 0–1 stretched from 0.5 to 1.0
  const ClothEdge& e = m.edges[m.face_edges[0][0]];
  ASSERT_EQ(e.v[0], 0);
  ASSERT_EQ(e.v[1], 1);
  const Vec3 f = edge_elastic_force(m, e, x);
  // k (|d| - L) d / |d| = 8 * (1.0 - 0.5) * (0.6, 0, 0.8)
  EXPECT_NEAR(f.x, 8.0 * 0.5 * 0.6, 1e-14);
  EXPECT_NEAR(f.y, 0.0, 1e-14);
  EXPECT_NEAR(f.z, 8.0 * 0.5 * 0.8, 1e-14);
}

TEST(ClothForces, BendingUnfoldsAHingeAndConservesMomentum) {
  // Edge x3–x4 along X, tips x1 (+Y side) and x2 (-Y side): flat at rest.
  const Vec3 x3(0, 0, 0), x4(1, 0, 0);
  const double rest = 0.0;
  for (double fold : {-0.6, -0.2, 0.3, 0.9}) {
    const Vec3 x1(0.4, std::cos(fold), std::sin(fold)), x2(0.6, -1.0, 0.0);
    Vec3 f1, f2, f3, f4;
    ASSERT_TRUE(bending_forces(0.01, rest, x1, x2, x3, x4, f1, f2, f3, f4));
    const Vec3 sum = f1 + f2 + f3 + f4;
    const Vec3 torque =
        glm::cross(x1, f1) + glm::cross(x2, f2) + glm::cross(x3, f3) + glm::cross(x4, f4);
    EXPECT_NEAR(glm::length(sum), 0.0, 1e-15);
    EXPECT_NEAR(glm::length(torque), 0.0, 1e-15);
    // The tip is pushed back towards the flat configuration (z towards 0 at y > 0).
    EXPECT_LT(f1.z * std::sin(fold), 0.0) << fold;
  }
  // At rest there is no force.
  Vec3 f1, f2, f3, f4;
  ASSERT_TRUE(bending_forces(0.01, 0.0, Vec3(0.4, 1, 0), Vec3(0.6, -1, 0), x3, x4, f1, f2, f3, f4));
  EXPECT_EQ(glm::length(f1) + glm::length(f2) + glm::length(f3) + glm::length(f4), 0.0);
}

TEST(ClothConstraint, ElongatedEdgesAreShortenedShortOnesLeftAlone) {
  const ClothModel m = mesh_model({Vec3(0, 1, 0), Vec3(0.5, 1, 0), Vec3(0, 1.5, 0)}, {{0, 1, 2}},
                                  {0}, bare_material());
  std::vector<Vec3> x = m.rest_positions, v(3, Vec3(0.0));
  x[1] = Vec3(0.8, 1.0, 0.0);  // edge 0–1: 0.8 for L = 0.5, end 0 pinned
  x[2] = Vec3(0.0, 1.3, 0.0);  // edge 0–2: shortened to 0.3
  v[1] = Vec3(2.0, 0.5, 0.0);  // separating along the edge at 2 m/s
  v[2] = Vec3(0.0, -1.0, 0.0);
  EXPECT_EQ(constrain_elongated_edges(m, 0.1, 3, x, v), 1);
  EXPECT_EQ(x[0], m.rest_positions[0]);  // attached: does not move
  EXPECT_NEAR(x[1].x, 0.55, 1e-12);      // pulled to (1 + 0.1) L
  EXPECT_NEAR(v[1].x, 0.0, 1e-12);       // no longer separating; the rest is kept
  EXPECT_NEAR(v[1].y, 0.5, 1e-12);
  EXPECT_NEAR(v[2].y, -1.0, 1e-15);
  // Edge 1–2 (rest √0.5) is now √(0.55² + 0.3²) ≈ 0.63 < 0.707: not elongated; 0–2 short.
  EXPECT_NEAR(x[2].y, 1.3, 1e-15);
  EXPECT_LE(max_edge_stretch(m, x), 1.1 + 1e-12);
}

TEST(ClothConstraint, LimitsTableHoldsTheMovableEdgesInOrderAndIsRebuiltInPlace) {
  // The skirt's waist ring (8 particles, 8 edges) is pinned: those edges cannot be moved.
  const ClothModel skirt = make_skirt(test::humanoid(), standing());
  ClothWorkspace ws(skirt);
  ASSERT_EQ(ws.stretch.max_stretch, -1.0);  // built by the first step, for its max_stretch
  build_stretch_limits(skirt, 0.05, ws.stretch);
  ASSERT_EQ(ws.stretch.edges.size(), 174u - 8u);
  size_t k = 0;
  for (const ClothEdge& e : skirt.edges) {
    if (skirt.inv_mass[e.v[0]] + skirt.inv_mass[e.v[1]] == 0.0) continue;
    const StretchLimits::Edge& t = ws.stretch.edges[k++];
    EXPECT_EQ(t.a, e.v[0]);
    EXPECT_EQ(t.b, e.v[1]);
    EXPECT_EQ(t.limit, 1.05 * e.rest_length);
    EXPECT_EQ(t.limit2, t.limit * t.limit);
  }
  const auto* storage = ws.stretch.edges.data();
  build_stretch_limits(skirt, 0.2, ws.stretch);  // another setting: same storage
  EXPECT_EQ(ws.stretch.edges.data(), storage);
  EXPECT_EQ(ws.stretch.max_stretch, 0.2);
  k = 0;
  for (const ClothEdge& e : skirt.edges) {
    if (skirt.inv_mass[e.v[0]] + skirt.inv_mass[e.v[1]] > 0.0) {
      EXPECT_EQ(ws.stretch.edges[k++].limit, 1.2 * e.rest_length);
    }
  }
}

TEST(ClothDynamics, AttachedParticlesFollowTheirSegment) {
  const ClothModel skirt = make_skirt(test::humanoid(), standing());
  ClothStepSettings st;
  ClothState s = make_cloth_state(skirt, standing());
  ClothWorkspace ws(skirt, static_cast<int>(standing().capsules.size()));
  ClothBodyFrame moved = standing();
  const Vec3 d(0.05, 0.01, -0.03);
  for (SegmentPose& p : moved.segments) p.origin += d;
  for (BodyCapsule& c : moved.capsules) c.p0 += d, c.p1 += d;
  step_cloth(skirt, st, standing(), moved, s, ws);
  for (const ClothAttachment& a : skirt.attachments) {
    EXPECT_NEAR(glm::length(s.x[a.particle] - (skirt.rest_positions[a.particle] + d)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(s.v[a.particle] - d / st.frame_dt), 0.0, 1e-9);
  }
}

TEST(ClothDynamics, HangingSkirtComesToRestWithinItsStretchLimit) {
  const ClothModel skirt = make_skirt(test::humanoid(), standing());
  for (ClothIntegrator integrator : {ClothIntegrator::Euler, ClothIntegrator::RungeKutta4}) {
    ClothStepSettings st;
    st.integrator = integrator;
    ClothState s = make_cloth_state(skirt, standing());
    ClothWorkspace ws(skirt, static_cast<int>(standing().capsules.size()));
    ClothStepReport report;
    for (int k = 0; k < 600; ++k) step_cloth(skirt, st, standing(), standing(), s, ws, &report);
    // At rest: the particles no longer move over a frame.  (Their velocities need not be 0:
    // where the stretch limit holds an edge, each substep's fall is undone by the constraint.)
    const std::vector<Vec3> before = s.x;
    step_cloth(skirt, st, standing(), standing(), s, ws, &report);
    double speed = 0.0;
    for (int i = 0; i < skirt.particle_count(); ++i)
      speed = std::max(speed, glm::length(s.x[i] - before[i]) / st.frame_dt);
    EXPECT_LT(speed, 1e-3) << integrator_name(integrator);
    EXPECT_LE(report.max_stretch, 1.0 + st.max_stretch + 0.01) << integrator_name(integrator);
    EXPECT_LT(report.max_penetration, 1e-9);
    // It hangs: the hem went down from its rest height, not up.
    EXPECT_LT(s.x[65].y, skirt.rest_positions[65].y + 1e-3);
  }
}

TEST(ClothDynamics, WindPushesTheClothDownwind) {
  const ClothModel skirt = make_skirt(test::humanoid(), standing());
  auto mean_x = [&](const Vec3& wind) {
    ClothStepSettings st;
    st.wind = wind;
    const ClothState s = run(skirt, st, 60, standing());
    double sum = 0.0;
    for (const Vec3& p : s.x) sum += p.x;
    return sum / s.x.size();
  };
  const double calm = mean_x(Vec3(0.0)), windy = mean_x(Vec3(4.0, 0.0, 0.0));
  EXPECT_NEAR(calm, 0.0, 2e-3);  // the skirt and body are left–right symmetric
  EXPECT_GT(windy - calm, 0.02);
}

TEST(ClothDynamics, MismatchedBodyFramesAreAnError) {
  const ClothModel skirt = make_skirt(test::humanoid(), standing());
  ClothStepSettings st;
  ClothState s = make_cloth_state(skirt, standing());
  ClothWorkspace ws(skirt);
  EXPECT_THROW(step_cloth(skirt, st, standing(), empty_body(), s, ws), Error);
  ClothStepSettings bad;
  bad.substeps = 0;
  EXPECT_THROW(validate_step_settings(bad, "x"), Error);
}
