// Every input of the scene and trace fuzz targets' corpora (tests/fuzz/corpus/scene, .../trace:
// the seeds and every crash fuzzing found) through the targets' own entry points: each is
// accepted or refused with the reader's error, never anything else. Under
// `scripts/animat test-sanitize` this also replays them with ASan and UBSan.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>

#include "fuzz/scene_entry.hpp"
#include "fuzz/trace_entry.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> corpus(const std::string& target) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(ANIMAT_FUZZ_CORPUS) / target))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <class Entry>
void replay(const std::string& target, Entry entry) {
  const auto files = corpus(target);
  ASSERT_FALSE(files.empty()) << "no corpus for " << target;
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const std::string b = bytes(f);
    EXPECT_NO_THROW(entry(reinterpret_cast<const std::uint8_t*>(b.data()), b.size()));
  }
}

}  // namespace

TEST(FuzzCorpus, SceneLoaderWithOverrides) { replay("scene", animat::fuzz::scene_entry); }
TEST(FuzzCorpus, TraceReader) { replay("trace", animat::fuzz::trace_entry); }
