// Nothing allocates on the per-tick path (DESIGN.md): a world of characters receiving impulses,
// forces and loads every tick is stepped with every global allocation counted.  This binary
// replaces the global operator new for that reason.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "core/world/character_factory.hpp"
#include "core/world/world.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;
using namespace kinedyn::world;

TEST(WorldAllocation, CounterSeesAllocations) {
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<double>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 2);  // the vector object and its buffer
}

TEST(WorldAllocation, SteadyTicksAllocateNothing) {
  auto model = std::make_shared<const Model>(test::humanoid());
  CharacterFactory factory(test::source_path("data"));
  ThreadPool pool(2);
  World w(1, "arena", WorldSettings{}, &pool);
  // A row of characters 0.8 m apart (standing, colliding only if pushed), every fourth in a
  // skirt: the step, the collision stage and the cloth all run.
  for (CharacterId id = 1; id <= 64; ++id) {
    SpawnResult r = build_character(factory, id, model, Vec3(0.8 * id - 26.0, 0.0, 0.0), 0.0,
                                    id % 4 == 0 ? "skirt" : "");
    ASSERT_EQ(r.problem, SpawnProblem::None) << r.message;
    w.submit(SpawnCommand{std::move(r.character)});
  }
  // Commands are built on the requesting thread (where allocation is fine); the tick only moves
  // them.  Each tick gets the same mix, so the vectors reach their working sizes in warm-up.
  auto submit_inputs = [&](Tick t) {
    for (CharacterId id = 1; id <= 64; id += 3) {
      ImpulseCommand p;
      p.character = id;
      p.impulse.segment = 1;
      p.impulse.impulse = Vec3(1.0, 0.0, 0.0);
      w.submit(p);
      ForceCommand f;
      f.character = id;
      f.force.segment = 2;
      f.force.force = Vec3(0.0, 0.0, 5.0);
      f.force.duration = 2.0 / 30.0;
      w.submit(f);
      w.submit(LoadCommand{id, (t % 2) ? Hand::Left : Hand::Right, (t % 4 < 2) ? 1.5 : 0.0});
    }
  };
  for (Tick t = 0; t < 10; ++t) {
    submit_inputs(t);
    w.tick(nullptr);
  }
  long during_ticks = 0;
  for (Tick t = 10; t < 40; ++t) {
    submit_inputs(t);
    g_allocations = 0;
    g_counting = true;
    w.tick(nullptr);
    g_counting = false;
    during_ticks += g_allocations.load();
  }
  EXPECT_EQ(during_ticks, 0);
  for (const auto& c : w.characters())
    EXPECT_EQ(c->rejected_inputs, 0u)
        << "character " << c->id << " finite " << c->state.q.allFinite() << " root "
        << c->state.root_position.x << "," << c->state.root_position.y << " regime "
        << regime_name(c->sim.regime) << " fell " << c->sim.fell << " load "
        << c->inputs.hand_load[0] << "," << c->inputs.hand_load[1];
  EXPECT_EQ(w.characters().size(), 64u);
  EXPECT_GT(w.characters()[0]->record.impulses, 0u);
}
