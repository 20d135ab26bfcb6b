// Forward kinematics once per state (kinematics_cache.hpp): a cached pass gives bit for bit what
// the plain pass gives, including the partial positions pass that places only the segments
// whose joint angles changed (refresh_forward_kinematics).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "core/kinematics/kinematics_cache.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;

namespace {

template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(T) * a.size()) == 0;
}

// Every output of the positions pass, compared bit for bit.
void expect_same_positions(const Kinematics& a, const Kinematics& b) {
  EXPECT_TRUE(bitwise_equal(a.rotation, b.rotation));
  EXPECT_TRUE(bitwise_equal(a.origin, b.origin));
  EXPECT_TRUE(bitwise_equal(a.com, b.com));
  EXPECT_TRUE(bitwise_equal(a.dof_axis, b.dof_axis));
  EXPECT_TRUE(bitwise_equal(a.dof_cos, b.dof_cos));
  EXPECT_TRUE(bitwise_equal(a.dof_sin, b.dof_sin));
  EXPECT_EQ(std::memcmp(&a.body_com, &b.body_com, sizeof(Vec3)), 0);
  EXPECT_EQ(a.body_mass, b.body_mass);
}

Kinematics plain(const Model& m, const BodyState& s) {
  Kinematics k(m);
  forward_kinematics(m, s, k);
  return k;
}

}  // namespace

TEST(KinematicsCache, SamePoseIsKeptAndEqualsThePlainPass) {
  const Model& m = test::humanoid();
  std::mt19937 rng(7);
  const BodyState s = test::random_state(m, rng);
  Kinematics k(m);
  cached_forward_kinematics(m, s, k);
  ASSERT_TRUE(k.stamp.positions);
  expect_same_positions(k, plain(m, s));
  // A second call for the same state keeps what it holds: a marker left in an output survives.
  k.com[5] = Vec3(42.0);
  cached_forward_kinematics(m, s, k);
  EXPECT_EQ(k.com[5], Vec3(42.0));
}

TEST(KinematicsCache, ChangedJointAnglesPlaceOnlyTheirSubtreesBitwiseAsThePlainPass) {
  const Model& m = test::humanoid();
  std::mt19937 rng(11);
  const int r_thigh = m.find_segment("r_thigh"), r_toes = m.find_segment("r_toes");
  const int l_hand = m.find_segment("l_hand"), head = m.find_segment("head");
  const int abdomen = m.find_segment("abdomen");
  for (int trial = 0; trial < 20; ++trial) {
    const BodyState a = test::random_state(m, rng);
    BodyState b = a;
    // A leg re-solved onto its anchor (as support_hold does), a hand, and on some trials the
    // spine, which moves the whole upper body.
    for (int d = 0; d < 7; ++d) b.q[m.limbs[0].dofs[d]] += 0.01 * (d + 1);
    b.q[m.segments[l_hand].first_dof] -= 0.2;
    if (trial % 3 == 0) b.q[m.segments[abdomen].first_dof + 1] += 0.1;

    Kinematics k(m);
    cached_forward_kinematics(m, a, k);
    const Vec3 head_before = k.origin[head];
    cached_forward_kinematics(m, b, k);
    ASSERT_TRUE(k.stamp.positions);
    EXPECT_FALSE(k.stamp.velocities);
    expect_same_positions(k, plain(m, b));
    // Which segments the partial pass placed: the right leg down to the toes, the left hand,
    // and the spine's subtree only when the spine moved.
    EXPECT_TRUE(k.stamp.moved[r_thigh] && k.stamp.moved[r_toes] && k.stamp.moved[l_hand]);
    EXPECT_FALSE(k.stamp.moved[0]);
    EXPECT_EQ(static_cast<bool>(k.stamp.moved[head]), trial % 3 == 0);
    if (trial % 3 != 0) {
      EXPECT_EQ(k.origin[head], head_before);
    }
  }
}

TEST(KinematicsCache, MovedRootRunsTheWholePass) {
  const Model& m = test::humanoid();
  std::mt19937 rng(3);
  const BodyState a = test::random_state(m, rng);
  BodyState b = a;
  b.root_position.x += 0.5;
  b.q[3] += 0.1;
  Kinematics k(m);
  cached_forward_kinematics(m, a, k);
  cached_forward_kinematics(m, b, k);
  expect_same_positions(k, plain(m, b));
  BodyState c = b;
  c.root_orientation = glm::normalize(Quat(0.9, 0.1, 0.3, 0.0));
  cached_forward_kinematics(m, c, k);
  expect_same_positions(k, plain(m, c));
}

TEST(KinematicsCache, VelocitiesAfterAPartialPositionsPassEqualThePlainPasses) {
  const Model& m = test::humanoid();
  std::mt19937 rng(5);
  const BodyState a = test::random_state(m, rng);
  BodyState b = a;
  for (int d = 0; d < 7; ++d) b.q[m.limbs[1].dofs[d]] -= 0.02;
  b.qd[m.limbs[1].dofs[3]] += 1.0;
  Kinematics k(m);
  cached_forward_kinematics(m, a, k);
  cached_forward_velocities(m, a, k);
  cached_forward_kinematics(m, b, k);
  cached_forward_velocities(m, b, k);
  Kinematics p = plain(m, b);
  forward_velocities(m, b, p);
  EXPECT_TRUE(bitwise_equal(k.angular_velocity, p.angular_velocity));
  EXPECT_TRUE(bitwise_equal(k.linear_velocity, p.linear_velocity));
  EXPECT_TRUE(bitwise_equal(k.dof_frame_angular_velocity, p.dof_frame_angular_velocity));
}

TEST(KinematicsCache, ChainsPassEqualsTheWholePassesOnTheMarkedSegmentsOnly) {
  const Model& m = test::humanoid();
  std::mt19937 rng(9);
  const BodyState s = test::random_state(m, rng);
  Kinematics whole = plain(m, s);
  forward_velocities(m, s, whole);
  // The chain root → left foot (what a supporting left leg's target needs).
  std::vector<unsigned char> chain(m.segments.size(), 0);
  for (int i = m.limbs[1].segments[2]; i > 0; i = m.segments[i].parent) chain[i] = 1;
  Kinematics k(m);
  const Vec3 marker(-7.0);
  std::fill(k.origin.begin(), k.origin.end(), marker);
  forward_kinematics_of_chains(m, s, chain, k);
  EXPECT_FALSE(k.stamp.positions);
  int placed = 0;
  for (int i = 0; i < m.segment_count(); ++i) {
    if (i == 0 || chain[i]) {
      ++placed;
      EXPECT_EQ(std::memcmp(&k.rotation[i], &whole.rotation[i], sizeof(Mat3)), 0) << i;
      EXPECT_EQ(std::memcmp(&k.origin[i], &whole.origin[i], sizeof(Vec3)), 0) << i;
      EXPECT_EQ(std::memcmp(&k.linear_velocity[i], &whole.linear_velocity[i], sizeof(Vec3)), 0);
      EXPECT_EQ(std::memcmp(&k.angular_velocity[i], &whole.angular_velocity[i], sizeof(Vec3)), 0);
    } else {
      EXPECT_EQ(k.origin[i], marker) << i;  // not computed
    }
  }
  EXPECT_EQ(placed, 4);  // pelvis, thigh, shank, foot
}
