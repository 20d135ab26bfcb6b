#pragma once
// The prepared actions of the reactions (dissertation 3.5.2: the two falls and the stand-up
// from each) for every body model a factory spawns, each set made once and shared (immutable):
// DATA/actions/fall_backward.json, fall_forward.json, stand_up_from_back.json and
// stand_up_from_front.json through the clip library.  Thread-safe; loading happens on the
// spawning thread, never on the tick.
#include <map>
#include <memory>
#include <mutex>

#include "core/reaction/prepared_reactions.hpp"
#include "core/world/clip_library.hpp"

namespace kinedyn::world {

class PreparedReactionLibrary {
 public:
  /// The four actions for `model`; nullptr when one of the files is missing (the character's
  /// falls are then refused).  A file that does not parse or fit throws kinedyn::Error.
  std::shared_ptr<const PreparedReactions> get(ClipLibrary& clips, const Model& model);

 private:
  std::mutex mutex_;
  std::map<const Model*, std::shared_ptr<const PreparedReactions>> loaded_;
};

}  // namespace kinedyn::world
