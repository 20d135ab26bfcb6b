#pragma once
// Characters at rest (what physics engines call sleeping bodies): a character standing still
// in a held posture is a fixed point of its step.  Tracking a target it already matches, at
// zero velocity, gives zero accelerations, so the simulator returns the state it was given,
// bit for bit (the dynamic control check finds no stress or balance violation to correct).
// Stepping it again changes nothing but costs a whole step, and a crowd in a game world stands
// idle most of the time.
//
// So a character whose step has changed nothing (its state and both motion clocks bit for bit,
// no event) for kTicksToRest ticks in a row rests: its step is skipped, which by the argument
// above gives exactly the frames stepping would.  Anything that could change it wakes it at
// once: an input (impulse, force, load change, action request), or the collision stage moving
// it.  A second of stillness also covers the controller's timers (Trecovery is 0.5 s, 3.5.3).
// Resting is deterministic: it depends on the state only, never on timing.
#include <cstdint>

#include "core/model/state.hpp"

namespace kinedyn::world {

struct Character;

/// Ticks without any change after which a character rests (1 s at 30 Hz).
inline constexpr int kTicksToRest = 30;

struct CharacterRest {
  bool resting = false;
  int unchanged_ticks = 0;          // consecutive steps that changed nothing
  std::uint64_t skipped_steps = 0;  // steps skipped while resting, since spawn
  // The state before the step being judged (sized at spawn: copying it allocates nothing).
  BodyState before;
  double motion_time_before = 0.0;
  double sim_motion_time_before = 0.0;
};

/// At the start of the character's step: true when it rests and nothing asks it to move (the
/// step is then skipped); otherwise wakes it and remembers the state the step starts from.
bool rests_through_step(Character& c);

/// At the end of the step: counts it as unchanged or not, and puts the character to rest after
/// kTicksToRest unchanged steps.
void judge_step_for_rest(Character& c);

/// Something outside the step (the collision stage) changed the character.
void wake(Character& c);

}  // namespace kinedyn::world
