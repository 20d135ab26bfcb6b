// Analytic 7-DOF limb IK: round trips on random reachable targets, unreachable targets
// flagged, and the velocity / acceleration forms against forward kinematics.
#include <gtest/gtest.h>

#include "core/kinematics/limb_ik.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;

namespace {

double rotation_error(const Mat3& a, const Mat3& b) {
  return glm::length(rotation_vector(to_quat(glm::transpose(a) * b)));
}

// Random limb angles inside the limits, kept away from the limb's own singular poses
// (hinge straight, end joint's middle angle at ±90°).
void randomize_limb(const Model& m, const Limb& l, BodyState& s, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 7; ++i) {
    const Dof& d = m.dofs[l.dofs[i]];
    s.q[l.dofs[i]] = d.lower + (d.upper - d.lower) * (0.05 + 0.9 * u(rng));
  }
  const Dof& hinge = m.dofs[l.dofs[3]];
  const double bent = hinge.upper > 1.0 ? 0.3 + 1.9 * u(rng) : -(0.3 + 1.9 * u(rng));
  s.q[l.dofs[3]] = bent;
}

}  // namespace

TEST(LimbIk, RoundTripOnRandomReachableTargets) {
  const Model& m = test::humanoid();
  std::mt19937 rng(42);
  Kinematics k(m), k2(m);
  int solved = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const LimbId id = static_cast<LimbId>(trial % kLimbCount);
    const Limb& l = m.limb(id);
    BodyState s = test::random_state(m, rng);
    randomize_limb(m, l, s, rng);
    forward_kinematics(m, s, k);
    LimbTarget t;
    t.position = k.origin[l.segments[2]];
    t.orientation = k.rotation[l.segments[2]];
    t.swivel = limb_swivel(m, id, k);
    const LimbIkResult r =
        solve_limb_ik(m, id, k.rotation[l.base_segment], k.origin[l.base_segment], t);
    ASSERT_TRUE(r.reachable);
    BodyState s2 = s;
    for (int i = 0; i < 7; ++i) s2.q[l.dofs[i]] = r.angles[i];
    forward_kinematics(m, s2, k2);
    EXPECT_LT(glm::length(k2.origin[l.segments[2]] - t.position), 1e-6) << trial;
    EXPECT_LT(rotation_error(k2.rotation[l.segments[2]], t.orientation), 1e-6) << trial;
    EXPECT_NEAR(std::remainder(limb_swivel(m, id, k2) - t.swivel, 2 * M_PI), 0.0, 1e-6) << trial;
    ++solved;
  }
  EXPECT_EQ(solved, 2000);
}

TEST(LimbIk, UnreachableTargetIsFlaggedAndClosest) {
  const Model& m = test::humanoid();
  BodyState s = BodyState::standing(m);
  Kinematics k(m);
  forward_kinematics(m, s, k);
  for (int li = 0; li < kLimbCount; ++li) {
    const LimbId id = static_cast<LimbId>(li);
    const Limb& l = m.limb(id);
    const Vec3 root = k.origin[l.segments[0]];
    LimbTarget t;
    const Vec3 dir = glm::normalize(Vec3(0.3, -1.0, 0.5));
    t.position = root + dir * 2.0;  // far beyond reach
    const LimbIkResult r =
        solve_limb_ik(m, id, k.rotation[l.base_segment], k.origin[l.base_segment], t);
    EXPECT_FALSE(r.reachable);
    BodyState s2 = s;
    for (int i = 0; i < 7; ++i) s2.q[l.dofs[i]] = r.angles[i];
    Kinematics k2(m);
    forward_kinematics(m, s2, k2);
    const Vec3 reach = k2.origin[l.segments[2]] - root;
    const double full = glm::length(m.segments[l.segments[1]].joint_offset) +
                        glm::length(m.segments[l.segments[2]].joint_offset);
    EXPECT_NEAR(glm::length(reach), full, 1e-9);                // fully extended
    EXPECT_LT(glm::length(glm::normalize(reach) - dir), 1e-9);  // aimed at the target
  }
}

TEST(LimbIk, VelocityAndAccelerationForms) {
  const Model& m = test::humanoid();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const LimbId id = static_cast<LimbId>(trial % kLimbCount);
    const Limb& l = m.limb(id);
    BodyState s = test::random_state(m, rng);
    randomize_limb(m, l, s, rng);
    BodyAcceleration acc = BodyAcceleration::zero(m);
    for (int i = 0; i < m.dof_count(); ++i) acc.qdd[i] = 2 * u(rng);
    acc.root_linear = Vec3(u(rng), u(rng), u(rng));
    acc.root_angular = Vec3(u(rng), u(rng), u(rng));
    Kinematics k(m);
    forward_kinematics(m, s, k);
    forward_velocities(m, s, k);
    forward_accelerations(m, s, acc, k);
    const int end = l.segments[2];
    const Vec3 p = k.origin[end];
    // Swivel rate and acceleration of the true motion, by finite differences in time.
    const double h = 1e-4;
    auto swivel_at = [&](double t) {
      BodyState st = s;
      st.q = s.q + s.qd * t + 0.5 * acc.qdd * t * t;
      Kinematics kt(m);
      forward_kinematics(m, st, kt);
      return limb_swivel(m, id, kt);
    };
    const double f0 = swivel_at(0), fp = swivel_at(h), fm = swivel_at(-h);
    const double rate = std::remainder(fp - fm, 2 * M_PI) / (2 * h);
    const double accel =
        (std::remainder(fp - f0, 2 * M_PI) + std::remainder(fm - f0, 2 * M_PI)) / (h * h);

    EXPECT_NEAR(limb_swivel_rate(m, id, s, k), rate, 1e-5) << trial;  // FD error ~3e-6
    std::array<double, 7> qd{};
    ASSERT_TRUE(
        limb_ik_velocity(m, id, s, k, k.linear_velocity[end], k.angular_velocity[end], rate, qd));
    for (int i = 0; i < 7; ++i) EXPECT_NEAR(qd[i], s.qd[l.dofs[i]], 1e-5) << trial << " dof " << i;

    // Bias kinematics: the same state with this limb's q̈ = 0.
    BodyAcceleration bias = acc;
    for (int i = 0; i < 7; ++i) bias.qdd[l.dofs[i]] = 0.0;
    Kinematics kb(m);
    forward_kinematics(m, s, kb);
    forward_velocities(m, s, kb);
    forward_accelerations(m, s, bias, kb);
    std::array<double, 7> qdd{};
    ASSERT_TRUE(limb_ik_acceleration(m, id, s, kb, point_acceleration(k, end, p),
                                     k.angular_acceleration[end], accel, qdd));
    for (int i = 0; i < 7; ++i)
      EXPECT_NEAR(qdd[i], acc.qdd[l.dofs[i]], 2e-3) << trial << " dof " << i;
  }
}
