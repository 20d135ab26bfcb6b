// The motion synthesizer (dissertation 3.4; server/core/synth/synthesizer.hpp): blending and
// connection of the shipped actions, the acceptance rules with their reasons, and the defined
// answers to bad requests.
#include <gtest/gtest.h>

#include <cmath>

#include "core/common/error.hpp"
#include "core/synth/action_library.hpp"
#include "core/synth/synthesizer.hpp"
#include "test_helpers.hpp"

namespace kinedyn::synth {
namespace {

constexpr double kDt = 1.0 / 30.0;

const Model& model() { return test::humanoid(); }

std::shared_ptr<const ActionLibrary> library() {
  static const auto lib =
      load_action_library(std::make_shared<const Model>(model()), test::source_path("data"));
  return lib;
}

std::shared_ptr<const Action> act(const char* name) {
  auto a = library()->find(name);
  EXPECT_TRUE(a) << name;
  return a;
}

SynthRequest req(const char* name, Transition t, Timing timing = Timing::AfterCurrent) {
  SynthRequest r;
  r.action = act(name);
  r.transition = t;
  r.timing = timing;
  return r;
}

/// One character's synthesizer, stepped like the world steps it (motion time + dt, held at
/// the target motion's end), recording the target posture at every tick.
struct SynthRun {
  SynthesizerState state{model(), library()->longest_action()};
  SynthesizerWorkspace ws{model()};
  double m = 0.0;
  ClipSample sample;
  BodyState pose = BodyState::standing(model());
  Kinematics kin{model()};
  std::vector<Eigen::VectorXd> q;  // per tick
  std::vector<Vec3> root, right_foot, left_foot;
  std::vector<std::vector<Constraint>> feet;  // right, left constraint per tick
  std::vector<SynthEvent> events;
  std::vector<int> transition_ticks;

  explicit SynthRun(const char* first) {
    start_synthesizer(model(), state, ws, act(first), m);
    for (int e = 0; e < state.event_count; ++e) events.push_back(state.events[e]);
  }

  void tick(int n = 1) {
    for (int i = 0; i < n; ++i) {
      const long before = state.transitions;
      clear_events(state);
      synthesizer_step(model(), state, ws, m);
      for (int e = 0; e < state.event_count; ++e) events.push_back(state.events[e]);
      if (state.transitions != before) transition_ticks.push_back(static_cast<int>(q.size()));
      record();
      m = std::min(m + kDt, target_motion(state).t_total);
    }
  }
  void record() {
    const Clip& c = target_motion(state);
    sample_clip(c, m, sample);
    pose.root_position = sample.root_position;
    pose.root_orientation = sample.root_orientation;
    pose.q = sample.q;
    forward_kinematics(model(), pose, kin);
    q.push_back(sample.q);
    root.push_back(sample.root_position);
    right_foot.push_back(kin.origin[model().limbs[0].segments[2]]);
    left_foot.push_back(kin.origin[model().limbs[1].segments[2]]);
    feet.push_back(
        {constraint_at(c, ClipPart::RightFoot, m), constraint_at(c, ClipPart::LeftFoot, m)});
  }
  int count(SynthEventKind k) const {
    int n = 0;
    for (const auto& e : events) n += e.kind == k;
    return n;
  }
  /// The largest change of finite-difference joint velocity between ticks in [from, to).
  double max_velocity_jump(int from, int to) const {
    double worst = 0.0;
    for (int k = std::max(from, 2); k < std::min(to, static_cast<int>(q.size())); ++k) {
      const Eigen::VectorXd v1 = (q[k] - q[k - 1]) / kDt, v0 = (q[k - 1] - q[k - 2]) / kDt;
      worst = std::max(worst, (v1 - v0).cwiseAbs().maxCoeff());
    }
    return worst;
  }
};

/// The largest velocity jump a tick shows inside an action played alone (its own acceleration
/// over one tick): the yardstick for what a transition adds.
double own_velocity_jump(const char* name) {
  SynthRun r(name);
  r.tick(static_cast<int>(std::ceil(act(name)->clip.t_total / kDt)) + 1);
  return r.max_velocity_jump(0, static_cast<int>(r.q.size()));
}

/// The largest distance the left foot / any joint angle moves in one tick of an action alone.
double own_foot_step(const char* name) {
  SynthRun r(name);
  r.tick(static_cast<int>(std::ceil(act(name)->clip.t_total / kDt)) + 1);
  double worst = 0.0;
  for (size_t k = 1; k < r.q.size(); ++k)
    worst = std::max(worst, glm::length(r.left_foot[k] - r.left_foot[k - 1]));
  return worst;
}
double own_angle_step(const char* name) {
  SynthRun r(name);
  r.tick(static_cast<int>(std::ceil(act(name)->clip.t_total / kDt)) + 1);
  double worst = 0.0;
  for (size_t k = 1; k < r.q.size(); ++k)
    worst = std::max(worst, (r.q[k] - r.q[k - 1]).cwiseAbs().maxCoeff());
  return worst;
}

TEST(SynthBlend, SameConstraintsIsContinuousAndTheSupportingFootStays) {
  SynthRun r("still");
  const SynthDecision d =
      request_action(model(), r.state, r.ws, req("step_forward", Transition::Blend), r.m);
  ASSERT_TRUE(d.accepted) << d.message;
  EXPECT_NEAR(d.starts_in, 2.0 - 0.3, 1e-9);  // when still's terminal phase begins
  r.tick(60 + 132);                           // still, then the 4.4 s step
  ASSERT_EQ(r.transition_ticks.size(), 1u);
  const int t0 = r.transition_ticks[0];
  EXPECT_EQ(t0, 51);  // 1.7 s
  // Continuity: still and step_forward share the still posture, so the blend adds no velocity
  // jump beyond what step_forward itself has from one tick to the next (eq. 3.2 with θ1 = θ2
  // at the overlap start: the jump is |θ2 − θ1|·dα/dt ≈ 0), with 10% margin.
  const double own = own_velocity_jump("step_forward");
  EXPECT_LE(r.max_velocity_jump(t0 - 3, t0 + 12), 1.1 * own + 1e-6);
  // The right foot supports through the blend (0.3 s) and until 2.9 s into the step: fixed.
  for (int k = t0 - 5; k < t0 + 30; ++k)
    EXPECT_LT(glm::length(r.right_foot[k] - r.right_foot[t0 - 5]), 1e-6) << k;
  EXPECT_EQ(r.count(SynthEventKind::Started), 2);
  EXPECT_EQ(r.count(SynthEventKind::Finished), 2);  // still (when its weight reached 0), the step
}

TEST(SynthBlend, HeldFootIsKeptAndThenBlendedIntoTheNewTrajectory) {
  // Figure 3.3: still placed where the step left the feet, then the kick's left foot leaves
  // from where it was held (no jump) and lands on the kick's own trajectory.
  SynthRun r("step_forward");
  // The left foot of the step lands 1 cm off (as a reaction would leave it): an IMMEDIATE blend
  // of still at the step's end sees the feet where the step put them.
  ASSERT_TRUE(
      request_action(model(), r.state, r.ws, req("still", Transition::Blend), r.m).accepted);
  ASSERT_TRUE(request_action(model(), r.state, r.ws, req("kick", Transition::Blend), r.m).accepted);
  r.tick(132 + 60 + 108 + 5);  // the step (4.4 s), still, the kick (3.6 s)
  EXPECT_EQ(r.count(SynthEventKind::Rejected), 0);
  ASSERT_EQ(r.transition_ticks.size(), 2u);
  // Feet never jump between ticks; supporting feet never move.
  for (size_t k = 1; k < r.q.size(); ++k) {
    EXPECT_LT(glm::length(r.left_foot[k] - r.left_foot[k - 1]), 1.1 * own_foot_step("kick")) << k;
    for (int f = 0; f < 2; ++f) {
      const auto& foot = f == 0 ? r.right_foot : r.left_foot;
      if (r.feet[k][f] == Constraint::Supporting && r.feet[k - 1][f] == Constraint::Supporting) {
        EXPECT_LT(glm::length(foot[k] - foot[k - 1]), 1e-5) << "foot " << f << " tick " << k;
      }
    }
  }
  // The kick happened 0.30 m ahead, where the step left the character.
  const size_t last = r.q.size() - 1;
  EXPECT_NEAR(r.left_foot[last].z, 0.30, 1e-3);
  EXPECT_NEAR(r.root[last].z, 0.30, 1e-3);
}

TEST(SynthBlend, RejectedWhenConstraintsDiffer) {
  SynthRun r("step_forward");
  r.tick(42);  // 1.4 s: the left foot is in the air (spatial), still has it supporting
  SynthDecision d = request_action(model(), r.state, r.ws,
                                   req("still", Transition::Blend, Timing::Immediate), r.m);
  EXPECT_FALSE(d.accepted);
  EXPECT_EQ(d.reason, RejectReason::ConstraintMismatch);
  EXPECT_STREQ(reason_code(d.reason), "constraint_mismatch");
  EXPECT_NE(d.message.find("left_foot is spatial"), std::string::npos) << d.message;
  EXPECT_EQ(d.message.find("right_foot"), std::string::npos) << d.message;
  EXPECT_EQ(d.id, 0u);
  // Lying down starts the get-up: the root differs from a standing action's.
  SynthRun s("still");
  d = request_action(model(), s.state, s.ws, req("deepmimic_getup_faceup", Transition::Blend), s.m);
  EXPECT_EQ(d.reason, RejectReason::ConstraintMismatch);
  EXPECT_NE(d.message.find("root is spatial"), std::string::npos) << d.message;
}

TEST(SynthConnect, AcceptedWithACommonSupportingFootWhichStays) {
  SynthRun r("step_forward");
  r.tick(42);  // 1.4 s: left foot in the air, the right foot supporting
  const Vec3 base = r.right_foot.back();
  const SynthDecision d = request_action(model(), r.state, r.ws,
                                         req("still", Transition::Connect, Timing::Immediate), r.m);
  ASSERT_TRUE(d.accepted) << d.message;
  const ConnectiveResult& c = r.ws.last_connective;
  EXPECT_EQ(c.base_limb, 0);    // the right leg
  EXPECT_EQ(c.flying_limb, 1);  // the left leg moves from the air to still's place
  r.tick(static_cast<int>(std::round(c.duration / kDt)) + 5);
  for (size_t k = 42; k < r.q.size(); ++k)
    EXPECT_LT(glm::length(r.right_foot[k] - base), 1e-5) << k;
  // Still is placed by the base foot: the left foot lands beside the right one.
  const Vec3 lf = r.left_foot.back();
  EXPECT_NEAR(lf.x - base.x, 0.18, 1e-3);
  EXPECT_NEAR(lf.z - base.z, 0.0, 1e-3);
  EXPECT_NEAR(lf.y, 0.08, 1e-3);
}

TEST(SynthConnect, RejectedWithoutACommonSupport) {
  // An action that starts on no support (both feet spatial, as a jump would).
  auto a = std::make_shared<Action>(*act("still"));
  a->name = "hover";
  for (int p : {1, 2}) a->clip.constraints[p] = {{0.0, a->clip.t_total, Constraint::Spatial}};
  SynthRun r("still");
  SynthRequest q;
  q.action = a;
  q.transition = Transition::Connect;
  SynthDecision d = request_action(model(), r.state, r.ws, q, r.m);
  EXPECT_FALSE(d.accepted);
  EXPECT_EQ(d.reason, RejectReason::NoCommonSupport);
  EXPECT_STREQ(reason_code(d.reason), "no_common_support");
  q.transition = Transition::Blend;
  EXPECT_EQ(request_action(model(), r.state, r.ws, q, r.m).reason,
            RejectReason::ConstraintMismatch);
  // Root conditions differ (standing → lying): root_mismatch.
  d = request_action(model(), r.state, r.ws, req("deepmimic_getup_faceup", Transition::Connect),
                     r.m);
  EXPECT_EQ(d.reason, RejectReason::RootMismatch);
}

// Chains of the dissertation's Figure 3.8 (a): still → step forward → still → kick.
class SynthChain : public ::testing::TestWithParam<Transition> {};

TEST_P(SynthChain, StillStepStillKick) {
  SynthRun r("still");
  for (const char* name : {"step_forward", "still", "kick"}) {
    const SynthDecision d = request_action(model(), r.state, r.ws, req(name, GetParam()), r.m);
    ASSERT_TRUE(d.accepted) << name << ": " << d.message;
  }
  r.tick(60 + 132 + 60 + 108 + 30);
  EXPECT_EQ(r.count(SynthEventKind::Rejected), 0);
  EXPECT_EQ(r.count(SynthEventKind::Started), 4);
  EXPECT_EQ(r.count(SynthEventKind::Finished), 4);
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events.back().kind, SynthEventKind::Finished);
  EXPECT_EQ(r.events.back().action->name, "kick");
  // The chain ends 0.30 m ahead, in the still posture, and nothing ever jumps.
  const size_t last = r.q.size() - 1;
  EXPECT_NEAR(r.root[last].z, 0.30, 1e-3);
  EXPECT_LT(r.q[last].cwiseAbs().maxCoeff(), 1e-3);
  // Bounds (per tick: angle change and change of finite-difference velocity).  Connection:
  // every junction is at the same posture and the connective actions are short holds, so
  // nothing exceeds what the actions do alone (10% margin).  Blending (eq. 3.2) with linear
  // weights adds (θ2 − θ1)·dα/dt, dα/dt ≤ 1/Tinit2: here A is the still posture, θ2 − θ1 the
  // kick's own excursion D over its initial phase, so a tick can move D·dt/Tinit2 more and the
  // velocity can jump by D/Tinit2 more, at the kink where α reaches 1.
  const double own_step = std::max(own_angle_step("kick"), own_angle_step("step_forward"));
  const double own_jump = std::max(own_velocity_jump("step_forward"), own_velocity_jump("kick"));
  double extra_step = 0.0, extra_jump = 0.0;
  if (GetParam() == Transition::Blend) {
    const Clip& kick = act("kick")->clip;
    ClipSample s0 = ClipSample::for_clip(kick), s = ClipSample::for_clip(kick);
    sample_clip(kick, 0.0, s0);
    double excursion = 0.0;
    for (double t = 0.0; t <= kick.t_init + 1e-9; t += kDt / 4) {
      sample_clip(kick, t, s);
      excursion = std::max(excursion, (s.q - s0.q).cwiseAbs().maxCoeff());
    }
    extra_step = excursion * kDt / kick.t_init;
    extra_jump = excursion / kick.t_init;
  }
  for (size_t k = 1; k < r.q.size(); ++k) {
    EXPECT_LT(glm::length(r.root[k] - r.root[k - 1]), 0.05) << k;
    EXPECT_LT((r.q[k] - r.q[k - 1]).cwiseAbs().maxCoeff(), 1.1 * own_step + extra_step)
        << "tick " << k;
  }
  EXPECT_LE(r.max_velocity_jump(0, static_cast<int>(r.q.size())), 1.1 * own_jump + extra_jump);
}

INSTANTIATE_TEST_SUITE_P(Modes, SynthChain,
                         ::testing::Values(Transition::Blend, Transition::Connect),
                         [](const auto& p) { return std::string(transition_name(p.param)); });

TEST(SynthRequests, UnknownAndMisfitActionsAreClearErrors) {
  SynthRun r("still");
  SynthRequest q;
  SynthDecision d = request_action(model(), r.state, r.ws, q, r.m);
  EXPECT_EQ(d.reason, RejectReason::UnknownAction);
  EXPECT_STREQ(reason_code(d.reason), "unknown_action");
  auto a = std::make_shared<Action>(*act("still"));
  a->name = "alien";
  a->clip.dof_names[5] = "tail_x";
  q.action = a;
  d = request_action(model(), r.state, r.ws, q, r.m);
  EXPECT_EQ(d.reason, RejectReason::SkeletonMismatch);
  EXPECT_NE(d.message.find("tail_x"), std::string::npos) << d.message;
  EXPECT_THROW(start_synthesizer(model(), r.state, r.ws, a, r.m), Error);
  q = req("still", Transition::Blend);
  q.t_init = 99.0;
  EXPECT_EQ(request_action(model(), r.state, r.ws, q, r.m).reason, RejectReason::InvalidRequest);
}

TEST(SynthRequests, FallingHasADefinedAnswer) {
  SynthRun r("still");
  r.state.falling = true;  // what the reaction generator sets (3.5.2)
  SynthDecision d = request_action(model(), r.state, r.ws, req("still", Transition::Blend), r.m);
  EXPECT_FALSE(d.accepted);
  EXPECT_EQ(d.reason, RejectReason::Falling);
  EXPECT_STREQ(reason_code(d.reason), "falling");
  // A queued request that comes due while falling is rejected then, with the same reason.
  r.state.falling = false;
  ASSERT_TRUE(
      request_action(model(), r.state, r.ws, req("squat", Transition::Blend), r.m).accepted);
  r.state.falling = true;
  r.tick(60);
  ASSERT_EQ(r.count(SynthEventKind::Rejected), 1);
  for (const auto& e : r.events)
    if (e.kind == SynthEventKind::Rejected) {
      EXPECT_EQ(e.reason, RejectReason::Falling);
    }
  // The reaction generator's own requests go through.
  SynthRequest fall = req("squat", Transition::Blend, Timing::Immediate);
  fall.reactive = true;
  EXPECT_TRUE(request_action(model(), r.state, r.ws, fall, r.m).accepted);
}

TEST(SynthRequests, QueueLimitAndSupersededRequests) {
  SynthRun r("still");
  SynthesizerOptions o;
  o.queue_capacity = 2;
  EXPECT_TRUE(
      request_action(model(), r.state, r.ws, req("squat", Transition::Blend), r.m, o).accepted);
  EXPECT_TRUE(
      request_action(model(), r.state, r.ws, req("still", Transition::Blend), r.m, o).accepted);
  SynthDecision d = request_action(model(), r.state, r.ws, req("still", Transition::Blend), r.m, o);
  EXPECT_EQ(d.reason, RejectReason::QueueFull);
  SynthRequest now = req("squat", Transition::Blend, Timing::Immediate);
  now.reactive = true;
  now.clear_queue = true;
  d = request_action(model(), r.state, r.ws, now, r.m, o);
  ASSERT_TRUE(d.accepted);
  EXPECT_EQ(r.state.queue_size, 0);
  int superseded = 0;
  for (int i = 0; i < r.state.event_count; ++i)
    superseded += r.state.events[i].reason == RejectReason::Superseded;
  EXPECT_EQ(superseded, 2);
}

TEST(SynthRecovery, GoesBackToTheCurrentActionsInitialPosture) {
  SynthRun r("squat");
  r.tick(20);
  BodyState bent = BodyState::standing(model());
  sample_clip(target_motion(r.state), r.m, r.sample);
  bent.root_position = r.sample.root_position;
  bent.root_orientation = r.sample.root_orientation;
  bent.q = r.sample.q;
  bent.q[model().find_dof("waist_x")] += 0.4;  // bent over further than the squat asks
  const SynthDecision d = request_recovery(model(), r.state, r.ws, bent, r.m);
  ASSERT_TRUE(d.accepted) << d.message;
  EXPECT_EQ(r.state.current->name, "recovery");
  const Clip& c = target_motion(r.state);
  sample_clip(c, 0.0, r.sample);
  EXPECT_NEAR(r.sample.q[model().find_dof("waist_x")], bent.q[model().find_dof("waist_x")], 1e-6);
  sample_clip(c, c.t_total, r.sample);
  const Clip& squat = act("squat")->clip;
  ClipSample s0 = ClipSample::for_clip(squat);
  sample_clip(squat, 0.0, s0);
  EXPECT_LT((r.sample.q - s0.q).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(glm::length(r.sample.root_position - s0.root_position), 1e-6);
}

}  // namespace
}  // namespace kinedyn::synth
