#pragma once
// One character ticked as the world ticks it (synthesizer, simulator, reaction generator:
// core/world/character_reactions.hpp), with the world's shipped action library and a push on
// the pelvis from the front, for the tests of what a character does over a few ticks.
#include <algorithm>
#include <memory>
#include <vector>

#include "core/world/action_libraries.hpp"
#include "core/world/character_reactions.hpp"
#include "core/world/world_settings.hpp"
#include "test_helpers.hpp"

namespace kinedyn::world {

struct WorldCharacterFixture {
  std::shared_ptr<const Model> model = std::make_shared<const Model>(test::humanoid());
  ActionLibraries libraries{test::source_path("data")};
  std::shared_ptr<synth::SharedActionLibrary> lib = libraries.for_model(model);
  PreparedReactions prepared = prepared_reactions(*lib->current());
  CharacterSynth cs{*model, lib->current()->find("still"), lib->current()->longest_action()};
  CharacterSimulation sim{*model};
  SimulationWorkspace ws{*model};
  CharacterReactions reactions{*model};
  SimulationSettings settings = world_simulation_settings();  // the world's (until session 9: the
                                                              // defaults, a stiffer end horizon)
  Kinematics kin{*model};
  std::vector<CharacterEvent> events;
  Tick tick = 0;

  WorldCharacterFixture() { events.reserve(1024); }  // the world's vectors keep their capacity

  /// One tick as the world runs it: this tick's requests, synthesizer, simulator, reactions.
  void step(const SynthRequestInput* requests = nullptr, int count = 0) {
    ++tick;
    step_character_synth(*model, cs, requests, count, sim.motion_time, 1, tick, events);
    simulate_step(*model, synth::target_motion(cs.state), settings, sim, ws);
    // The target's clock stops where it holds its final posture, as character_step.cpp does.
    sim.motion_time = std::min(sim.motion_time, synth::motion_clock_limit(cs.state, cs.options));
    step_character_reactions(*model, &prepared, settings.dt, sim, ws, cs, reactions, 1, tick,
                             events);
  }
  /// An impulse of `ns` N·s on the pelvis from the front, applied between ticks (as the world
  /// applies a command).
  void push_pelvis(double ns) {
    forward_kinematics(*model, sim.body, kin);
    update_anchors(*model, synth::target_motion(cs.state), sim.motion_time, kin, sim.tracking);
    const int pelvis = model->find_segment("pelvis");
    apply_external_impulse(*model, sim, pelvis, world_point(kin, pelvis, Vec3(0.0, 0.0, 0.12)),
                           Vec3(0.0, 0.0, -ns), ws);
  }
};

}  // namespace kinedyn::world
