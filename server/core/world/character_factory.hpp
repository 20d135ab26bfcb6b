#pragma once
// Builds the character of a spawn request (the server's Spawn and the Python World's spawn
// share this path): the model's still clip (clip_library.hpp) and an optional garment
// (garment_library.hpp), on the requesting thread, so the tick that applies the spawn
// allocates nothing for it.
#include <memory>
#include <string>

#include "core/world/character.hpp"
#include "core/world/clip_library.hpp"
#include "core/world/garment_library.hpp"
#include "core/world/prepared_reaction_library.hpp"

namespace kinedyn::world {

struct CharacterFactory {
  explicit CharacterFactory(const std::string& data_dir) : clips(data_dir), garments(data_dir) {}
  ClipLibrary clips;
  GarmentLibrary garments;
  PreparedReactionLibrary reactions;  // the falls and stand-ups of the reaction generator (3.5)
};

enum class SpawnProblem { None, InvalidArgument, NotFound, Internal };

struct SpawnResult {
  std::unique_ptr<Character> character;
  SpawnProblem problem = SpawnProblem::None;
  std::string message;  // "FIELD: reason" when there is a problem
};

/// The character standing at `position` facing `heading`, tracking the default action
/// (kDefaultAction), wearing `garment` unless empty, with its reaction generator (3.5) and the
/// model's prepared falls (its synthesizer is the caller's: character_synth.hpp).  Position and
/// heading must have been checked (command_checks.hpp); the garment name is checked here.
SpawnResult build_character(CharacterFactory& factory, CharacterId id,
                            std::shared_ptr<const Model> model, const Vec3& position,
                            double heading, const std::string& garment);

}  // namespace kinedyn::world
