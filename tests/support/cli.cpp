#include "cli.hpp"

#include <sstream>

#include <nlohmann/json.hpp>

namespace animat::test {
std::filesystem::path animat_binary() { return ANIMAT_BINARY; }

int run_animat(const std::string& args, std::string* output) {
  return run_command(shell_quote(animat_binary()) + " " + args, output);
}

std::string evolve_fitness_columns(const std::filesystem::path& log) {
  std::istringstream in(read_file(log));
  std::string text;
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    j.erase("wall_time_s");
    j.erase("evaluator");
    text += j.dump() + "\n";
  }
  return text;
}
}  // namespace animat::test
