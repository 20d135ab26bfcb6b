#pragma once
// The fixed settings of a world, chosen when it is created.
#include <string>

#include "core/sim/character_simulation.hpp"
#include "core/sim/collision_settings.hpp"

namespace kinedyn::world {

struct WorldSettings {
  double tick_hz = 30.0;              // the fixed tick rate; dt = 1 / tick_hz (DESIGN.md)
  int max_characters = 1000;          // characters alive or queued to spawn
  double half_extent = 64.0;          // m: characters spawn within |x|, |z| <= half_extent
  int max_commands_per_tick = 16384;  // queued commands one tick applies (more: refused)
  // Skip the step of characters standing still (character_rest.hpp).  Off, every character is
  // stepped every tick (the worst case, for benchmarks and the tests that prove the skip exact).
  bool rest_idle_characters = true;
  // The controller and simulator of every character (its dt is the world's, set by the world).
  SimulationSettings simulation;
  CollisionSettings collision;  // the collision stage between characters and with the ground

  double dt() const { return 1.0 / tick_hz; }
};

/// Empty when the settings are usable, else "FIELD: reason".
std::string check_world_settings(const WorldSettings& s);

}  // namespace kinedyn::world
