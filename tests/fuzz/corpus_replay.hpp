#pragma once
// Replays every file of a fuzz target's corpus (tests/fuzz/corpus/<target>/: the seeds and every
// crash fuzzing found) through the target's entry point, for the default suite
// (test_scene_fuzz_corpus.cpp). An entry accepts an input or refuses it
// with its reader's error; anything escaping it fails the test, and under
// `tools/scripts/animat test-sanitize` a sanitizer report does too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace animat::fuzz {

template <class Entry>
void replay_corpus(const std::string& target, Entry entry) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(ANIMAT_FUZZ_CORPUS) / target))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << "no corpus for " << target;
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    std::ifstream in(f, std::ios::binary);
    const std::string b{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    EXPECT_NO_THROW(entry(reinterpret_cast<const std::uint8_t*>(b.data()), b.size()));
  }
}

}  // namespace animat::fuzz
