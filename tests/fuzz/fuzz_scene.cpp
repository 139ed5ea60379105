// libFuzzer target: see scene_entry.hpp. Built and run by `tools/scripts/animat fuzz scene SECONDS`.
#include "scene_entry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  animat::fuzz::scene_entry(data, size);
  return 0;
}
