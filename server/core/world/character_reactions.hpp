#pragma once
// A character's reaction generator in the world (dissertation 3.5, Figure 3.1): its state and
// scratch, and the call the character step makes after simulate_step.  The reactions act
// through the character's synthesizer (character_synth.hpp) and report reaction_started / fell
// / recovered events (reaction_events.hpp).
#include <vector>

#include "core/reaction/reaction_step.hpp"
#include "core/world/character_synth.hpp"
#include "core/world/reaction_events.hpp"

namespace kinedyn::world {

struct CharacterReactions {
  explicit CharacterReactions(const Model& model) : state(model), ws(model) {}
  ReactionSettings settings;  // the dissertation's thresholds (reaction_settings.hpp)
  ReactionState state;
  ReactionProgress progress;
  ReactionWorkspace ws;
  ReactionOutput last;  // the last step's decision and events
};

/// After simulate_step(dt): checks the reactions' conditions and starts what they decide
/// through `synth`, then appends the reaction events to `events`, followed by the synthesizer's
/// events of the actions it started (action_started; action_ended of the one it interrupted).
/// `prepared` (the falls and stand-ups of the character's action library, prepared_reactions()) may
/// be null: falls are then reported as refused.  No allocation except when a protective step's
/// action is made.
void step_character_reactions(const Model& model, const PreparedReactions* prepared, double dt,
                              CharacterSimulation& sim, SimulationWorkspace& sim_ws,
                              CharacterSynth& synth, CharacterReactions& reactions, CharacterId id,
                              Tick tick, std::vector<CharacterEvent>& events);

}  // namespace kinedyn::world
