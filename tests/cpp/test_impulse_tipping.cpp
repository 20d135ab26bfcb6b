// A push the soles cannot hold tips a standing figure about the support polygon's edge
// (impulse_tipping.hpp), and braced joints carry a push on the chest down to the feet
// (prepare_inverse_inertia's joint impedance).  Checked against momenta computed from FK
// velocities, independently of the code under test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"
#include "core/sim/impulse_response.hpp"
#include "core/sim/impulse_tipping.hpp"
#include "core/sim/point_jacobian.hpp"
#include "test_collision_scenes.hpp"

using namespace kinedyn;

namespace {

SupportingSegments both_feet(const Model& m) {
  SupportingSegments s;
  s.add(m.find_segment("r_foot"));
  s.add(m.find_segment("l_foot"));
  return s;
}

struct Push {
  ImpulseResult result;
  TippingImpulse tip;
  Vec3 point{0.0};
};

// A push from the front (towards −Z: the figure faces +Z) on a segment of a standing figure.
Push push(const Model& m, test::SceneFigure& f, const char* segment, double newton_seconds,
          double impedance, InverseInertia& inv) {
  f.update();
  const int seg = m.find_segment(segment);
  Push p;
  p.point = f.kin.origin[seg] + Vec3(0.0, 0.05, 0.12);
  p.result = apply_impulse(m, f.state, nullptr, seg, p.point, Vec3(0.0, 0.0, -newton_seconds),
                           both_feet(m), ImpulseLimits{}, inv, impedance);
  ImpactSupport options;
  p.tip = tip_from_impulse(m, f.state, nullptr, inv.generalized_impulse, options, inv);
  f.update();
  return p;
}

// The figure's velocities with the tipping rotation added (the simulator carries it apart).
void add_rotation(const TippingImpulse& t, BodyState& s) {
  s.root_linear_velocity += t.rate * glm::cross(t.axis, s.root_position - t.pivot);
  s.root_angular_velocity += t.rate * t.axis;
}

double lowest_sole_z(const Model& m, const Kinematics& k) {
  double z = 1e9;
  for (const SoleVertex& v : m.sole) z = std::min(z, world_point(k, v.segment, v.point).z);
  return z;
}

}  // namespace

TEST(ImpulseTipping, ASmallPushOnTheChestIsHeldByTheSoles) {
  const Model& m = test::humanoid();
  InverseInertia inv(m);
  test::SceneFigure f(m);
  const Push p = push(m, f, "chest", 3.0, ImpactSupport{}.joint_impedance, inv);
  EXPECT_FALSE(p.tip.tips);
  EXPECT_EQ(p.result.ground_count, 2);
}

TEST(ImpulseTipping, AHardPushTipsTheFigureBackAboutItsHeels) {
  const Model& m = test::humanoid();
  InverseInertia inv(m);
  test::SceneFigure f(m);
  f.update();
  const Vec3 P0 = test::linear_momentum(f), L0 = test::angular_momentum(f);
  const Vec3 com = f.kin.body_com;
  const double heel_z = lowest_sole_z(m, f.kin);
  // A figure braced to near rigidity (its ankles included): its soles must hold the push.
  const Push p = push(m, f, "chest", 100.0, 1e4, inv);
  ASSERT_TRUE(p.tip.tips);
  EXPECT_GT(p.tip.rate, 0.0);
  // About a horizontal axis across the push (−X: a rotation that moves the top towards −Z),
  // through the heels.
  EXPECT_NEAR(p.tip.axis.x, -1.0, 1e-9);
  EXPECT_NEAR(p.tip.axis.y, 0.0, 1e-12);
  EXPECT_NEAR(p.tip.pivot.z, heel_z, 1e-9);
  EXPECT_EQ(p.tip.pivot.y, 0.0);
  // The held part leaves the feet still: they move with the rotation only.
  for (const char* foot : {"r_foot", "l_foot"}) {
    const int s = m.find_segment(foot);
    EXPECT_LT(glm::length(f.kin.linear_velocity[s]), 1e-9);
    EXPECT_LT(glm::length(f.kin.angular_velocity[s]), 1e-9);
  }
  // Angular momentum about the edge changes by the push's moment less what the weight lets the
  // ground hold there: over the impact τ the ground's support of the weight W = m g τ moves
  // from the static ZMP to the edge.
  add_rotation(p.tip, f.state);
  f.update();
  const Vec3 q = p.tip.pivot, e = p.tip.axis;
  const Vec3 P1 = test::linear_momentum(f), L1 = test::angular_momentum(f);
  const Vec3 Lq0 = L0 - glm::cross(q, P0), Lq1 = L1 - glm::cross(q, P1);
  const double weight = m.mass * 9.81 * ImpactSupport{}.duration;
  const double hold = weight * (com.z - q.z);  // the static ZMP lies in front of the heels
  const double expected = glm::dot(e, glm::cross(p.point - q, Vec3(0.0, 0.0, -100.0))) - hold;
  EXPECT_NEAR(glm::dot(e, Lq1 - Lq0), expected, 1e-6 * std::abs(expected));
  // The figure and its pelvis move backwards.
  EXPECT_LT(P1.z, 0.0);
  EXPECT_LT(f.state.root_linear_velocity.z, 0.0);
}

TEST(ImpulseTipping, BracedJointsCarryAChestPushToTheGround) {
  const Model& m = test::humanoid();
  InverseInertia inv(m);
  double ground_share[2] = {0.0, 0.0};
  double pelvis_speed[2] = {0.0, 0.0};
  const double impedance[2] = {0.0, 1.0};  // free, braced
  for (int k = 0; k < 2; ++k) {
    test::SceneFigure f(m);
    f.update();
    const Vec3 P0 = test::linear_momentum(f);
    const int chest = m.find_segment("chest");
    const Vec3 point = f.kin.origin[chest] + Vec3(0.0, 0.1, 0.12);
    const Vec3 impulse(0.0, 0.0, -20.0);
    const ImpulseResult r = apply_impulse(m, f.state, nullptr, chest, point, impulse, both_feet(m),
                                          ImpulseLimits{}, inv, impedance[k]);
    f.update();
    Vec3 ground(0.0);
    for (int g = 0; g < r.ground_count; ++g) ground += r.ground[g].force;
    // The joints' impulsive torques are internal: momentum changes by the push and the
    // ground's share only.
    EXPECT_LT(glm::length(test::linear_momentum(f) - (P0 + impulse + ground)), 1e-9 * 20.0);
    ground_share[k] = -ground.z;
    pelvis_speed[k] = glm::length(f.state.root_linear_velocity);
  }
  // Free joints: the chest swings alone and the ground hardly notices.  Braced: the whole
  // body is pushed, the ground holds the feet against it.
  EXPECT_GT(ground_share[1], 3.0 * std::max(ground_share[0], 0.1));
  EXPECT_GT(pelvis_speed[1], 3.0 * pelvis_speed[0]);
}

TEST(ImpulseTipping, NegativeOrNonFiniteImpedanceIsAClearError) {
  const Model& m = test::humanoid();
  InverseInertia inv(m);
  const BodyState s = BodyState::standing(m);
  EXPECT_THROW(prepare_inverse_inertia(m, s, nullptr, both_feet(m), inv, -1.0), Error);
  EXPECT_THROW(prepare_inverse_inertia(m, s, nullptr, both_feet(m), inv, std::nan("")), Error);
  ImpactSupport bad;
  bad.duration = -0.1;
  EXPECT_THROW(bad.validate(), Error);
}

namespace {

// The effective mass of a standing figure (feet held) at a point of a segment along a
// direction: 1 / (n · J M⁻¹ Jᵀ n), the mass a colliding body meets there.
double effective_mass(const Model& m, const BodyState& s, int segment, const Vec3& point,
                      const Vec3& n, const Bracing& b, InverseInertia& inv) {
  EXPECT_TRUE(prepare_inverse_inertia(m, s, nullptr, both_feet(m), inv, b));
  point_jacobian(m, inv.dynamics.kin, segment, point, inv.jacobian);
  const Eigen::Vector3d d(n.x, n.y, n.z);
  Eigen::MatrixXd Jt = inv.jacobian.transpose() * d;
  Eigen::MatrixXd out(Jt.rows(), 1);
  apply_inverse_inertia(inv, Jt, out);
  return 1.0 / (d.transpose() * inv.jacobian * out)(0, 0);
}

}  // namespace

TEST(ImpulseTipping, ABracedStrikingArmHitsWithTheArmAndTrunkBehindTheFist) {
  const Model& m = test::humanoid();
  InverseInertia inv(m);
  test::SceneFigure f(m);
  // The jab on its way out: the right upper arm raised forward, the elbow still bent (the
  // fist's path is across the forearm, not along a straight arm).
  f.state.q[m.find_dof("r_shoulder_x")] = -60.0 * M_PI / 180.0;
  f.state.q[m.find_dof("r_elbow_x")] = -60.0 * M_PI / 180.0;
  f.update();
  const int hand = m.find_segment("r_hand");
  const Vec3 fist = f.kin.origin[hand] + f.kin.rotation[hand] * Vec3(0.0, -0.05, 0.0);
  const Vec3 forward(0.0, 0.0, 1.0);
  const double s_values[] = {0.0, 1.0, 8.0, 1e4};
  double mass[4];
  for (int k = 0; k < 4; ++k) {
    Bracing b;
    b.chain = s_values[k];
    b.chain_segment = hand;
    mass[k] = effective_mass(m, f.state, hand, fist, forward, b, inv);
  }
  // Free joints: little more than the hand (measured 1.49 kg, the hand 0.47 kg); braced, the
  // forearm, upper arm and trunk join in (4.0 kg at s_chain 1, 7.7 kg at 8); near-rigid, the arm
  // and trunk hit as one body pivoting on the free legs (10.3 kg).
  const double hand_mass = m.segments[hand].body.mass;
  EXPECT_LT(mass[0], 4.0 * hand_mass);
  EXPECT_GT(mass[2], 4.0 * mass[0]);
  EXPECT_GT(mass[1], mass[0]);
  EXPECT_GT(mass[2], mass[1]);
  EXPECT_GT(mass[3], mass[2]);
  // Bracing the chain only (legs free) stays below bracing every joint.
  Bracing all;
  all.joints = 1e4;
  EXPECT_LT(mass[3], effective_mass(m, f.state, hand, fist, forward, all, inv));
}

TEST(ImpulseTipping, BadBracingIsAClearError) {
  const Model& m = test::humanoid();
  InverseInertia inv(m);
  const BodyState s = BodyState::standing(m);
  Bracing b;
  b.chain = 1.0;
  b.chain_segment = m.segment_count();
  EXPECT_THROW(prepare_inverse_inertia(m, s, nullptr, both_feet(m), inv, b), Error);
  b.chain_segment = 1;
  b.chain = -1.0;
  EXPECT_THROW(prepare_inverse_inertia(m, s, nullptr, both_feet(m), inv, b), Error);
  b.chain = std::nan("");
  EXPECT_THROW(prepare_inverse_inertia(m, s, nullptr, both_feet(m), inv, b), Error);
}
