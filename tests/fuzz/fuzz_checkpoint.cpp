// libFuzzer target: see checkpoint_entry.hpp. Built and run by `tools/scripts/animat fuzz checkpoint SECONDS`.
#include "checkpoint_entry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  animat::fuzz::checkpoint_entry(data, size);
  return 0;
}
