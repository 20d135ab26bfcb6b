// A character's reaction generator in the world (server/core/world/character_reactions.hpp):
// with the world's synthesizer and the simulator, a push on the pelvis starts a protective
// step, a harder one the fall backward, and the events carry the reaction's kind.
#include <gtest/gtest.h>

#include "core/world/action_libraries.hpp"
#include "core/world/character_reactions.hpp"
#include "test_helpers.hpp"

namespace kinedyn::world {
namespace {

struct Fixture {
  std::shared_ptr<const Model> model = std::make_shared<const Model>(test::humanoid());
  ActionLibraries libraries{test::source_path("data")};
  std::shared_ptr<synth::SharedActionLibrary> lib = libraries.for_model(model);
  PreparedReactions prepared = prepared_reactions(*lib->current());
  CharacterSynth cs{*model, lib->current()->find("still"), lib->current()->longest_action()};
  CharacterSimulation sim{*model};
  SimulationWorkspace ws{*model};
  CharacterReactions reactions{*model};
  SimulationSettings settings;
  Kinematics kin{*model};
  std::vector<CharacterEvent> events;

  /// Ticks as the world runs them: synthesizer, simulator, reactions; a push on the pelvis
  /// from the front before tick `push_tick`.
  void run(int ticks, int push_tick, double push_ns) {
    for (Tick t = 1; t <= static_cast<Tick>(ticks); ++t) {
      if (t == static_cast<Tick>(push_tick)) {
        forward_kinematics(*model, sim.body, kin);
        update_anchors(*model, synth::target_motion(cs.state), sim.motion_time, kin, sim.tracking);
        const int pelvis = model->find_segment("pelvis");
        apply_external_impulse(*model, sim, pelvis, world_point(kin, pelvis, Vec3(0.0, 0.0, 0.12)),
                               Vec3(0.0, 0.0, -push_ns), ws);
      }
      step_character_synth(*model, cs, nullptr, 0, sim.motion_time, 1, t, events);
      simulate_step(*model, synth::target_motion(cs.state), settings, sim, ws);
      step_character_reactions(*model, &prepared, settings.dt, sim, ws, cs, reactions, 1, t,
                               events);
    }
  }
  const CharacterEvent* first(EventKind k) const {
    for (const CharacterEvent& e : events)
      if (e.kind == k) return &e;
    return nullptr;
  }
};

TEST(WorldCharacterReactions, APushOnThePelvisStartsAProtectiveStep) {
  Fixture f;
  f.run(6, 4, 10.0);
  const CharacterEvent* e = f.first(EventKind::ReactionStarted);
  ASSERT_NE(e, nullptr);
  EXPECT_STREQ(e->detail, "protective_step");
  EXPECT_EQ(e->tick, 4u);
  EXPECT_EQ(e->character, 1u);
  EXPECT_EQ(f.cs.state.current->name, "protective_step");
}

TEST(WorldCharacterReactions, AHarderPushStartsTheFallBackward) {
  Fixture f;
  f.run(5, 4, 20.0);
  const CharacterEvent* e = f.first(EventKind::ReactionStarted);
  ASSERT_NE(e, nullptr);
  EXPECT_STREQ(e->detail, "fall");
  EXPECT_EQ(e->value, static_cast<double>(FallDirection::Backward));
  EXPECT_EQ(f.cs.state.current->name, "fall_backward");
  EXPECT_TRUE(f.cs.state.falling);
}

TEST(WorldCharacterReactions, StandingStillNothingHappens) {
  Fixture f;
  f.run(20, -1, 0.0);
  EXPECT_EQ(f.first(EventKind::ReactionStarted), nullptr);
}

}  // namespace
}  // namespace kinedyn::world
