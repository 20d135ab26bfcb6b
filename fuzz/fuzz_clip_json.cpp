// libFuzzer entry for run_clip_json (parser_targets.hpp).
#include "parser_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kinedyn::fuzz::run_clip_json(kinedyn::fuzz::text_of(data, size));
  return 0;
}
