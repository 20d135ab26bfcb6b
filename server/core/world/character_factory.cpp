#include "core/world/character_factory.hpp"

#include "core/common/error.hpp"
#include "core/world/command_checks.hpp"

namespace kinedyn::world {

SpawnResult build_character(CharacterFactory& factory, CharacterId id,
                            std::shared_ptr<const Model> model, const Vec3& position,
                            double heading, const std::string& garment) {
  SpawnResult r;
  auto fail = [&](SpawnProblem p, std::string m) {
    r.problem = p;
    r.message = std::move(m);
    return std::move(r);
  };
  if (!model) return fail(SpawnProblem::InvalidArgument, "model: none given");
  std::shared_ptr<const ClothModel> cloth;
  try {
    if (!garment.empty()) {
      if (std::string e = check_name("garment", garment); !e.empty())
        return fail(SpawnProblem::InvalidArgument, e);
      cloth = factory.garments.get(*model, garment);
      if (!cloth) {
        std::string available;
        for (const auto& n : factory.garments.names())
          available += (available.empty() ? "" : ", ") + n;
        return fail(SpawnProblem::NotFound,
                    "garment: no garment '" + garment + "' (available: " + available + ")");
      }
    }
    auto clip = factory.clips.get(*model, kDefaultAction);
    if (!clip)
      return fail(SpawnProblem::Internal, std::string("action: the default action '") +
                                              kDefaultAction + "' is missing from " +
                                              factory.clips.data_dir() + "/actions");
    // `still` holds one posture: tracked from its held end at once (character.hpp).
    r.character = make_standing_character(id, model, std::move(clip), position, heading,
                                          std::move(cloth), garment, true);
    r.character->reactions = std::make_unique<CharacterReactions>(*model);
    r.character->prepared = factory.reactions.get(factory.clips, *model);
  } catch (const Error& e) {
    return fail(SpawnProblem::Internal, e.what());
  }
  return r;
}

}  // namespace kinedyn::world
