// Characters with a motion synthesizer (core/world/character_synth.hpp) tick without allocating
// while no transition happens (DESIGN.md): a world of them, each inside its still action, is
// stepped with every global allocation counted.  This binary replaces the global operator new.
#include <gtest/gtest.h>

#include <string>

#include "allocation_counter.hpp"
#include "core/synth/transition_rules.hpp"
#include "core/world/action_libraries.hpp"
#include "core/world/character_factory.hpp"
#include "core/world/world.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;
using namespace kinedyn::world;

TEST(WorldSynthAllocation, SteadyTicksAllocateNothing) {
  auto model = std::make_shared<const Model>(test::humanoid());
  ActionLibraries libraries(test::source_path("data"));
  const auto lib = libraries.for_model(model)->current();
  CharacterFactory factory(test::source_path("data"));
  ThreadPool pool(2);
  World w(1, "arena", WorldSettings{}, &pool);
  for (CharacterId id = 1; id <= 32; ++id) {  // a row 0.8 m apart
    auto c =
        build_character(factory, id, model, Vec3(0.8 * id - 13.0, 0.0, 0.0), 0.0, "").character;
    c->synth = std::make_unique<CharacterSynth>(*model, lib->find("still"), lib->longest_action());
    w.submit(SpawnCommand{std::move(c)});
  }
  for (Tick t = 0; t < 5; ++t) w.tick(nullptr);
  long during_ticks = 0;
  for (Tick t = 5; t < 35; ++t) {  // inside still (2 s): no transition
    g_allocations = 0;
    g_counting = true;
    w.tick(nullptr);
    g_counting = false;
    during_ticks += g_allocations.load();
  }
  EXPECT_EQ(during_ticks, 0);
  ASSERT_EQ(w.characters().size(), 32u);
  EXPECT_EQ(w.characters()[0]->synth->state.current->name, "still");
  EXPECT_GT(w.characters()[0]->motion_time, 1.0);
}

// Requests the tick rejects (issue 10: nothing allocates on the per-tick path) — a fifth
// AFTER_CURRENT request behind a full queue (QUEUE_FULL) and a BLEND whose constraints do not
// match (CONSTRAINT_MISMATCH) — are ActionRejected events with the reason code, and the tick
// that rejects them builds no message.
TEST(WorldSynthAllocation, RejectedRequestsAllocateNothingInTheTick) {
  auto model = std::make_shared<const Model>(test::humanoid());
  ActionLibraries libraries(test::source_path("data"));
  const auto lib = libraries.for_model(model)->current();
  CharacterFactory factory(test::source_path("data"));
  World w(1, "arena", WorldSettings{}, nullptr);
  auto c = build_character(factory, 1, model, Vec3(0.0), 0.0, "").character;
  c->synth = std::make_unique<CharacterSynth>(*model, lib->find("still"), lib->longest_action());
  w.submit(SpawnCommand{std::move(c)});
  for (Tick t = 0; t < 3; ++t) w.tick(nullptr);
  // An action whose start does not match still's end under BLEND, found from the library.
  const synth::PartConstraints end = synth::constraints_at(lib->find("still")->clip, 1e9);
  std::shared_ptr<const synth::Action> mismatched;
  for (const synth::ActionEntry& entry : lib->entries()) {
    if (!entry.action) continue;
    if (synth::check_blend(end, synth::constraints_at(entry.action->clip, 0.0), "still", entry.name)
            .reason == synth::RejectReason::ConstraintMismatch) {
      mismatched = entry.action;
      break;
    }
  }
  ASSERT_NE(mismatched, nullptr) << "no shipped action mismatches still under BLEND";
  auto request = [&](std::shared_ptr<const synth::Action> a) {
    ActionRequest r{a->name, Transition::Blend, Timing::AfterCurrent};
    r.resolved = std::move(a);
    w.submit(ActionRequestCommand{1, std::move(r)});
  };
  request(mismatched);                                      // CONSTRAINT_MISMATCH
  for (int i = 0; i < 5; ++i) request(lib->find("still"));  // four queued, the fifth: full
  g_allocations = 0;
  g_counting = true;
  w.tick(nullptr);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  int full = 0, mismatch = 0;
  for (const CharacterEvent& e : w.characters()[0]->events) {
    if (e.kind != EventKind::ActionRejected) continue;
    full += std::string(e.detail) == synth::reason_code(synth::RejectReason::QueueFull);
    mismatch +=
        std::string(e.detail) == synth::reason_code(synth::RejectReason::ConstraintMismatch);
  }
  EXPECT_EQ(mismatch, 1);
  EXPECT_EQ(full, 1);
}
