// A character's reaction generator in the world (server/core/world/character_reactions.hpp):
// with the world's synthesizer and the simulator, a push on the pelvis starts a protective
// step, a harder one the fall backward, and the events carry the reaction's kind.
#include <gtest/gtest.h>

#include "world_character_fixture.hpp"

namespace kinedyn::world {
namespace {

struct Fixture : WorldCharacterFixture {
  /// `ticks` ticks; a push on the pelvis from the front before tick `push_tick`.
  void run(int ticks, int push_tick, double push_ns) {
    for (int t = 1; t <= ticks; ++t) {
      if (t == push_tick) push_pelvis(push_ns);
      step();
    }
  }
  const CharacterEvent* first(EventKind k) const {
    for (const CharacterEvent& e : events)
      if (e.kind == k) return &e;
    return nullptr;
  }
  const CharacterEvent* first(EventKind k, const std::string& action) const {
    for (const CharacterEvent& e : events)
      if (e.kind == k && e.action && e.action->name == action) return &e;
    return nullptr;
  }
};

// A reactive action is an action like a requested one: ACTION_STARTED at the reaction's tick,
// after its REACTION_STARTED, and the action it interrupted ends (value 1: interrupted).
void expect_started_by_reaction(const Fixture& f, const std::string& action,
                                const std::string& interrupted) {
  const CharacterEvent* r = f.first(EventKind::ReactionStarted);
  const CharacterEvent* s = f.first(EventKind::ActionStarted, action);
  ASSERT_NE(r, nullptr);
  ASSERT_NE(s, nullptr) << "no action_started for " << action;
  EXPECT_EQ(s->tick, r->tick);
  EXPECT_EQ(s->character, 1u);
  EXPECT_GT(s, r);  // the cause first
  const CharacterEvent* ended = f.first(EventKind::ActionEnded, interrupted);
  ASSERT_NE(ended, nullptr);
  EXPECT_EQ(ended->tick, r->tick);
  EXPECT_EQ(ended->value, 1.0);
}

TEST(WorldCharacterReactions, APushOnThePelvisStartsAProtectiveStep) {
  Fixture f;
  f.run(6, 4, 10.0);
  const CharacterEvent* e = f.first(EventKind::ReactionStarted);
  ASSERT_NE(e, nullptr);
  EXPECT_STREQ(e->detail, "protective_step");
  EXPECT_EQ(e->tick, 4u);
  EXPECT_EQ(e->character, 1u);
  EXPECT_EQ(f.cs.state.current->name, "protective_step");
  expect_started_by_reaction(f, "protective_step", "still");
}

// Session 8: the step is one the dynamic control holds (3.5.1 with the connective action of
// 3.4.3): its weight shift onto the base foot is slow enough for the ZMP, it lands and ends on
// both feet, and the figure stands again without falling.  Session 9: across eq. 3.6's band
// (8–12 N·s on the pelvis move it back at 0.6–0.9 m/s), with the root tracked toward its
// desired state at most 0.5 s ahead (TrackingOptions::max_root_horizon, the world's setting):
// before, the pushed pelvis pitched forward at 4–5 rad/s toward a target at the step's end,
// seconds away, and 8/12 N·s fell (measured: 12 N·s pushed before tick 11 fell at tick 73).
class AProtectiveStep : public ::testing::TestWithParam<double> {};

TEST_P(AProtectiveStep, IsHeldAndEndsOnBothFeet) {
  Fixture f;
  f.run(120, 11, GetParam());
  const CharacterEvent* e = f.first(EventKind::ReactionStarted);
  ASSERT_NE(e, nullptr);
  EXPECT_STREQ(e->detail, "protective_step");
  EXPECT_EQ(e->tick, 11u);
  EXPECT_EQ(f.first(EventKind::Fell), nullptr);
  for (const CharacterEvent& ev : f.events)
    if (ev.kind == EventKind::ReactionStarted) {
      EXPECT_STREQ(ev.detail, "protective_step");
    }
  const CharacterEvent* done = f.first(EventKind::Recovered);
  ASSERT_NE(done, nullptr) << "the protective step did not end";
  EXPECT_FALSE(f.sim.fell);
  EXPECT_EQ(f.sim.regime, SupportRegime::Balanced);
  EXPECT_TRUE(f.sim.tracking.anchors[static_cast<int>(LimbId::RightLeg)].active);
  EXPECT_TRUE(f.sim.tracking.anchors[static_cast<int>(LimbId::LeftLeg)].active);
  // The right foot stepped back (eq. 3.8), the left one stayed.
  const Vec3 right = f.sim.tracking.anchors[static_cast<int>(LimbId::RightLeg)].position;
  const Vec3 left = f.sim.tracking.anchors[static_cast<int>(LimbId::LeftLeg)].position;
  EXPECT_LT(right.z, left.z - 0.2);
  // Standing still on them at the end (the pelvis at rest over the feet).
  EXPECT_LT(glm::length(f.sim.body.root_linear_velocity), 0.05);
}

INSTANTIATE_TEST_SUITE_P(WorldCharacterReactions, AProtectiveStep,
                         ::testing::Values(8.0, 10.0, 12.0));

TEST(WorldCharacterReactions, AHarderPushStartsTheFallBackward) {
  Fixture f;
  f.run(5, 4, 20.0);
  const CharacterEvent* e = f.first(EventKind::ReactionStarted);
  ASSERT_NE(e, nullptr);
  EXPECT_STREQ(e->detail, "fall");
  EXPECT_EQ(e->value, static_cast<double>(FallDirection::Backward));
  EXPECT_EQ(f.cs.state.current->name, "fall_backward");
  EXPECT_TRUE(f.cs.state.falling);
  expect_started_by_reaction(f, "fall_backward", "still");
}

TEST(WorldCharacterReactions, StandingStillNothingHappens) {
  Fixture f;
  f.run(20, -1, 0.0);
  EXPECT_EQ(f.first(EventKind::ReactionStarted), nullptr);
  // No reaction, no reactive action: nothing starts (the still the synthesizer was built
  // with started before the first tick).
  EXPECT_EQ(f.first(EventKind::ActionStarted), nullptr);
}

}  // namespace
}  // namespace kinedyn::world
