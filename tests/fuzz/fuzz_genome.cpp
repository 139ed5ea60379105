// libFuzzer target: see genome_entry.hpp. Built and run by `tools/scripts/animat fuzz genome SECONDS`.
#include "genome_entry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  animat::fuzz::genome_entry(data, size);
  return 0;
}
