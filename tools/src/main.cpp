#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <string_view>
#include <map>
#include <new>
#include <stdexcept>

#include "animat/neural/network.hpp"
#include "animat/scenes/interrupt.hpp"
#include "command.hpp"

namespace animat::tools {
std::vector<Command>& command_registry() {
  static std::vector<Command> registry;
  return registry;
}
}  // namespace animat::tools

namespace {

// Under an MPI launcher every rank parses the same command line: only rank 0 reports a usage error
// and exits with its status, so the user reads it once. The other ranks end quietly with 0, so the
// launcher waits for rank 0's message instead of ending the job (and rank 0) at their exit.
bool launcher_rank_other_than_zero() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
    if (const char* rank = std::getenv(name)) return std::string_view(rank) != "0";
  return false;
}

}  // namespace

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
    if (e.get_exit_code() != 0 && launcher_rank_other_than_zero()) return 0;
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    animat::neural::update_kernel_name();  // ANIMAT_UPDATE_KERNEL, checked before any work
  } catch (const std::invalid_argument& e) {
    std::cerr << "animat: " << e.what() << "\n";
    return 2;
  }
  animat::scenes::install_interrupt_handlers();
  // A run stopped by a signal reports that (one line) and exits 128 + its number, whatever error
  // the stop surfaced as (a write beyond the file size limit fails with EFBIG after SIGXFSZ).
  // The temporaries were removed while the stack unwound; earlier outputs are untouched.
  auto interrupted = [](const std::string& command, int sig) {
    std::cerr << "animat " << command << ": interrupted by " << animat::scenes::signal_name(sig)
              << "; no output written, earlier outputs left as they were\n";
    return animat::scenes::interrupt_exit_status(sig);
  };
  for (auto& [sub, run] : runners) {
    if (!sub->parsed()) continue;
    try {
      return run();
    } catch (const animat::scenes::Interrupted& e) {
      return interrupted(sub->get_name(), e.signal);
    } catch (const std::bad_alloc&) {
      // Every input is read within a stated bound, so this is the job itself outgrowing the machine.
      std::cerr << "animat " << sub->get_name()
                << ": out of memory (std::bad_alloc): the run needs more memory than "
                   "this machine can give\n";
      return 1;
    } catch (const std::exception& e) {
      if (const int sig = animat::scenes::interrupt_signal()) return interrupted(sub->get_name(), sig);
      std::cerr << "animat " << sub->get_name() << ": " << e.what() << "\n";
      return 1;
    }
  }
  return 2;
}
