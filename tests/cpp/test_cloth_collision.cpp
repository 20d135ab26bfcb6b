// Cloth–body collision (4.4.4): closest-point geometry against brute force, vertex and face
// corrections, the tangential-velocity contact constraint, and 10,000 frames of a body in
// random motion with no NaN and no particle left inside a capsule.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/cloth/capsule_geometry.hpp"
#include "core/cloth/cloth_step.hpp"
#include "core/cloth/obj_import.hpp"
#include "core/cloth/skirt.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;

namespace {

const ClothBodyFrame& standing() {
  static const ClothBodyFrame f = standing_body_frame(test::humanoid());
  return f;
}

Vec3 random_vec(std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Vec3(u(rng), u(rng), u(rng)) * scale;
}

/// A body frame with the standing segments and only the given capsules.
ClothBodyFrame frame_with(const std::vector<BodyCapsule>& capsules) {
  ClothBodyFrame f = standing();
  f.capsules = capsules;
  return f;
}

ClothModel free_triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
  ClothMeshInput mesh;
  mesh.positions = {a, b, c};
  mesh.faces = {{0, 1, 2}};
  return build_cloth_model(mesh, test::humanoid(), standing(), {}, "test", "test");
}

double segment_triangle_distance(const BodyCapsule& cap, const std::vector<Vec3>& x) {
  Vec3 s, t;
  return std::sqrt(closest_segment_triangle(cap.p0, cap.p1, x[0], x[1], x[2], s, t));
}

}  // namespace

TEST(CapsuleGeometry, SegmentSegmentMatchesBruteForce) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 p1 = random_vec(rng), q1 = random_vec(rng), p2 = random_vec(rng);
    // Every fourth pair is parallel, the hard case for the closed form.
    const Vec3 q2 = trial % 4 == 0 ? p2 + (q1 - p1) * 0.7 : random_vec(rng);
    double s = 0, t = 0;
    closest_between_segments(p1, q1, p2, q2, s, t);
    const double d = glm::length((p1 + (q1 - p1) * s) - (p2 + (q2 - p2) * t));
    double brute = 1e9;
    for (int i = 0; i <= 400; ++i)
      for (int j = 0; j <= 400; ++j)
        brute = std::min(
            brute, glm::length((p1 + (q1 - p1) * (i / 400.0)) - (p2 + (q2 - p2) * (j / 400.0))));
    EXPECT_LE(d, brute + 1e-12);
    EXPECT_GE(d, brute - 0.01);  // the grid's resolution
  }
}

TEST(CapsuleGeometry, SegmentTriangleMatchesBruteForceAndDetectsPiercing) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 60; ++trial) {
    const Vec3 a = random_vec(rng), b = random_vec(rng), c = random_vec(rng);
    const Vec3 p = random_vec(rng, 1.5), q = random_vec(rng, 1.5);
    Vec3 on_s, on_t;
    const double d = std::sqrt(closest_segment_triangle(p, q, a, b, c, on_s, on_t));
    EXPECT_NEAR(glm::length(on_s - on_t), d, 1e-12);
    double brute = 1e9;
    for (int i = 0; i <= 100; ++i) {
      const Vec3 sp = p + (q - p) * (i / 100.0);
      for (int j = 0; j <= 100; ++j)
        for (int k = 0; j + k <= 100; ++k)
          brute = std::min(brute,
                           glm::length(sp - (a + (b - a) * (j / 100.0) + (c - a) * (k / 100.0))));
    }
    EXPECT_LE(d, brute + 1e-12);
    EXPECT_GE(d, brute - 0.05);
  }
  // A segment through the triangle's interior: distance 0 at the piercing point.
  Vec3 on_s, on_t;
  EXPECT_EQ(closest_segment_triangle(Vec3(0.2, 0.2, -1), Vec3(0.2, 0.2, 1), Vec3(0, 0, 0),
                                     Vec3(1, 0, 0), Vec3(0, 1, 0), on_s, on_t),
            0.0);
  EXPECT_NEAR(glm::length(on_s - Vec3(0.2, 0.2, 0)), 0.0, 1e-15);
}

TEST(ClothCollision, ParticleInsideACapsuleMovesToItsSurface) {
  // A vertical capsule at x = 0; one corner of a triangle is inside it, moving inwards.
  const BodyCapsule cap{Vec3(0, 0.5, 0), Vec3(0, 1.5, 0), 0.1};
  const ClothModel m = free_triangle(Vec3(0.05, 1.0, 0.02), Vec3(0.5, 1.0, 0), Vec3(0.5, 1.2, 0));
  ClothState s = make_cloth_state(m, standing());
  s.v[0] = Vec3(-1.0, 0.3, 0.0);
  ClothWorkspace ws(m, 1);
  ws.capsules[0] = cap;
  ClothStepSettings st;
  st.face_collision = false;
  CollisionReport r;
  collide_cloth(m, st, s, ws, r);
  const Vec3 radial = glm::normalize(Vec3(0.05, 0.0, 0.02));
  EXPECT_NEAR(glm::length(s.x[0] - (Vec3(0, 1.0, 0) + radial * (0.1 + st.collision_margin))), 0.0,
              1e-12);
  EXPECT_EQ(r.vertex_corrections, 1);
  EXPECT_EQ(r.max_penetration, 0.0);
  EXPECT_TRUE(s.in_contact[0]);
  EXPECT_FALSE(s.in_contact[1]);
  // The inward velocity is gone, with friction on the tangential part; nothing outward added.
  EXPECT_GE(glm::dot(s.v[0], radial), -1e-12);
  EXPECT_LT(std::abs(s.v[0].y), 0.3);
}

TEST(ClothCollision, FaceThroughACapsuleIsMovedOutWithItsVertices) {
  // A big triangle whose corners are all outside a thin horizontal capsule through its middle.
  const BodyCapsule cap{Vec3(-1, 1.0, 0.3), Vec3(1, 1.0, 0.3), 0.05};
  const ClothModel m = free_triangle(Vec3(-0.5, 0.7, 0.3), Vec3(0.5, 0.7, 0.3), Vec3(0, 1.4, 0.32));
  ClothState s = make_cloth_state(m, standing());
  ClothWorkspace ws(m, 1);
  ws.capsules[0] = cap;
  ClothStepSettings st;
  CollisionReport r;
  EXPECT_LT(segment_triangle_distance(cap, s.x), cap.radius);
  const std::vector<Vec3> before = s.x;
  collide_cloth(m, st, s, ws, r);
  EXPECT_GE(r.face_corrections, 1);
  EXPECT_GE(segment_triangle_distance(cap, s.x), cap.radius);
  // The face moved rigidly: every corner by the same displacement.
  const Vec3 d = s.x[0] - before[0];
  EXPECT_GT(glm::length(d), 0.0);
  EXPECT_NEAR(glm::length((s.x[1] - before[1]) - d), 0.0, 1e-12);
  EXPECT_NEAR(glm::length((s.x[2] - before[2]) - d), 0.0, 1e-12);
}

TEST(ClothCollision, ContactKeepsTheRelativeVelocityTangential) {
  // A free triangle dropped onto a thick horizontal log (capsule) lands and stays on its
  // surface (it would slide off the frictionless log in time, as it should), with no
  // penetration and a velocity that does not enter the log; it rides along when the log rises.
  const BodyCapsule log{Vec3(-1, -1.8, 0), Vec3(1, -1.8, 0), 3.0};
  const ClothModel m =
      free_triangle(Vec3(-0.15, 1.3, -0.1), Vec3(0.15, 1.3, -0.1), Vec3(0, 1.3, 0.2));
  ClothStepSettings st;
  ASSERT_LT(stability_number(m, st), 1.0);
  const ClothBodyFrame body = frame_with({log});
  ClothState s = make_cloth_state(m, body);
  ClothWorkspace ws(m, 1);
  ClothStepReport r;
  for (int k = 0; k < 30; ++k) {
    step_cloth(m, st, body, body, s, ws, &r);
    EXPECT_LE(r.max_penetration, 1e-12) << k;
    if (k < 10) continue;  // landed by then (it falls 0.1 m)
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(s.in_contact[i]) << k;
      const Vec3 radial = Vec3(0, s.x[i].y + 1.8, s.x[i].z);
      const double dist = glm::length(radial);
      EXPECT_GE(dist, 3.0 + st.collision_margin - 1e-9);
      // On the surface: corners within the margin and contact band, or held up by the face
      // touching between them (a 0.3 m chord on a 3 m radius dips 4 mm below its ends).
      EXPECT_LE(dist, 3.0 + st.collision_margin + st.contact_distance + 0.005) << k;
      // Tangential (it fell at 1.4 m/s).  A corner held by the face slides along the face's
      // contact normal, which leans from its own radial by about chord / radius (0.05 rad).
      EXPECT_LE(std::abs(glm::dot(s.v[i], radial / dist)), 0.1 * glm::length(s.v[i]) + 1e-3) << k;
    }
  }
  // The log rises at 0.6 m/s for half a second: the triangle is carried, not left inside.
  ClothBodyFrame a = body, b = body;
  for (int k = 0; k < 15; ++k) {
    b.capsules[0].p0.y = b.capsules[0].p1.y = a.capsules[0].p0.y + 0.02;
    step_cloth(m, st, a, b, s, ws, &r);
    EXPECT_LE(r.max_penetration, 1e-12) << k;
    a = b;
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.v[i].y, 0.6, 0.05);
}

namespace {

/// A body moving at random but smoothly: every joint angle a sum of three sines within its
/// limits, the pelvis wandering and turning.  Velocities up to a few rad/s and m/s.
class RandomMotion {
 public:
  explicit RandomMotion(unsigned seed) : model_(test::humanoid()), kin_(model_) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int d = 0; d < model_.dof_count(); ++d)
      for (int k = 0; k < 3; ++k)
        waves_.push_back({0.3 + 1.5 * u(rng), 2 * std::numbers::pi * u(rng)});
    for (int k = 0; k < 6; ++k)
      root_.push_back({0.1 + 0.4 * u(rng), 2 * std::numbers::pi * u(rng)});
  }

  void frame(double t, ClothBodyFrame& out) {
    BodyState s = BodyState::standing(model_);
    for (int d = 0; d < model_.dof_count(); ++d) {
      const Dof& dof = model_.dofs[d];
      double wave = 0.0;
      for (int k = 0; k < 3; ++k)
        wave += std::sin(2 * std::numbers::pi * waves_[3 * d + k].f * t + waves_[3 * d + k].phase) /
                3.0;
      s.q[d] = 0.5 * (dof.lower + dof.upper) + 0.5 * (dof.upper - dof.lower) * wave;
    }
    auto w = [&](int k) {
      return std::sin(2 * std::numbers::pi * root_[k].f * t + root_[k].phase);
    };
    s.root_position = Vec3(0.6 * w(0), model_.standing_root_height + 0.1 * w(1), 0.6 * w(2));
    s.root_orientation = glm::angleAxis(1.5 * w(3), Vec3(0, 1, 0)) *
                         glm::angleAxis(0.3 * w(4), Vec3(1, 0, 0)) *
                         glm::angleAxis(0.3 * w(5), Vec3(0, 0, 1));
    forward_kinematics(model_, s, kin_);
    capture_body_frame(model_, kin_, out);
  }

 private:
  struct Wave {
    double f, phase;
  };
  const Model& model_;
  Kinematics kin_;
  std::vector<Wave> waves_, root_;
};

void run_random_motion(const ClothModel& garment, int frames, unsigned seed) {
  RandomMotion motion(seed);
  ClothBodyFrame a, b;
  motion.frame(0.0, a);
  ClothStepSettings st;
  ClothState s = make_cloth_state(garment, a);
  ClothWorkspace ws(garment, static_cast<int>(a.capsules.size()));
  ClothStepReport r;
  double worst_penetration = 0.0, worst_stretch = 0.0;
  int bad_frames = 0;
  for (int k = 1; k <= frames; ++k) {
    motion.frame(k * st.frame_dt, b);
    step_cloth(garment, st, a, b, s, ws, &r);
    bool finite = true;
    for (int i = 0; i < garment.particle_count(); ++i)
      finite = finite && is_finite(s.x[i]) && is_finite(s.v[i]);
    const double pen = max_penetration(garment, s.x, b.capsules);
    if (!finite || pen > 1e-9) {
      if (++bad_frames <= 5)
        ADD_FAILURE() << garment.name << " frame " << k << ": finite " << finite << ", penetration "
                      << pen;
    }
    worst_penetration = std::max(worst_penetration, pen);
    worst_stretch = std::max(worst_stretch, r.max_stretch);
    std::swap(a, b);
  }
  EXPECT_EQ(bad_frames, 0);
  ::testing::Test::RecordProperty(garment.name + "_max_stretch", std::to_string(worst_stretch));
  // Bounded: no blow-up (explicit integration that diverges grows without limit).  Edges do
  // stretch past the 5% limit when a limb traps them against another (collision wins).
  EXPECT_LT(worst_stretch, 5.0) << garment.name;
}

}  // namespace

TEST(ClothCollision, TenThousandFramesOfRandomMotionLeaveNoNanAndNoPenetration) {
  run_random_motion(make_skirt(test::humanoid(), standing()), 10000, 21);
}

TEST(ClothCollision, CapeSurvivesRandomMotionCollidingWithTheWholeBody) {
  run_random_motion(load_obj_garment(test::source_path("data/garments/cape.obj"), test::humanoid()),
                    3000, 22);
}
