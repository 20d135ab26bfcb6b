// A figure pushed over comes to rest on the floor and stands up (3.5.2; docs/reactions.md
// "Session 8: fallen figures come to rest"): the world's real tick (synthesizer, tracking and
// dynamic control, the simulator, the reaction generator, then the collision stage with the
// floor), the reaction generator's own rest thresholds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/dynamics/mass_matrix.hpp"
#include "core/sim/point_jacobian.hpp"
#include "core/world/action_libraries.hpp"
#include "core/world/character_factory.hpp"
#include "core/world/world.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;
using namespace kinedyn::world;

namespace {

std::shared_ptr<const Model> shared_humanoid() {
  static const auto m = std::make_shared<const Model>(test::humanoid());
  return m;
}

// A character with the server's synthesizer and reaction generator, standing in `still`.
SpawnCommand spawn_with_synth(CharacterId id) {
  static CharacterFactory factory(test::source_path("data"));
  static ActionLibraries libraries(test::source_path("data"));
  SpawnResult r = build_character(factory, id, shared_humanoid(), Vec3(0.0), 0.0, "");
  EXPECT_EQ(r.problem, SpawnProblem::None) << r.message;
  const auto lib = libraries.for_model(shared_humanoid())->current();
  r.character->synth = std::make_unique<CharacterSynth>(*shared_humanoid(), lib->find("still"),
                                                        lib->longest_action());
  return SpawnCommand{std::move(r.character)};
}

// Kinetic plus potential energy of a character (world state), J.
double energy(const Character& c, DynamicsWorkspace& dyn, Eigen::VectorXd& v) {
  const Eigen::MatrixXd& H = mass_matrix(*c.model, c.state, &c.sim.loads, Base::Floating, dyn);
  generalized_velocity(c.state, v);
  return 0.5 * v.dot(H * v) + c.model->mass * 9.81 * dyn.kin.body_com.y;
}

struct Trace {
  Tick fell = 0, stand_up = 0;          // ticks of the FELL event and of the stand-up's start
  Tick pelvis_rest = 0;                 // first tick after FELL starting with the pelvis still
  Tick rest = 0;                        // ... and every joint under rest_joint_rate
  int down_ticks = 0, still_ticks = 0;  // ticks from FELL to the stand-up; with the pelvis still
  double speed = 0.0, rate = 0.0;       // mean pelvis speed (m/s) and rate (rad/s) while down
  double max_energy_rise = 0.0;  // J, the largest rise of the energy over one tick while down
};

// The reaction generator's rest thresholds (ReactionSettings: rest_speed, rest_rate,
// rest_joint_rate), on the velocities a step starts from (CharacterSimulation::start_*).
constexpr double kRestSpeed = 0.2, kRestRate = 0.6, kRestJointRate = 2.0;

Trace push_over(double ns, double heading) {
  World w(1, "arena", WorldSettings{}, nullptr);
  w.submit(spawn_with_synth(1));
  w.tick(nullptr);
  const Character& c = *w.characters()[0];
  ImpulseCommand p;
  p.character = 1;
  p.impulse.segment = shared_humanoid()->find_segment("chest");
  p.impulse.impulse = Vec3(std::cos(heading), 0.0, std::sin(heading)) * ns;
  w.submit(p);
  DynamicsWorkspace dyn(*c.model);
  Eigen::VectorXd v(kRootDofs + c.model->dof_count());
  Trace tr;
  double previous = 0.0;
  for (int i = 0; i < 150 && tr.stand_up == 0; ++i) {
    w.tick(nullptr);
    const Tick now = w.frame_tick();
    const double now_energy = energy(c, dyn, v);
    if (tr.fell > 0 && now > tr.fell && tr.stand_up == 0) {
      const double speed = glm::length(c.sim.start_linear_velocity);
      const double rate = glm::length(c.sim.start_angular_velocity);
      const bool still = speed < kRestSpeed && rate < kRestRate;
      ++tr.down_ticks;
      tr.still_ticks += still;
      tr.speed += speed, tr.rate += rate;
      if (still && tr.pelvis_rest == 0) tr.pelvis_rest = now;
      if (still && c.sim.start_max_joint_rate < kRestJointRate && tr.rest == 0) tr.rest = now;
      tr.max_energy_rise = std::max(tr.max_energy_rise, now_energy - previous);
    }
    for (const CharacterEvent& e : c.events) {
      if (e.kind == EventKind::Fell && tr.fell == 0) tr.fell = e.tick;
      if (e.kind == EventKind::ActionStarted && e.action &&
          e.action->name.rfind("stand_up_from_", 0) == 0)
        tr.stand_up = e.tick;
    }
    previous = now_energy;
  }
  if (tr.down_ticks > 0) tr.speed /= tr.down_ticks, tr.rate /= tr.down_ticks;
  return tr;
}

}  // namespace

TEST(WorldFallenRest, PushedOverFiguresComeToRestAndStandUp) {
  // Pushed on the chest from 15 directions and sizes (100-140 N·s, headings 2.8-3.2 rad): every
  // figure falls, and once its fall's action has ended (FELL) its pelvis lies under the reaction
  // generator's rest thresholds within 0.4 s, and it stands up by rest_timeout (1 s) at the
  // latest.  Until session 8 they rolled on the floor at 0.3-1.6 m/s and 0.4-5 rad/s until the
  // timeout.  One push settling was a lucky pick: which landings come fully to rest (every joint
  // under rest_joint_rate, the stand-up started by the rest test) changes with any change to the
  // standing control.  Measured at session 9 (the root's bounded target point): 14 of 15 pelvises
  // at rest within 0.4 s, 6 of 15 stand-ups started by the rest test, 14 of 15 falls gaining
  // under 10 J in any tick while down; 140 N·s at 2.8 rad rolls (2.2 m/s, +72 J in one tick) —
  // docs/reactions.md, session 9.
  int pelvis_at_rest = 0, by_rest_test = 0, calm = 0, runs = 0;
  for (double ns : {100.0, 120.0, 140.0})
    for (double heading : {2.8, 2.9, 3.0, 3.1, 3.2}) {
      const Trace tr = push_over(ns, heading);
      ++runs;
      ASSERT_GT(tr.fell, 0u) << ns << " N·s at " << heading << ": no FELL";
      ASSERT_GT(tr.stand_up, 0u) << ns << " N·s at " << heading << ": no stand-up";
      EXPECT_LE(tr.stand_up - tr.fell, 31u) << ns << " N·s at " << heading;  // rest_timeout
      pelvis_at_rest += tr.pelvis_rest > 0 && tr.pelvis_rest - tr.fell <= 12;
      by_rest_test += tr.rest > 0 && tr.stand_up == tr.rest;
      calm += tr.max_energy_rise < 10.0;
    }
  EXPECT_GE(pelvis_at_rest, runs - 2);
  EXPECT_GE(by_rest_test, runs / 3);
  EXPECT_GE(calm, runs - 2);
}

TEST(WorldFallenRest, TheBenchmarksPushedFigureLiesAlmostStill) {
  // BM_WorldTickFallen's push (60 N·s sideways on the chest): mean pelvis speed and rate while down
  // (session 8 before: 1.7 m/s and 10 rad/s in this run), and no energy gained.
  const Trace tr = push_over(60.0, 0.0);
  ASSERT_GT(tr.fell, 0u) << "no FELL";
  ASSERT_GT(tr.stand_up, 0u) << "no stand-up";
  EXPECT_LT(tr.speed, 0.3);
  EXPECT_LT(tr.rate, 1.2);
  EXPECT_LT(tr.max_energy_rise, 5.0);
  EXPECT_LE(tr.stand_up - tr.fell, 32u);
}
