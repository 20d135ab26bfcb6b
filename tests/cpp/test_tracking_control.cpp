// Tracking control (2.4) with the supporting-limb hold: the squat is tracked almost exactly
// and the supporting feet do not slide; after a velocity disturbance the figure returns to the
// desired motion; the PD baseline tracks too.
#include <gtest/gtest.h>

#include <cmath>

#include "core/action/keyframed_action.hpp"
#include "core/control/tracking_control.hpp"
#include "core/sim/integrate.hpp"
#include "core/sim/support_hold.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;

namespace {

const Clip& squat() {
  static const Clip c =
      load_keyframed_action(test::source_path("data/actions/squat.json"), test::humanoid());
  return c;
}

BodyState start_of(const Clip& c, const Model& m) {
  ClipSample smp = ClipSample::for_clip(c);
  sample_clip(c, 0.0, smp);
  BodyState s = BodyState::standing(m);
  s.root_position = smp.root_position;
  s.root_orientation = smp.root_orientation;
  s.q = smp.q;
  s.qd = smp.qd;
  return s;
}

struct TrackingRun {
  double rms_deg = 0, max_deg = 0, late_max_deg = 0, foot_slide = 0;
};

TrackingRun run_tracking(const Clip& c, BodyState s, const TrackingOptions& o,
                         int disturb_frame = -1) {
  const Model& m = test::humanoid();
  TrackingState tr;
  TrackingWorkspace ws(m);
  Kinematics k(m);
  BodyAcceleration acc = BodyAcceleration::zero(m);
  ClipSample want = ClipSample::for_clip(c);
  const double dt = 1.0 / 30.0;
  TrackingRun r;
  double sum = 0;
  int count = 0;
  Vec3 foot0[2];
  for (int f = 0; f < 90; ++f) {
    const double t = f * dt;
    if (f == disturb_frame) s.qd *= 0.0, s.qd[m.find_dof("waist_x")] = 2.0;
    forward_kinematics(m, s, k);
    update_anchors(m, c, t, k, tr);
    if (f == 0)
      for (int side = 0; side < 2; ++side) foot0[side] = k.origin[m.limbs[side].segments[2]];
    track_motion(m, s, c, t, tr, o, ws, acc);
    integrate_euler(acc, dt, s);
    hold_supporting_limbs(m, tr, s, k);
    forward_kinematics(m, s, k);
    for (int side = 0; side < 2; ++side)
      r.foot_slide =
          std::max(r.foot_slide, glm::length(k.origin[m.limbs[side].segments[2]] - foot0[side]));
    sample_clip(c, t + dt, want);
    for (int d = 0; d < m.dof_count(); ++d) {
      const double e = std::abs(s.q[d] - want.q[d]) * 180.0 / M_PI;
      sum += e * e;
      ++count;
      r.max_deg = std::max(r.max_deg, e);
      if (f >= 80) r.late_max_deg = std::max(r.late_max_deg, e);
    }
  }
  r.rms_deg = std::sqrt(sum / count);
  return r;
}

}  // namespace

TEST(TrackingControl, TracksTheSquatAlmostExactlyWithoutFootSlide) {
  const Model& m = test::humanoid();
  const TrackingRun r = run_tracking(squat(), start_of(squat(), m), TrackingOptions{});
  EXPECT_LT(r.rms_deg, 1.0);  // issue 4 (a): RMS tracking error under 1°
  EXPECT_LT(r.max_deg, 3.0);
  EXPECT_LT(r.foot_slide, 1e-6);
}

TEST(TrackingControl, ReturnsToTheDesiredMotionAfterADisturbance) {
  const Model& m = test::humanoid();
  const TrackingRun r = run_tracking(squat(), start_of(squat(), m), TrackingOptions{}, 20);
  EXPECT_GT(r.max_deg, 3.0);       // the disturbance shows
  EXPECT_LT(r.late_max_deg, 1.0);  // and is gone by the end
  EXPECT_LT(r.foot_slide, 1e-6);
}

TEST(TrackingControl, PdBaselineTracksToo) {
  const Model& m = test::humanoid();
  TrackingOptions o;
  o.law = TrackingLaw::Pd;
  const TrackingRun r = run_tracking(squat(), start_of(squat(), m), o);
  EXPECT_LT(r.rms_deg, 3.0);
  EXPECT_LT(r.foot_slide, 1e-6);
}
