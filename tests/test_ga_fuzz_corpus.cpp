// Every input of the checkpoint fuzz target's corpus (tests/fuzz/corpus/checkpoint: the seeds and
// every crash fuzzing found) through the target's own entry point: each is resumed from or
// refused with CheckpointError, never anything else.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>

#include "fuzz/checkpoint_entry.hpp"

namespace fs = std::filesystem;

TEST(FuzzCorpus, GaCheckpoint) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(ANIMAT_FUZZ_CORPUS) / "checkpoint"))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    std::ifstream in(f, std::ios::binary);
    const std::string b{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    EXPECT_NO_THROW(animat::fuzz::checkpoint_entry(reinterpret_cast<const std::uint8_t*>(b.data()), b.size()));
  }
}
