#include "core/world/garment_library.hpp"

#include <algorithm>
#include <filesystem>

#include "core/cloth/body_frame.hpp"
#include "core/cloth/obj_import.hpp"
#include "core/cloth/skirt.hpp"

namespace kinedyn::world {

namespace fs = std::filesystem;

GarmentLibrary::GarmentLibrary(std::string data_dir)
    : dir_((fs::path(data_dir) / "garments").string()) {}

std::shared_ptr<const ClothModel> GarmentLibrary::get(const Model& model, const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto key = std::make_pair(&model, name);
  if (auto it = built_.find(key); it != built_.end()) return it->second;
  std::shared_ptr<const ClothModel> out;
  if (name == "skirt") {
    out = std::make_shared<const ClothModel>(make_skirt(model, standing_body_frame(model)));
  } else {
    const fs::path path = fs::path(dir_) / (name + ".obj");
    std::error_code ec;
    if (name.empty() || name.find('/') != std::string::npos || name[0] == '.' ||
        !fs::is_regular_file(path, ec))
      return nullptr;
    out = std::make_shared<const ClothModel>(load_obj_garment(path.string(), model));
  }
  built_.emplace(key, out);
  return out;
}

std::vector<std::string> GarmentLibrary::names() const {
  std::vector<std::string> out{"skirt"};
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec))
    if (e.is_regular_file(ec) && e.path().extension() == ".obj")
      out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace kinedyn::world
