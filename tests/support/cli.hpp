#pragma once
// The built animat executable, for the CLI tests (test_cli_*.cpp), which alone depend on it.
#include <filesystem>
#include <string>

#include "paths.hpp"

namespace animat::test {
std::filesystem::path animat_binary();
// The built animat with these arguments (already quoted as needed), via run_command.
int run_animat(const std::string& args, std::string* output = nullptr);
// The lines of an `animat evolve` log.jsonl without wall_time_s and evaluator: what must be the
// same whoever evaluated (threads, ranks) and however often the run was resumed.
std::string evolve_fitness_columns(const std::filesystem::path& log);
}  // namespace animat::test
