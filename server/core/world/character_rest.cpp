#include "core/world/character_rest.hpp"

#include "core/world/character.hpp"

namespace kinedyn::world {

namespace {

bool same_state(const BodyState& a, const BodyState& b) {
  return a.root_position == b.root_position && a.root_orientation == b.root_orientation &&
         a.root_linear_velocity == b.root_linear_velocity &&
         a.root_angular_velocity == b.root_angular_velocity && a.q == b.q && a.qd == b.qd;
}

bool has_inputs(const Character& c) {
  return !c.inputs.impulses.empty() || !c.inputs.forces.empty() ||
         !c.inputs.action_requests.empty() || c.inputs.hand_load != c.applied_hand_load;
}

}  // namespace

bool rests_through_step(Character& c) {
  if (c.rest.resting && !has_inputs(c)) {
    ++c.rest.skipped_steps;
    return true;
  }
  c.rest.resting = false;
  c.rest.before = c.sim.body;
  c.rest.motion_time_before = c.motion_time;
  c.rest.sim_motion_time_before = c.sim.motion_time;
  return false;
}

void judge_step_for_rest(Character& c) {
  const bool unchanged = c.events.empty() && c.motion_time == c.rest.motion_time_before &&
                         c.sim.motion_time == c.rest.sim_motion_time_before &&
                         same_state(c.sim.body, c.rest.before);
  c.rest.unchanged_ticks = unchanged ? c.rest.unchanged_ticks + 1 : 0;
  if (c.rest.unchanged_ticks >= kTicksToRest) c.rest.resting = true;
}

void wake(Character& c) {
  c.rest.resting = false;
  c.rest.unchanged_ticks = 0;
}

}  // namespace kinedyn::world
