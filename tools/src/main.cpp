#include <algorithm>
#include <iostream>
#include <map>

#include "command.hpp"

namespace animat::tools {
std::vector<Command>& command_registry() {
  static std::vector<Command> registry;
  return registry;
}
}  // namespace animat::tools

int main(int argc, char** argv) {
  using namespace animat::tools;
  CLI::App app{"animat: a simulator of lamprey and salamander locomotion (Ijspeert, Hallam & Willshaw 1998)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("animat 0.1.0"));

  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  std::map<CLI::App*, std::function<int()>> runners;
  for (const auto& c : registry) {
    CLI::App* sub = app.add_subcommand(c.name, c.summary);
    runners[sub] = c.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help/--version exit 0; every other parse error is a usage error (2), whatever CLI11's own code.
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (auto& [sub, run] : runners) {
    if (!sub->parsed()) continue;
    try {
      return run();
    } catch (const UserError& e) {
      std::cerr << "animat " << sub->get_name() << ": " << e.what() << "\n";
      return 1;
    } catch (const std::exception& e) {
      std::cerr << "animat " << sub->get_name() << ": " << e.what() << "\n";
      return 1;
    }
  }
  return 2;
}
