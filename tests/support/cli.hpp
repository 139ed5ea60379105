#pragma once
// The built animat executable, for the CLI tests (test_cli_*.cpp), which alone depend on it.
#include <filesystem>
#include <string>

#include "paths.hpp"

namespace animat::test {
std::filesystem::path animat_binary();
// The built animat with these arguments (already quoted as needed), via run_command.
int run_animat(const std::string& args, std::string* output = nullptr);
}  // namespace animat::test
