// libFuzzer entry for run_obj_garment (parser_targets.hpp).
#include "parser_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kinedyn::fuzz::run_obj_garment(kinedyn::fuzz::text_of(data, size));
  return 0;
}
