// Characters with a motion synthesizer (core/world/character_synth.hpp) tick without allocating
// while no transition happens (DESIGN.md): a world of them, each inside its still action, is
// stepped with every global allocation counted.  This binary replaces the global operator new.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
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
