#pragma once
// The fuzz targets' entry points, shared by the libFuzzer binaries (tests/fuzz/fuzz_*.cpp, built
// by `tools/scripts/animat fuzz`) and the default suite, which replays every file of
// tests/fuzz/corpus/<target>/ through the same function (test_scene_fuzz_corpus.cpp). Each reader must either accept
// the input or throw its own documented error type; anything else (another exception, a crash, a sanitizer report) is a
// bug.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace animat::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace animat::fuzz
