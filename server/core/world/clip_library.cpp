#include "core/world/clip_library.hpp"

#include <filesystem>

#include "core/action/keyframed_action.hpp"
#include "core/common/error.hpp"
#include "core/motion/clip_io.hpp"

namespace kinedyn::world {

namespace fs = std::filesystem;

ClipLibrary::ClipLibrary(std::string data_dir) : data_dir_(std::move(data_dir)) {}

std::shared_ptr<const Clip> ClipLibrary::get(const Model& model, const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto key = std::make_pair(&model, name);
  if (auto it = loaded_.find(key); it != loaded_.end()) return it->second;
  if (name.empty() || name.find('/') != std::string::npos || name[0] == '.') return nullptr;
  std::error_code ec;
  const fs::path action = fs::path(data_dir_) / "actions" / (name + ".json");
  const fs::path clip = fs::path(data_dir_) / "clips" / (name + ".clip.json");
  std::shared_ptr<const Clip> out;
  if (fs::is_regular_file(action, ec)) {
    out = std::make_shared<const Clip>(load_keyframed_action(action.string(), model));
  } else if (fs::is_regular_file(clip, ec)) {
    auto c = std::make_shared<Clip>(load_clip_file(clip.string()));
    std::vector<std::string> dofs;
    for (const auto& d : model.dofs) dofs.push_back(d.name);
    check_clip_fits(*c, dofs, model.name);
    out = std::move(c);
  } else {
    return nullptr;
  }
  loaded_.emplace(key, out);
  return out;
}

}  // namespace kinedyn::world
