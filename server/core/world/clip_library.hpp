#pragma once
// The clips characters track, by action name and body model, each loaded once and shared
// (immutable): DATA/actions/NAME.json baked for the model (keyframed_action.hpp), else
// DATA/clips/NAME.clip.json checked to fit the model.  The clip a character tracks when nothing
// else was asked is `still` (data/actions/still.json).  Thread-safe; loading happens on the
// requesting thread (spawns, action requests), never on the tick.
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "core/model/model.hpp"
#include "core/motion/clip.hpp"

namespace kinedyn::world {

inline constexpr const char* kDefaultAction = "still";

class ClipLibrary {
 public:
  explicit ClipLibrary(std::string data_dir);

  /// The action `name` for `model`; nullptr when no file has that name.  A file that does not
  /// parse or does not fit the model throws kinedyn::Error naming the file and the reason.
  std::shared_ptr<const Clip> get(const Model& model, const std::string& name);

  const std::string& data_dir() const { return data_dir_; }

 private:
  std::string data_dir_;
  std::mutex mutex_;
  std::map<std::pair<const Model*, std::string>, std::shared_ptr<const Clip>> loaded_;
};

}  // namespace kinedyn::world
