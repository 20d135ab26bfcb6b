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

TEST(WorldFallenRest, APushedOverFigureComesToRestAndStandsUp) {
  // Pushed sideways on the chest (120 N·s): it falls, and once its fall's action has ended (FELL)
  // its pelvis lies under the reaction generator's rest thresholds within a tenth of a second
  // and mostly stays there; lying adds no energy; when every joint is under rest_joint_rate too,
  // the reaction generator starts the stand-up at once, well before rest_timeout (1 s).  Until
  // session 8 it rolled on the floor at 0.3-1.6 m/s and 0.4-5 rad/s until the timeout.
  const Trace tr = push_over(120.0, 3.0);
  ASSERT_GT(tr.fell, 0u) << "no FELL";
  ASSERT_GT(tr.stand_up, 0u) << "no stand-up";
  ASSERT_GT(tr.pelvis_rest, 0u) << "the pelvis never came to rest";
  EXPECT_LE(tr.pelvis_rest - tr.fell, 5u);
  EXPECT_GE(tr.still_ticks, tr.down_ticks / 3) << tr.still_ticks << " of " << tr.down_ticks;
  EXPECT_LT(tr.speed, 0.2);
  EXPECT_LT(tr.rate, 0.6);
  EXPECT_LT(tr.max_energy_rise, 5.0);
  // Every joint under rest_joint_rate too: the reaction generator starts the stand-up at
  // once, well before rest_timeout (1 s, 30 ticks).
  ASSERT_GT(tr.rest, 0u) << "never at rest";
  EXPECT_EQ(tr.stand_up, tr.rest);
  EXPECT_LT(tr.stand_up - tr.fell, 30u);  // rest_timeout: 30 ticks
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
