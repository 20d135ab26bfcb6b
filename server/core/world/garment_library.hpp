#pragma once
// The garments a character can wear (dissertation chapter 4), by name and body model, each
// built once and shared (immutable): "skirt" is the procedural skirt of 4.5 (skirt.hpp),
// any other name DATA/garments/NAME.obj (obj_import.hpp).  Thread-safe; built on the requesting
// thread, never on the tick.
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "core/cloth/cloth_model.hpp"
#include "core/model/model.hpp"

namespace kinedyn::world {

class GarmentLibrary {
 public:
  explicit GarmentLibrary(std::string data_dir);

  /// The garment `name` for `model`; nullptr when there is none of that name.  A file that does
  /// not parse throws kinedyn::Error naming it and the reason.
  std::shared_ptr<const ClothModel> get(const Model& model, const std::string& name);

  /// Garment names available ("skirt" and the OBJ files), sorted.
  std::vector<std::string> names() const;

 private:
  std::string dir_;
  std::mutex mutex_;
  std::map<std::pair<const Model*, std::string>, std::shared_ptr<const ClothModel>> built_;
};

}  // namespace kinedyn::world
