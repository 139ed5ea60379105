#include "cli.hpp"

namespace animat::test {
std::filesystem::path animat_binary() { return ANIMAT_BINARY; }

int run_animat(const std::string& args, std::string* output) {
  return run_command(shell_quote(animat_binary()) + " " + args, output);
}
}  // namespace animat::test
