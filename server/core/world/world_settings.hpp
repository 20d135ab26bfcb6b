#pragma once
// The fixed settings of a world, chosen when it is created.
#include <string>

#include "core/sim/character_simulation.hpp"
#include "core/sim/collision_settings.hpp"

namespace kinedyn::world {

/// The world's controller: SimulationSettings' defaults, except that a target at the end of the
/// tracked motion is approached at a horizon of at least kEndHorizon (tracking_control.hpp,
/// end_horizon): an action's final posture is then held as a spring-damper 6/T² = 24 s⁻²,
/// 4/T = 8 s⁻¹ (shorter horizons track stiffer and tip over from smaller pushes, a 2 s one
/// lets the figure drift under small pushes), while the clock runs to the action's end (a clock
/// stopped earlier leaves coordinates still moving there with their next target one step
/// ahead, gains 6/dt², which Euler integration cannot hold: a punch tipped its own figure).
/// The root's target point is never farther ahead than the same horizon (max_root_horizon): a
/// pelvis off its desired motion mid-action is brought back as a held posture is, not over the
/// seconds to its next extremum (measured, docs/reactions.md session 9: the transition's 10 N·s
/// push pitched the pelvis to 70° and the figure fell; with it both modes reach the kick).
inline constexpr double kEndHorizon = 0.5;
inline SimulationSettings world_simulation_settings() {
  SimulationSettings s;
  s.tracking.end_horizon = kEndHorizon;
  s.tracking.max_root_horizon = kEndHorizon;
  return s;
}

struct WorldSettings {
  double tick_hz = 30.0;              // the fixed tick rate; dt = 1 / tick_hz (DESIGN.md)
  int max_characters = 1000;          // characters alive or queued to spawn
  double half_extent = 64.0;          // m: characters spawn within |x|, |z| <= half_extent
  int max_commands_per_tick = 16384;  // queued commands one tick applies (more: refused)
  // Skip the step of characters standing still (character_rest.hpp).  Off, every character is
  // stepped every tick (the worst case, for benchmarks and the tests that prove the skip exact).
  bool rest_idle_characters = true;
  // The controller and simulator of every character (its dt is the world's, set by the world).
  SimulationSettings simulation = world_simulation_settings();
  CollisionSettings collision;  // the collision stage between characters and with the ground
  // The persisting contacts' reaction forces enter standing figures' BodyLoads (2.3.3,
  // World::add_reaction_forces); off: contacts act by their impulses alone.
  bool collision_reaction_forces = true;

  double dt() const { return 1.0 / tick_hz; }
};

/// Empty when the settings are usable, else "FIELD: reason".
std::string check_world_settings(const WorldSettings& s);

}  // namespace kinedyn::world
