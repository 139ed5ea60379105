#pragma once
// Where tests find the source tree (shipped scenes) and the built animat executable.
#include <filesystem>
#include <string>

namespace animat::test {
std::filesystem::path source_dir();
std::filesystem::path animat_binary();
// A fresh, empty scratch directory under the test's temporary folder.
std::filesystem::path scratch_dir(const std::string& name);
// Runs a shell command, returns its exit status; stdout+stderr captured into `output`.
int run_command(const std::string& command, std::string* output = nullptr);
}  // namespace animat::test
