#include "core/common/data_dir.hpp"

#include <cstdlib>

namespace kinedyn {

std::string data_dir() {
  if (const char* d = std::getenv("KINEDYN_DATA"); d && *d) return d;
  return configured_data_dir();
}

std::string source_dir() { return configured_source_dir(); }

}  // namespace kinedyn
