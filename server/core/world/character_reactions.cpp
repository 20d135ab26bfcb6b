#include "core/world/character_reactions.hpp"

namespace kinedyn::world {

void step_character_reactions(const Model& model, const PreparedReactions* prepared, double dt,
                              CharacterSimulation& sim, SimulationWorkspace& sim_ws,
                              CharacterSynth& synth, CharacterReactions& r, CharacterId id,
                              Tick tick, std::vector<CharacterEvent>& events) {
  const ReactionCharacter c{&sim, &sim_ws, &synth.state, &synth.ws, &r.state, &r.progress, &r.ws};
  reaction_step(model, r.settings, prepared, synth.options, dt, c, r.last);
  append_reaction_events(r.last, id, tick, events);
  // The reactive action (step, fall, recovery, stand-up) started through the synthesizer:
  // action_started (and the interrupted action's action_ended) like any requested action's.
  append_synth_events(synth, id, tick, events);
}

}  // namespace kinedyn::world
