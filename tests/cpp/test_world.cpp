// The world (server/core/world): commands applied at the next tick in arrival order, characters
// standing under dynamic control, impulses and forces through the simulator, collisions between
// characters, garments, determinism of a command log.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/common/memory_released.hpp"
#include "core/world/action_libraries.hpp"
#include "core/world/character_factory.hpp"
#include "core/world/character_step.hpp"
#include "core/world/character_synth.hpp"
#include "core/world/world.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;
using namespace kinedyn::world;

namespace {

std::shared_ptr<const Model> shared_humanoid() {
  static const auto m = std::make_shared<const Model>(test::humanoid());
  return m;
}

CharacterFactory& factory() {
  static CharacterFactory f(test::source_path("data"));
  return f;
}

SpawnCommand spawn(CharacterId id, Vec3 ground, double heading = 0.0,
                   const std::string& garment = "") {
  SpawnResult r = build_character(factory(), id, shared_humanoid(), ground, heading, garment);
  EXPECT_EQ(r.problem, SpawnProblem::None) << r.message;
  return SpawnCommand{std::move(r.character)};
}

ImpulseCommand impulse(CharacterId id, const std::string& segment, Vec3 p) {
  ImpulseCommand c;
  c.character = id;
  c.impulse.segment = shared_humanoid()->find_segment(segment);
  c.impulse.point = Vec3(0.0, 0.05, 0.0);
  c.impulse.impulse = p;
  return c;
}

const CharacterEvent* find_event(const Character& c, EventKind kind) {
  for (const auto& e : c.events)
    if (e.kind == kind) return &e;
  return nullptr;
}

}  // namespace

TEST(World, CommandIsAppliedAtTheTickSubmitReturns) {
  World w(1, "arena", WorldSettings{}, nullptr);
  EXPECT_EQ(w.next_tick(), 1u);
  auto t = w.submit(spawn(7, Vec3(1.0, 0.0, 2.0)));
  ASSERT_TRUE(t);
  EXPECT_EQ(*t, 1u);
  EXPECT_TRUE(w.characters().empty());  // nothing happens before the tick
  w.tick(nullptr);
  ASSERT_EQ(w.characters().size(), 1u);
  const Character& c = *w.characters()[0];
  EXPECT_EQ(c.id, 7u);
  EXPECT_EQ(c.spawn_tick, 1u);
  const CharacterEvent* e = find_event(c, EventKind::Spawned);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->tick, 1u);

  // A command submitted between ticks 1 and 2 is applied at tick 2, and its event is in frame 2.
  EXPECT_EQ(*w.submit(impulse(7, "head", Vec3(10.0, 0.0, 0.0))), 2u);
  w.tick(nullptr);
  EXPECT_EQ(w.frame_tick(), 2u);
  EXPECT_DOUBLE_EQ(w.frame_time(), 2.0 / 30.0);
  e = find_event(*w.characters()[0], EventKind::ImpulseReceived);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->tick, 2u);
  EXPECT_EQ(e->segment, shared_humanoid()->find_segment("head"));
  EXPECT_EQ(e->vector, Vec3(10.0, 0.0, 0.0));
  EXPECT_EQ(find_event(*w.characters()[0], EventKind::Spawned), nullptr);  // events are per tick
  EXPECT_EQ(w.commands_applied(), 2u);
}

TEST(World, CommandsOfOneTickApplyInArrivalOrder) {
  World w(1, "arena", WorldSettings{}, nullptr);
  w.submit(spawn(1, Vec3(0.0)));
  w.submit(LoadCommand{1, Hand::Left, 3.0});
  w.submit(LoadCommand{1, Hand::Left, 0.0});  // release after attach: ends empty-handed
  w.submit(LoadCommand{1, Hand::Right, 2.5});
  w.tick(nullptr);
  const Character& c = *w.characters()[0];
  ASSERT_EQ(c.events.size(), 4u);
  EXPECT_EQ(c.events[0].kind, EventKind::Spawned);
  EXPECT_EQ(c.events[1].kind, EventKind::LoadAttached);
  EXPECT_EQ(c.events[1].value, 3.0);
  EXPECT_EQ(c.events[2].kind, EventKind::LoadReleased);
  EXPECT_EQ(c.events[2].value, 3.0);  // the mass released
  EXPECT_EQ(c.events[3].kind, EventKind::LoadAttached);
  EXPECT_EQ(c.events[3].hand, static_cast<int>(Hand::Right));
  EXPECT_EQ(c.inputs.hand_load[static_cast<int>(Hand::Left)], 0.0);
  EXPECT_EQ(c.inputs.hand_load[static_cast<int>(Hand::Right)], 2.5);
  EXPECT_EQ(c.record.loads_attached, 2u);
  EXPECT_EQ(c.record.loads_released, 1u);
}

namespace {

double max_abs_angle(const Character& c) { return c.state.q.cwiseAbs().maxCoeff(); }

bool finite(const BodyState& s) {
  return is_finite(s.root_position) && is_finite(s.root_linear_velocity) &&
         std::isfinite(s.root_orientation.w) && s.q.allFinite() && s.qd.allFinite();
}

Vec3 foot(const Character& c, const char* name) {
  return c.kinematics.origin[c.model->find_segment(name)];
}

// An impulse on the chest from the character's front (its +Z at heading h), N·s.
ImpulseCommand push_from_front(CharacterId id, double heading, double ns) {
  ImpulseCommand c = impulse(id, "chest", Vec3(-std::sin(heading), 0.0, -std::cos(heading)) * ns);
  c.impulse.point = Vec3(0.0, 0.1, 0.1);
  return c;
}

}  // namespace

TEST(World, StandingCharacterUnderDynamicControlStaysStandingFor10Seconds) {
  World w(1, "arena", WorldSettings{}, nullptr);
  const double heading = 0.7;
  w.submit(spawn(3, Vec3(2.0, 0.0, -1.0), heading));
  w.tick(nullptr);
  const Character& c = *w.characters()[0];
  const Model& m = *c.model;
  const Vec3 root0 = c.state.root_position, right0 = foot(c, "r_foot"), left0 = foot(c, "l_foot");
  EXPECT_NEAR(root0.x, 2.0, 1e-9);
  EXPECT_NEAR(root0.z, -1.0, 1e-9);
  EXPECT_NEAR(root0.y, m.standing_root_height, 1e-9);
  for (int i = 0; i < 300; ++i) {
    w.tick(nullptr);
    ASSERT_EQ(c.sim.regime, SupportRegime::Balanced) << "tick " << w.frame_tick();
    EXPECT_EQ(find_event(c, EventKind::Fall), nullptr);
  }
  EXPECT_NEAR(c.state.root_position.y, root0.y, 0.02);
  EXPECT_LT(
      glm::length(Vec3(c.state.root_position.x - root0.x, 0.0, c.state.root_position.z - root0.z)),
      0.02);
  EXPECT_LT(glm::length(foot(c, "r_foot") - right0), 1e-6);  // the feet do not slide
  EXPECT_LT(glm::length(foot(c, "l_foot") - left0), 1e-6);
  // Still facing `heading` (forward is +Z turned towards +X).
  const Vec3 forward = c.kinematics.rotation[0] * Vec3(0.0, 0.0, 1.0);
  EXPECT_NEAR(std::atan2(forward.x, forward.z), heading, 0.02);
  // Every sole vertex still on y = 0; the frame pose is the world state's.
  for (const auto& v : m.sole)
    EXPECT_NEAR(world_point(c.kinematics, v.segment, v.point).y, 0.0, 1e-6);
  EXPECT_NEAR(glm::length(c.pose.rotation[0] - c.state.root_orientation), 0.0, 1e-15);
  EXPECT_TRUE(clip_finished(c));  // `still` has played to its end and is held
}

TEST(World, SmallPushShowsInThePoseAndBalanceIsRegained) {
  World w(1, "arena", WorldSettings{}, nullptr);
  const double heading = -1.2;
  w.submit(spawn(1, Vec3(-3.0, 0.0, 4.0), heading));
  w.tick(nullptr);
  const Character& c = *w.characters()[0];
  const Vec3 right0 = foot(c, "r_foot");
  w.submit(push_from_front(1, heading, 15.0));
  double peak = 0.0;
  for (int i = 0; i < 150; ++i) {
    w.tick(nullptr);
    peak = std::max(peak, max_abs_angle(c));
    EXPECT_EQ(find_event(c, EventKind::Fall), nullptr);
    ASSERT_TRUE(finite(c.state));
  }
  EXPECT_GT(peak, 0.3);               // the push shows (rad)
  EXPECT_LT(max_abs_angle(c), 0.15);  // and is absorbed: the still posture is regained
  EXPECT_EQ(c.sim.regime, SupportRegime::Balanced);
  EXPECT_FALSE(c.sim.fell);
  EXPECT_NEAR(c.state.root_position.y, c.model->standing_root_height, 0.03);
  // The push may lift a foot for a moment (the ground cannot pull); it lands where it was.
  EXPECT_LT(glm::length(foot(c, "r_foot") - right0), 0.01);
  EXPECT_EQ(c.record.impulses, 1u);
}

TEST(World, HugePushMakesTheCharacterFall) {
  World w(1, "arena", WorldSettings{}, nullptr);
  w.submit(spawn(1, Vec3(0.0), 0.3));
  w.tick(nullptr);
  const Character& c = *w.characters()[0];
  w.submit(push_from_front(1, 0.3, 300.0));
  Tick fell_at = 0;
  for (int i = 0; i < 90; ++i) {
    w.tick(nullptr);
    if (const CharacterEvent* e = find_event(c, EventKind::Fall)) {
      EXPECT_EQ(fell_at, 0u) << "one FALL event";
      fell_at = e->tick;
    }
    ASSERT_TRUE(finite(c.state)) << "tick " << w.frame_tick();
  }
  EXPECT_GT(fell_at, 0u);
  EXPECT_LT(fell_at, 10u);  // at once: the push throws it off its feet
  EXPECT_TRUE(c.sim.fell);
  EXPECT_EQ(c.sim.regime, SupportRegime::Unsupported);
  // On the floor: the pelvis low, nothing through the ground.
  EXPECT_LT(c.state.root_position.y, 0.6);
  for (int s = 0; s < c.model->segment_count(); ++s) EXPECT_GT(c.kinematics.origin[s].y, -0.05);
}

TEST(World, OverlappingCharactersArePushedApart) {
  World w(1, "arena", WorldSettings{}, nullptr);
  w.submit(spawn(1, Vec3(0.0, 0.0, 0.0)));
  w.submit(spawn(2, Vec3(0.25, 0.0, 0.0)));
  w.tick(nullptr);
  const Character& a = *w.characters()[0];
  const Character& b = *w.characters()[1];
  EXPECT_NE(find_event(a, EventKind::Collision), nullptr);
  EXPECT_NE(find_event(b, EventKind::Collision), nullptr);
  for (int i = 0; i < 60; ++i) w.tick(nullptr);
  const double apart = b.state.root_position.x - a.state.root_position.x;
  EXPECT_GT(apart, 0.4);  // pushed apart from 0.25 m
  EXPECT_LT(w.collisions().remaining_overlap(), 0.005);
  for (const Character* c : {&a, &b}) {
    EXPECT_FALSE(c->sim.fell);
    EXPECT_NEAR(c->state.root_position.y, c->model->standing_root_height, 0.03);
  }
}

TEST(World, CharacterThrownAgainstAnotherCollides) {
  // Character 1 is shoved (a force on its chest) into character 2, 0.7 m away: the collision
  // stage reports the contact, pushes 2 away and keeps the two from going through each other.
  World w(1, "arena", WorldSettings{}, nullptr);
  w.submit(spawn(1, Vec3(0.0, 0.0, 0.0)));
  w.submit(spawn(2, Vec3(0.7, 0.0, 0.0)));
  w.tick(nullptr);
  const Character& a = *w.characters()[0];
  const Character& b = *w.characters()[1];
  ForceCommand f;
  f.character = 1;
  f.force.segment = shared_humanoid()->find_segment("chest");
  f.force.force = Vec3(600.0, 0.0, 0.0);  // 180 N·s over 0.3 s: it falls against the other
  f.force.duration = 0.3;
  w.submit(f);
  Tick collided_at = 0;
  double farthest_b = b.state.root_position.x;
  for (int i = 0; i < 20; ++i) {
    w.tick(nullptr);
    if (!collided_at && find_event(b, EventKind::Collision)) {
      collided_at = w.frame_tick();
      EXPECT_NE(find_event(a, EventKind::Collision), nullptr);
    }
    EXPECT_LT(w.collisions().remaining_overlap(), 0.02) << "tick " << w.frame_tick();
    EXPECT_LT(a.state.root_position.x, b.state.root_position.x) << "tick " << w.frame_tick();
    ASSERT_TRUE(finite(a.state) && finite(b.state));
    farthest_b = std::max(farthest_b, b.state.root_position.x);
  }
  EXPECT_GT(collided_at, 0u);
  // The other one was pushed away (from 0.7 m; 0.718 m at ~tick 10 since session 7, 0.76 m
  // before, when the shoved figure's tracking pulled it upright in the world while it tipped:
  // it now tips and stumbles back from the contact, unsupported, instead of falling into the
  // other).  Where the two end up after that is not asserted: both may fall, and the fall is
  // decided by contact and support switches that a last-bit change in the joint angles' sines
  // can flip.
  EXPECT_GT(farthest_b, 0.71);
}

TEST(World, PersistingContactsPushOnBothFiguresAsOppositeReactionForces) {
  // 2.3.3: figures that stay in contact push on each other with a reaction force, "considered
  // in the inverse dynamics": while the jab's fist and forearm stay on the other's chest and arm
  // both standing figures carry equal and opposite forces in their loads (turned back into the
  // world), each the persisting contacts' impulse over the tick; with the setting off, none.
  ActionLibraries libraries(test::source_path("data"));
  for (const bool on : {true, false}) {
    WorldSettings settings;
    settings.collision_reaction_forces = on;
    World w(1, "arena", settings, nullptr);
    // Both with a motion synthesizer in the still posture, as the server spawns them.
    const auto lib = libraries.for_model(shared_humanoid())->current();
    for (const CharacterId id : {CharacterId{1}, CharacterId{2}}) {
      SpawnCommand s = id == 1 ? spawn(1, Vec3(0.0))                   // faces +Z
                               : spawn(2, Vec3(0.0, 0.0, 0.5), M_PI);  // faces it
      s.character->synth = std::make_unique<CharacterSynth>(*shared_humanoid(), lib->find("still"),
                                                            lib->longest_action());
      w.submit(std::move(s));
    }
    w.tick(nullptr);
    std::string problem;
    ActionRequest jab{"jab", Transition::Blend, Timing::Immediate};
    jab.resolved = libraries.resolve(shared_humanoid(), "jab", problem);
    ASSERT_NE(jab.resolved, nullptr) << problem;
    w.submit(ActionRequestCommand{2, jab});
    int ticks_with_forces = 0;
    for (int i = 0; i < 60; ++i) {
      w.tick(nullptr);
      const Character& a = *w.characters()[0];
      const Character& b = *w.characters()[1];
      if (a.sim.loads.forces.empty() && b.sim.loads.forces.empty()) continue;
      ++ticks_with_forces;
      Vec3 fa(0.0), fb(0.0);
      for (const ExternalForce& f : a.sim.loads.forces) fa += a.placement.vector_to_world(f.force);
      for (const ExternalForce& f : b.sim.loads.forces) fb += b.placement.vector_to_world(f.force);
      EXPECT_LT(glm::length(fa + fb), 1e-9 * (1.0 + glm::length(fa))) << "tick " << w.frame_tick();
      // Each persisting contact that carried an impulse P this tick acts as P / dt.
      Vec3 pushed(0.0);
      for (const Contact& k : w.collisions().contacts())
        if (k.figure_b != kGround && k.persisting) pushed += k.impulse;
      EXPECT_LT(glm::length(fa * settings.dt() - pushed), 1e-9 * (1.0 + glm::length(pushed)))
          << "tick " << w.frame_tick();
    }
    if (on)
      EXPECT_GT(ticks_with_forces, 0);
    else
      EXPECT_EQ(ticks_with_forces, 0);
  }
}

TEST(World, SkirtIsSimulatedAndMovesWithItsCharacter) {
  World w(1, "arena", WorldSettings{}, nullptr);
  w.submit(spawn(1, Vec3(3.0, 0.0, 2.0), 1.0, "skirt"));
  w.tick(nullptr);
  const Character& c = *w.characters()[0];
  ASSERT_NE(c.garment, nullptr);
  EXPECT_EQ(c.garment->name, "skirt");
  EXPECT_EQ(w.garment_count(), 1);
  auto centroid = [&] {
    Vec3 s(0.0);
    for (const Vec3& x : c.garment->cloth->state.x) s += x;
    return s / static_cast<double>(c.garment->cloth->state.x.size());
  };
  auto horizontal = [](Vec3 v) { return Vec3(v.x, 0.0, v.z); };
  for (int i = 0; i < 30; ++i) w.tick(nullptr);
  EXPECT_LT(glm::length(horizontal(centroid() - c.state.root_position)), 0.1);
  const long frames = c.garment->cloth->frames;
  EXPECT_EQ(frames, 31);
  // Pushed over, the character falls; the skirt goes with it and stays finite.
  w.submit(push_from_front(1, 1.0, 200.0));
  const Vec3 before = centroid();
  for (int i = 0; i < 30; ++i) w.tick(nullptr);
  for (const Vec3& x : c.garment->cloth->state.x) ASSERT_TRUE(is_finite(x));
  for (const Vec3& x : c.garment->cloth->surface.positions) ASSERT_TRUE(is_finite(x));
  for (const Vec3& n : c.garment->cloth->surface.normals) ASSERT_TRUE(is_finite(n));
  EXPECT_GT(glm::length(centroid() - before), 0.2);
  EXPECT_LT(glm::length(horizontal(centroid() - c.state.root_position)), 0.5);
}

TEST(World, UnknownGarmentIsNotFound) {
  SpawnResult r = build_character(factory(), 1, shared_humanoid(), Vec3(0.0), 0.0, "tutu");
  EXPECT_EQ(r.problem, SpawnProblem::NotFound);
  EXPECT_EQ(r.character, nullptr);
  EXPECT_NE(r.message.find("garment: no garment 'tutu'"), std::string::npos) << r.message;
  r = build_character(factory(), 1, shared_humanoid(), Vec3(0.0), 0.0, "../x");
  EXPECT_EQ(r.problem, SpawnProblem::InvalidArgument);
}

TEST(World, ForcesActForTheirDurationAndAreRecorded) {
  World w(1, "arena", WorldSettings{}, nullptr);
  w.submit(spawn(1, Vec3(0.0)));
  w.tick(nullptr);
  ForceCommand f;
  f.character = 1;
  f.force.segment = shared_humanoid()->find_segment("chest");
  f.force.force = Vec3(0.0, 0.0, 60.0);
  f.force.duration = 0.1;  // three ticks at 30 Hz
  const Tick start = *w.submit(f);
  w.tick(nullptr);
  const Character& c = *w.characters()[0];
  ASSERT_NE(find_event(c, EventKind::ForceStarted), nullptr);
  EXPECT_EQ(find_event(c, EventKind::ForceStarted)->value, 0.1);
  EXPECT_EQ(c.inputs.forces.size(), 1u);
  w.tick(nullptr);
  EXPECT_EQ(find_event(c, EventKind::ForceEnded), nullptr);
  w.tick(nullptr);
  const CharacterEvent* ended = find_event(c, EventKind::ForceEnded);
  ASSERT_NE(ended, nullptr);
  EXPECT_EQ(ended->tick, start + 2);
  EXPECT_TRUE(c.inputs.forces.empty());
  EXPECT_EQ(c.record.forces, 1u);
  EXPECT_NEAR(c.record.force_impulse_sum.z, 6.0, 1e-12);  // 60 N for 0.1 s
}

TEST(World, ImpulsesAndActionRequestsAreRecordedForTheSimulator) {
  World w(1, "arena", WorldSettings{}, nullptr);
  w.submit(spawn(1, Vec3(0.0)));
  w.submit(impulse(1, "head", Vec3(5.0, 0.0, 0.0)));
  w.submit(impulse(1, "pelvis", Vec3(0.0, 0.0, -2.0)));
  w.submit(ActionRequestCommand{1, ActionRequest{"punch", Transition::Connect, Timing::Immediate}});
  w.tick(nullptr);
  const Character& c = *w.characters()[0];
  EXPECT_EQ(c.record.impulses, 2u);
  EXPECT_EQ(c.record.impulse_sum, Vec3(5.0, 0.0, -2.0));
  EXPECT_EQ(c.record.action_requests, 1u);
  EXPECT_TRUE(c.inputs.impulses.empty());  // consumed by this tick's step
  EXPECT_NE(find_event(c, EventKind::ActionRequested), nullptr);
}

TEST(World, DespawnRemovesTheCharacterAndReportsIt) {
  World w(1, "arena", WorldSettings{}, nullptr);
  w.submit(spawn(1, Vec3(0.0)));
  w.submit(spawn(2, Vec3(1.0, 0.0, 0.0)));
  w.tick(nullptr);
  EXPECT_EQ(w.character_count(), 2);
  w.submit(DespawnCommand{1});
  w.submit(impulse(1, "head", Vec3(1.0, 0.0, 0.0)));  // for a character just despawned: dropped
  w.tick(nullptr);
  ASSERT_EQ(w.characters().size(), 1u);
  EXPECT_EQ(w.characters()[0]->id, 2u);
  EXPECT_EQ(w.find(1), nullptr);
  ASSERT_EQ(w.world_events().size(), 1u);
  EXPECT_EQ(w.world_events()[0].kind, EventKind::Despawned);
  EXPECT_EQ(w.world_events()[0].character, 1u);
  EXPECT_EQ(w.character_count(), 1);
}

namespace {
int g_released_hints = 0;
void count_released_hint() { ++g_released_hints; }
}  // namespace

// The hint the server's allocator policy trims on (memory_released.hpp): once for a tick whose
// commands freed characters, however many, and never for a tick that freed none.
TEST(World, ATickThatDespawnsHintsOnceThatMemoryWasReleased) {
  g_released_hints = 0;
  kinedyn::set_memory_released_handler(&count_released_hint);
  World w(1, "arena", WorldSettings{}, nullptr);
  for (CharacterId id : {1u, 2u, 3u}) w.submit(spawn(id, Vec3(2.0 * id, 0.0, 0.0)));
  w.tick(nullptr);
  w.tick(nullptr);
  EXPECT_EQ(g_released_hints, 0);
  w.submit(DespawnCommand{1});
  w.submit(DespawnCommand{3});
  w.tick(nullptr);
  EXPECT_EQ(g_released_hints, 1);
  EXPECT_EQ(w.character_count(), 1);
  w.submit(DespawnCommand{7});  // no such character: nothing freed
  w.tick(nullptr);
  w.tick(nullptr);
  EXPECT_EQ(g_released_hints, 1);
  w.submit(DespawnCommand{2});
  w.tick(nullptr);
  EXPECT_EQ(g_released_hints, 2);
  kinedyn::set_memory_released_handler(nullptr);
}

TEST(World, CharactersAreKeptInIdOrder) {
  World w(1, "arena", WorldSettings{}, nullptr);
  for (CharacterId id : {5u, 2u, 9u, 1u}) w.submit(spawn(id, Vec3(0.0)));
  w.submit(spawn(5, Vec3(0.0)));  // a duplicate id is not added twice
  w.tick(nullptr);
  ASSERT_EQ(w.characters().size(), 4u);
  EXPECT_EQ(w.characters()[0]->id, 1u);
  EXPECT_EQ(w.characters()[1]->id, 2u);
  EXPECT_EQ(w.characters()[2]->id, 5u);
  EXPECT_EQ(w.characters()[3]->id, 9u);
  EXPECT_EQ(w.find(9)->id, 9u);
}

TEST(World, QueueRefusesCommandsBeyondItsCapacity) {
  WorldSettings s;
  s.max_commands_per_tick = 3;
  World w(1, "arena", s, nullptr);
  EXPECT_TRUE(w.submit(DespawnCommand{1}));
  EXPECT_TRUE(w.submit(DespawnCommand{1}));
  EXPECT_TRUE(w.submit(DespawnCommand{1}));
  EXPECT_FALSE(w.submit(DespawnCommand{1}));
  w.tick(nullptr);
  EXPECT_TRUE(w.submit(DespawnCommand{1}));  // the next tick has room again
}

TEST(World, SpawnBeyondMaxCharactersIsNotApplied) {
  WorldSettings s;
  s.max_characters = 2;
  World w(1, "arena", s, nullptr);
  for (CharacterId id = 1; id <= 3; ++id) w.submit(spawn(id, Vec3(0.0)));
  w.tick(nullptr);
  EXPECT_EQ(w.characters().size(), 2u);
}

namespace {

// Everything a frame reports, as bytes, for bitwise comparison.
std::string frame_bytes(const World& w) {
  std::string out;
  auto put = [&](const void* p, size_t n) { out.append(static_cast<const char*>(p), n); };
  const Tick t = w.frame_tick();
  put(&t, sizeof t);
  for (const auto& c : w.characters()) {
    put(&c->id, sizeof c->id);
    put(c->pose.rotation.data(), c->pose.rotation.size() * sizeof(Quat));
    put(&c->state.root_position, sizeof(Vec3));
    put(&c->record.impulse_sum, sizeof(Vec3));
    put(&c->record.force_impulse_sum, sizeof(Vec3));
    for (const auto& e : c->events) {
      put(&e.kind, sizeof e.kind);
      put(&e.tick, sizeof e.tick);
      put(&e.vector, sizeof e.vector);
      put(&e.value, sizeof e.value);
    }
  }
  for (const auto& e : w.world_events()) put(&e.character, sizeof e.character);
  return out;
}

// A fixed command log: (tick, command) pairs, built fresh for each run.
std::vector<std::pair<Tick, Command>> command_log() {
  std::vector<std::pair<Tick, Command>> log;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (CharacterId id = 1; id <= 40; ++id)
    log.emplace_back(1, spawn(id, Vec3(4.0 * u(rng), 0.0, 4.0 * u(rng)), 3.0 * u(rng)));
  for (Tick t = 2; t <= 30; ++t) {
    const CharacterId id = 1 + rng() % 40;
    log.emplace_back(t, impulse(id, "head", Vec3(u(rng), u(rng), u(rng)) * 20.0));
    ForceCommand f;
    f.character = 1 + rng() % 40;
    f.force.segment = 1;
    f.force.force = Vec3(u(rng), 0.0, u(rng)) * 100.0;
    f.force.duration = 0.05 + 0.2 * (u(rng) + 1.0);
    log.emplace_back(t, f);
    if (t % 7 == 0) log.emplace_back(t, DespawnCommand{static_cast<CharacterId>(1 + rng() % 40)});
  }
  return log;
}

std::vector<std::string> run_log(ThreadPool* pool) {
  World w(1, "replay", WorldSettings{}, pool);
  auto log = command_log();
  std::vector<std::string> frames;
  size_t next = 0;
  for (Tick t = 1; t <= 40; ++t) {
    for (; next < log.size() && log[next].first == t; ++next) w.submit(std::move(log[next].second));
    w.tick(nullptr);
    frames.push_back(frame_bytes(w));
  }
  return frames;
}

}  // namespace

TEST(World, SameCommandLogGivesTheSameFramesBitForBit) {
  ThreadPool pool(4);
  const auto serial = run_log(nullptr);
  const auto parallel = run_log(&pool);
  const auto again = run_log(&pool);
  ASSERT_EQ(serial.size(), 40u);
  for (size_t i = 0; i < serial.size(); ++i) {
    EXPECT_EQ(serial[i], parallel[i]) << "frame " << i + 1;
    EXPECT_EQ(parallel[i], again[i]) << "frame " << i + 1;
  }
}

TEST(World, ListenerSeesEveryFrameAfterTheStep) {
  struct Recorder : FrameListener {
    std::vector<Tick> ticks;
    std::vector<size_t> characters;
    void on_frame(const World& w) override {
      ticks.push_back(w.frame_tick());
      characters.push_back(w.characters().size());
    }
  } rec;
  World w(1, "arena", WorldSettings{}, nullptr);
  w.tick(&rec);
  w.submit(spawn(1, Vec3(0.0)));
  w.tick(&rec);
  w.tick(&rec);
  EXPECT_EQ(rec.ticks, (std::vector<Tick>{1, 2, 3}));
  EXPECT_EQ(rec.characters, (std::vector<size_t>{0, 1, 1}));
  EXPECT_EQ(w.stats().summary().ticks, 3u);
}

// Characters at rest (character_rest.hpp): skipping the step of a character standing still
// gives bit for bit the frames that stepping it gives, and any input or contact wakes it.
namespace {

void expect_same_world(const World& a, const World& b, Tick tick) {
  ASSERT_EQ(a.characters().size(), b.characters().size());
  for (size_t i = 0; i < a.characters().size(); ++i) {
    const Character& x = *a.characters()[i];
    const Character& y = *b.characters()[i];
    ASSERT_EQ(x.id, y.id);
    const bool same = x.state.root_position == y.state.root_position &&
                      x.state.root_orientation == y.state.root_orientation &&
                      x.state.root_linear_velocity == y.state.root_linear_velocity &&
                      x.state.q == y.state.q && x.state.qd == y.state.qd;
    ASSERT_TRUE(same) << "character " << x.id << " differs at tick " << tick;
    for (size_t s = 0; s < x.pose.rotation.size(); ++s)
      ASSERT_EQ(x.pose.rotation[s], y.pose.rotation[s]) << "tick " << tick;
    ASSERT_EQ(x.events.size(), y.events.size()) << "tick " << tick;
    if (x.garment) {
      ASSERT_EQ(x.garment->cloth->state.x, y.garment->cloth->state.x) << tick;
    }
  }
}

}  // namespace

TEST(World, RestingCharactersGiveTheFramesSteppingGives) {
  WorldSettings resting;
  WorldSettings stepping;
  stepping.rest_idle_characters = false;
  World a(1, "resting", resting, nullptr);
  World b(2, "stepping", stepping, nullptr);
  auto both = [&](auto make) {
    a.submit(make());
    b.submit(make());
  };
  both([] { return spawn(1, Vec3(0.0, 0.0, 0.0)); });
  both([] { return spawn(2, Vec3(3.0, 0.0, 0.0), 0.5, "skirt"); });
  both([] { return spawn(3, Vec3(-3.0, 0.0, 0.0), -0.5); });
  int most_resting = 0;
  for (Tick t = 1; t <= 200; ++t) {
    if (t == 70) both([] { return impulse(1, "chest", Vec3(15.0, 0.0, 0.0)); });
    if (t == 110) both([] { return LoadCommand{3, Hand::Right, 6.0}; });
    a.tick(nullptr);
    b.tick(nullptr);
    expect_same_world(a, b, t);
    if (t == 69) {
      EXPECT_EQ(a.resting_count(), 3) << "idle figures rest after a second";
    }
    if (t == 70) {
      EXPECT_FALSE(a.find(1)->rest.resting) << "the push wakes it";
    }
    if (t == 110) {
      EXPECT_FALSE(a.find(3)->rest.resting) << "the load wakes it";
    }
    most_resting = std::max(most_resting, a.resting_count());
  }
  EXPECT_EQ(b.resting_count(), 0);
  EXPECT_EQ(most_resting, 3);
  // The pushed figure moved (the push was real), then came back to rest.
  EXPECT_GT(a.find(1)->rest.skipped_steps, 0u);
  EXPECT_GT(a.find(2)->rest.skipped_steps, 100u);
}

TEST(World, AFigureWalkingIntoARestingOneWakesIt) {
  World w(1, "arena", WorldSettings{}, nullptr);
  w.submit(spawn(1, Vec3(0.0, 0.0, 0.0)));
  w.submit(spawn(2, Vec3(0.9, 0.0, 0.0)));
  for (int t = 0; t < 40; ++t) w.tick(nullptr);
  ASSERT_TRUE(w.find(2)->rest.resting);
  const Vec3 before = w.find(2)->state.root_position;
  // A hard shove sends figure 1 into figure 2, who never got a command.
  w.submit(impulse(1, "chest", Vec3(300.0, 0.0, 0.0)));
  bool woke = false;
  for (int t = 0; t < 60 && !woke; ++t) {
    w.tick(nullptr);
    woke = !w.find(2)->rest.resting;
  }
  EXPECT_TRUE(woke);
  for (int t = 0; t < 10; ++t) w.tick(nullptr);
  EXPECT_GT(glm::length(w.find(2)->state.root_position - before), 1e-3);
}
