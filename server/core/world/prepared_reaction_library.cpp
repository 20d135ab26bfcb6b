#include "core/world/prepared_reaction_library.hpp"

namespace kinedyn::world {

std::shared_ptr<const PreparedReactions> PreparedReactionLibrary::get(ClipLibrary& clips,
                                                                      const Model& model) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = loaded_.find(&model); it != loaded_.end()) return it->second;
  auto action = [&](const char* name) -> std::shared_ptr<const synth::Action> {
    std::shared_ptr<const Clip> clip = clips.get(model, name);
    if (!clip) return nullptr;
    return synth::make_action(*clip, "actions", clips.data_dir() + "/actions/" + name + ".json",
                              model);
  };
  auto p = std::make_shared<PreparedReactions>();
  p->fall_backward = action("fall_backward");
  p->fall_forward = action("fall_forward");
  p->stand_up_from_back = action("stand_up_from_back");
  p->stand_up_from_front = action("stand_up_from_front");
  std::shared_ptr<const PreparedReactions> out;
  if (p->fall_backward && p->fall_forward && p->stand_up_from_back && p->stand_up_from_front)
    out = std::move(p);
  loaded_.emplace(&model, out);
  return out;
}

}  // namespace kinedyn::world
