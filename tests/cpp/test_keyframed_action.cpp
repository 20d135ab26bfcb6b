// Keyframed actions: the shipped squat keeps both feet exactly still, reaches its key poses,
// starts and ends at rest; malformed files are rejected with the field named.
#include <gtest/gtest.h>

#include "core/action/keyframed_action.hpp"
#include "core/common/error.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;

namespace {
const Clip& squat() {
  static const Clip c =
      load_keyframed_action(test::source_path("data/actions/squat.json"), test::humanoid());
  return c;
}
}  // namespace

TEST(KeyframedAction, SquatIsThreeSecondsAtThirtyHertz) {
  EXPECT_EQ(squat().frame_count, 91);
  EXPECT_NEAR(squat().t_total, 3.0, 1e-12);
  EXPECT_EQ(constraint_at(squat(), ClipPart::RightFoot, 1.0), Constraint::Supporting);
}

TEST(KeyframedAction, SupportingFeetStayExactlyStill) {
  const Model& m = test::humanoid();
  const Clip& c = squat();
  ClipSample smp = ClipSample::for_clip(c);
  BodyState s = BodyState::standing(m);
  Kinematics k(m);
  Vec3 start[2];
  double lowest_root = 10.0, max_knee = 0.0;
  for (int f = 0; f < c.frame_count; ++f) {
    sample_clip(c, f * c.frame_time, smp);
    s.root_position = smp.root_position;
    s.root_orientation = smp.root_orientation;
    s.q = smp.q;
    forward_kinematics(m, s, k);
    for (int side = 0; side < 2; ++side) {
      const Vec3 foot = k.origin[m.limbs[side].segments[2]];
      if (f == 0) start[side] = foot;
      EXPECT_LT(glm::length(foot - start[side]), 1e-6) << "frame " << f;
    }
    // Flat on the ground: every sole vertex at y = 0.
    for (const auto& v : m.sole) EXPECT_NEAR(world_point(k, v.segment, v.point).y, 0.0, 1e-6) << f;
    lowest_root = std::min(lowest_root, s.root_position.y);
    max_knee = std::max(max_knee, s.q[m.find_dof("r_knee_x")]);
  }
  // The bottom key (held from 1.4 to 1.6 s): the spline through it dips a few mm below.
  sample_clip(c, 1.4, smp);
  EXPECT_NEAR(smp.root_position.y, m.standing_root_height - 0.36, 1e-9);
  EXPECT_NEAR(lowest_root, m.standing_root_height - 0.36, 0.01);
  EXPECT_GT(max_knee, 1.2);  // a deep squat: knees past 70°
}

TEST(KeyframedAction, StartsAndEndsAtRest) {
  const Clip& c = squat();
  ClipSample smp = ClipSample::for_clip(c);
  for (double t : {0.0, c.t_total}) {
    sample_clip(c, t, smp);
    // At rest up to the clip spline's end conditions through the 30 Hz frames (the keyed
    // B-splines themselves end at zero velocity; the natural clip spline ends at zero
    // acceleration, which leaves a slope of a few hundredths of rad/s).
    EXPECT_LT(glm::length(smp.root_linear_velocity), 0.01) << t;
    EXPECT_LT(smp.qd.cwiseAbs().maxCoeff(), 0.1) << t;
  }
}

TEST(KeyframedAction, BadFilesNameTheField) {
  const Model& m = test::humanoid();
  auto expect_error = [&](const std::string& text, const std::string& fragment) {
    try {
      build_keyframed_action(text, "bad.json", m);
      FAIL() << "no error for " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error(R"({"format":"kinedyn-keyframes/1","name":"x","keys":[{"t":0}]})",
               "at least 2 keys");
  expect_error(R"({"format":"kinedyn-keyframes/1","name":"x","keys":[{"t":0},{"t":0.55}]})",
               "whole number of 1/30 s frames");
  expect_error(
      R"({"format":"kinedyn-keyframes/1","name":"x","keys":[{"t":0},{"t":1,"joints_deg":{"tail_x":3}}]})",
      "unknown DOF 'tail_x'");
  expect_error(
      R"({"format":"kinedyn-keyframes/1","name":"x","keys":[{"t":0},{"t":1,"root_offset":[0,"a",0]}]})",
      "keys[1].root_offset");
  expect_error(
      R"({"format":"kinedyn-keyframes/1","name":"x","keys":[{"t":0},{"t":1,"root_offset":[0,2,0]}],
                  "constraints":{"right_foot":[[0,1,"supporting"]]}})",
      "right_leg cannot stay on its support");
}
