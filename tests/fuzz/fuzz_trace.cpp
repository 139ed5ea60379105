// libFuzzer target: see trace_entry.hpp. Built and run by `tools/scripts/animat fuzz trace SECONDS`.
#include "trace_entry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  animat::fuzz::trace_entry(data, size);
  return 0;
}
