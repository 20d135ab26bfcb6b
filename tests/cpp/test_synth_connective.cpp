// Connective actions (dissertation 3.4.3, Figure 3.4, eq. 3.5; server/core/synth/
// connective_action.hpp): durations checked against hand computations, the base foot fixed,
// the flying foot through its keyframes, and clear answers to bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/synth/connective_action.hpp"
#include "core/synth/hermite.hpp"
#include "test_helpers.hpp"

namespace kinedyn::synth {
namespace {

const Model& model() { return test::humanoid(); }

struct Fixture {
  ConnectiveInput in;
  ConnectiveOptions o;
  ConnectiveWorkspace ws{model()};
  Clip out;
  Fixture() {
    in.from = BodyState::standing(model());
    in.to = BodyState::standing(model());
  }
  ConnectiveResult run() { return generate_connective_action(model(), in, o, ws, out); }
};

/// Peak |θ̇| of a DOF over the generated clip.
double peak_rate(const Clip& c, int dof) {
  ClipSample s = ClipSample::for_clip(c);
  double peak = 0.0;
  for (int i = 0; i <= 400; ++i) {
    sample_clip(c, c.t_total * i / 400.0, s);
    peak = std::max(peak, std::abs(s.qd[dof]));
  }
  return peak;
}

// Eq. 3.5 has no upper bound; a character's buffers do (kMaxConnectiveDuration): a connective
// action that would last longer is refused with the reason and the duration it needed, never cut
// short (which would break the velocity bounds) or written past the buffers.
TEST(ConnectiveDuration, LongerThanTheBoundIsRefusedWithTheDurationItNeeded) {
  Fixture f;
  const int elbow = model().find_dof("r_elbow_x");
  // 6.3 rad at C = 1.5 rad/s: T = 1.5 · 6.3 / 1.5 = 6.3 s > 4 s.
  f.in.to.q[elbow] = -6.3;
  const ConnectiveResult r = f.run();
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason, RejectReason::Unreachable);
  EXPECT_NEAR(r.duration, 6.3, 1e-9);
  EXPECT_NE(std::string(r.message).find("max_duration"), std::string::npos) << r.message;
  // At the bound: accepted, 4 s = 120 frames (+ the first), what the buffers hold.
  f.in.to.q[elbow] = -4.0;
  const ConnectiveResult at = f.run();
  ASSERT_TRUE(at.ok) << at.message;
  EXPECT_NEAR(at.duration, 4.0, 1e-9);
  EXPECT_EQ(f.out.frame_count, connective_frame_bound());
  EXPECT_EQ(connective_frame_bound(), 121);
  // The bound is an option, checked.
  f.o.max_duration = 7.0;
  f.in.to.q[elbow] = -6.3;
  EXPECT_TRUE(f.run().ok);
  f.o.max_duration = std::numeric_limits<double>::quiet_NaN();
  const ConnectiveResult bad = f.run();
  EXPECT_EQ(bad.reason, RejectReason::InvalidRequest);
  EXPECT_NE(std::string(bad.message).find("max_duration"), std::string::npos) << bad.message;
}

TEST(ConnectiveDuration, OneJointAtRestByHand) {
  // Δθ = 0.6 rad on the elbow, both ends at rest, no next action: the bound is C_angular =
  // 1.5 rad/s, and a Hermite with zero end velocities peaks at 1.5 Δθ / T, so T = 0.6 s.
  Fixture f;
  const int elbow = model().find_dof("r_elbow_x");
  f.in.to.q[elbow] = -0.6;
  const ConnectiveResult r = f.run();
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.limiting_dof, elbow);
  EXPECT_NEAR(r.joint_duration, 0.6, 1e-12);
  EXPECT_NEAR(r.duration, 0.6, 1e-12);
  EXPECT_EQ(f.out.frame_count, 19);
  EXPECT_EQ(r.flying_limb, -1);  // neither foot moves
  // The clip keeps to the bound (its spline through the frames, within 2%) and reaches it.
  const double peak = peak_rate(f.out, elbow);
  EXPECT_LE(peak, 1.5 * 1.02);
  EXPECT_GE(peak, 1.5 * 0.95);
  // A faster next action raises the bound: max(terminal, next maximum, C) = 3 rad/s, T = 0.3 s.
  VelocityProfile next;
  next.joint.assign(model().dof_count(), 0.0);
  next.joint[elbow] = 3.0;
  f.in.next = &next;
  const ConnectiveResult fast = f.run();
  EXPECT_NEAR(fast.joint_duration, 0.3, 1e-12);
  EXPECT_NEAR(fast.duration, 0.3, 1e-12);
}

TEST(ConnectiveDuration, TerminalVelocityOfTheCurrentAction) {
  // The current action ends with the elbow at 2.4 rad/s toward the target: the bound is
  // 2.4 rad/s and T the shortest with max |θ̇(t)| ≤ 2.4 for the Hermite that starts at that
  // rate, found here by brute force over T and s.
  Fixture f;
  const int elbow = model().find_dof("r_elbow_x");
  f.in.to.q[elbow] = -0.6;
  f.in.from.qd[elbow] = -2.4;
  const ConnectiveResult r = f.run();
  ASSERT_TRUE(r.ok);
  double brute = 0.0;
  for (double T = 0.01; T < 5.0; T += 1e-4) {
    double peak = 0.0;
    for (int i = 0; i <= 2000; ++i) {
      const double s = i / 2000.0;
      peak = std::max(peak, std::abs(-0.6 * 6 * s * (1 - s) / T - 2.4 * (3 * s * s - 4 * s + 1)));
    }
    if (peak <= 2.4) {
      brute = T;
      break;
    }
  }
  EXPECT_NEAR(r.joint_duration, brute, 2e-4);
  EXPECT_NEAR(r.duration, std::ceil(r.joint_duration * 30 - 1e-9) / 30, 1e-12);
}

TEST(ConnectiveDuration, FlyingFootKeyframesByHand) {
  // Still → the left foot 0.2 m ahead, the pelvis 0.1 m ahead and 2 cm lower.
  Fixture f;
  ConnectiveWorkspace ws(model());
  const Vec3 root_d(0.0, model().standing_root_height - 0.02, 0.1);
  ASSERT_TRUE(step_terminal_posture(model(), f.in.from, f.in.from, LimbId::LeftLeg, root_d,
                                    Quat(1, 0, 0, 0), Vec3(0.09, 0.0, 0.2), 0.0, ws, f.in.to));
  const ConnectiveResult r = f.run();
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.base_limb, 0);
  EXPECT_EQ(r.flying_limb, 1);
  // (b): the root over the right sole, at the point nearest the left foot: the sole spans
  // ±0.045 m sideways about the ankle, less the 2 cm margin, so x = −0.09 + 0.025.
  const Vec3 root_a(0.0, model().standing_root_height, 0.0);
  const Vec3 root_b(-0.065, root_d.y - f.o.root_mid_drop, 0.0);
  const Vec3 foot_a(0.09, 0.08, 0.0), foot_d(0.09, 0.08, 0.2);
  // (c): the flying foot at lift height, as far from the root as at the end, toward (d).
  const double foot_y = 0.08 + f.o.foot_lift;
  const double D = glm::length(root_d - foot_d), dy = root_b.y - foot_y;
  Vec3 dir(foot_d.x - root_b.x, 0.0, foot_d.z - root_b.z);
  const double reach = glm::length(dir);
  const double dh = std::min(std::sqrt(D * D - dy * dy), reach);
  const Vec3 foot_c = Vec3(root_b.x, foot_y, root_b.z) + dir / reach * dh;
  const double v = f.o.c_spatial;  // nothing moves faster at either end
  const double t_ab = 1.5 * glm::length(root_b - root_a) / v;
  const double t_bc = 1.5 * glm::length(foot_c - foot_a) / v;
  const double root_cd = 1.5 * glm::length(root_d - root_b) / v,
               foot_cd = 1.5 * glm::length(foot_d - foot_c) / v;
  EXPECT_NEAR(r.root_duration, t_ab + root_cd, 1e-9);
  EXPECT_NEAR(r.foot_duration, t_bc + foot_cd, 1e-9);
  const double phases = t_ab + t_bc + std::max(root_cd, foot_cd);
  const double expected =
      std::ceil(std::max({phases, r.joint_duration, r.root_duration}) * 30 - 1e-9) / 30;
  EXPECT_NEAR(r.duration, expected, 1e-12);
  EXPECT_NEAR(r.landing_time, r.duration, 1e-12);
  EXPECT_NEAR(f.out.t_init, r.landing_time, 1e-12);
  // The frames: the base foot never moves; the flying foot leaves after (b), passes (c) in the
  // air and lands on (d).
  ClipSample s = ClipSample::for_clip(f.out);
  BodyState b = BodyState::standing(model());
  Kinematics k(model());
  const int rf = model().limbs[0].segments[2], lf = model().limbs[1].segments[2];
  double highest = 0.0;
  for (int i = 0; i < f.out.frame_count; ++i) {
    sample_clip(f.out, i * f.out.frame_time, s);
    b.root_position = s.root_position;
    b.root_orientation = s.root_orientation;
    b.q = s.q;
    forward_kinematics(model(), b, k);
    EXPECT_LT(glm::length(k.origin[rf] - Vec3(-0.09, 0.08, 0.0)), 1e-6) << i;
    if (i * f.out.frame_time <= r.key_times[1] + 1e-9) {
      EXPECT_LT(glm::length(k.origin[lf] - foot_a), 1e-6) << i;
    }
    highest = std::max(highest, k.origin[lf].y);
  }
  EXPECT_NEAR(highest, foot_y, 0.01);
  EXPECT_LT(glm::length(k.origin[lf] - foot_d), 1e-6);
  EXPECT_EQ(constraint_at(f.out, ClipPart::LeftFoot, 0.0), Constraint::Supporting);
  EXPECT_EQ(constraint_at(f.out, ClipPart::LeftFoot, 0.5 * (r.key_times[1] + r.key_times[3])),
            Constraint::Spatial);
  EXPECT_EQ(constraint_at(f.out, ClipPart::RightFoot, r.key_times[2]), Constraint::Supporting);
}

TEST(ConnectiveInputs, ClearAnswers) {
  Fixture f;
  f.in.from_constraints[1] = f.in.from_constraints[2] = Constraint::Spatial;
  ConnectiveResult r = f.run();
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason, RejectReason::NoCommonSupport);
  Fixture g;
  g.in.to.q[3] = std::numeric_limits<double>::quiet_NaN();
  r = g.run();
  EXPECT_EQ(r.reason, RejectReason::InvalidRequest);
  Fixture h;
  h.in.to.q.resize(5);
  EXPECT_EQ(h.run().reason, RejectReason::InvalidRequest);
}

TEST(Hermite, DurationBoundIsTightAndSafe) {
  for (double v0 : {0.0, 0.5, -1.0, 1.9}) {
    const double T = hermite_duration(1.0, v0, 0.0, 2.0);
    EXPECT_LE(hermite_peak_speed(1.0, v0, 0.0, T), 2.0 + 1e-9) << v0;
    EXPECT_GT(hermite_peak_speed(1.0, v0, 0.0, 0.99 * T), 2.0) << v0;
  }
}

}  // namespace
}  // namespace kinedyn::synth
