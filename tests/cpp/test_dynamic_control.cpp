// Dynamic control (2.5.3): leaves comfortable, balanced motion alone; relieves stress under a
// heavy load; moves the ZMP back towards the support polygon.
#include <gtest/gtest.h>

#include "core/action/keyframed_action.hpp"
#include "core/control/dynamic_control.hpp"
#include "core/control/tracking_control.hpp"
#include "core/dynamics/support_polygon.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;

namespace {

struct SquatMoment {
  const Model& m = test::humanoid();
  Clip clip = load_keyframed_action(test::source_path("data/actions/squat.json"), m);
  BodyState s = BodyState::standing(m);
  TrackingState tr;
  TrackingWorkspace tws{m};
  DynamicControlWorkspace dws{m};
  ControlDiagnostics diag{m};
  BodyLoads loads{m};
  BodyAcceleration acc = BodyAcceleration::zero(m);
  std::array<bool, kLimbCount> supporting{true, true, false, false};

  explicit SquatMoment(double t) {
    ClipSample smp = ClipSample::for_clip(clip);
    sample_clip(clip, t, smp);
    s.root_position = smp.root_position;
    s.root_orientation = smp.root_orientation;
    s.root_linear_velocity = smp.root_linear_velocity;
    s.root_angular_velocity = smp.root_angular_velocity;
    s.q = smp.q;
    s.qd = smp.qd;
    Kinematics k(m);
    forward_kinematics(m, s, k);
    update_anchors(m, clip, t, k, tr);
    track_motion(m, s, clip, t, tr, TrackingOptions{}, tws, acc);
  }

  void hold(double kg) {
    for (const char* hand : {"r_hand", "l_hand"})
      loads.add_load(m, Load{m.find_segment(hand), kg / 2, Vec3(0.0, -0.08, 0.0)});
  }

  double output_stress_ratio() const {
    double worst = 0.0;
    for (int d = 0; d < m.dof_count(); ++d) {
      const double t = diag.torque[d];
      const double avail = t >= 0 ? diag.tau_max[d] : -diag.tau_min[d];
      worst = std::max(worst, std::abs(t) / avail);
    }
    return worst;
  }
};

}  // namespace

TEST(DynamicControl, ComfortableBalancedMotionIsLeftAlone) {
  SquatMoment x(0.5);
  const BodyAcceleration tracking = x.acc;
  dynamic_control(x.m, x.s, &x.loads, x.supporting, DynamicControlOptions{}, x.dws, x.acc, x.diag);
  EXPECT_TRUE(x.diag.supported);
  EXPECT_TRUE(x.diag.balanced_tracking);
  EXPECT_EQ(x.diag.stressed_dofs, 0);
  EXPECT_LT(x.diag.max_stress_ratio, 1.0);
  EXPECT_EQ((x.acc.qdd - tracking.qdd).norm(), 0.0);
  EXPECT_FALSE(x.diag.passive);
  EXPECT_EQ(x.diag.arms.reason, ControlReason::None);
}

TEST(DynamicControl, HeavyLoadStressIsRelieved) {
  SquatMoment x(1.0);  // going down, bent over
  x.hold(40.0);
  dynamic_control(x.m, x.s, &x.loads, x.supporting, DynamicControlOptions{}, x.dws, x.acc, x.diag);
  ASSERT_GT(x.diag.stressed_dofs, 0) << "40 kg in the hands should exceed some strength";
  const bool acted = x.diag.passive || x.diag.arms.reason != ControlReason::None ||
                     x.diag.back.reason != ControlReason::None ||
                     x.diag.pelvis.reason != ControlReason::None;
  EXPECT_TRUE(acted);
  EXPECT_LT(x.output_stress_ratio(), x.diag.max_stress_ratio);
}

TEST(DynamicControl, BalanceControlMovesTheZmpTowardsTheSupport) {
  SquatMoment x(0.5);
  x.acc.root_linear.z += 4.0;  // a hard forward lunge of the pelvis: the ZMP falls behind the heels
  dynamic_control(x.m, x.s, &x.loads, x.supporting, DynamicControlOptions{}, x.dws, x.acc, x.diag);
  ASSERT_FALSE(x.diag.balanced_tracking);
  std::vector<glm::dvec2> poly(x.dws.dyn.hull_points.begin(), x.dws.dyn.hull_points.end());
  const double before = closest_point_in_polygon(poly, x.diag.zmp_tracking).distance;
  const double after = closest_point_in_polygon(poly, x.diag.zmp).distance;
  EXPECT_LT(after, 0.5 * before);
  const bool balance_acted = x.diag.arms.reason == ControlReason::Balance ||
                             x.diag.back.reason == ControlReason::Balance ||
                             x.diag.pelvis.reason == ControlReason::Balance;
  EXPECT_TRUE(balance_acted);
}
