#pragma once
// The mpi_cli_* tests' command lines: the built animat under mpirun, oversubscribed on loopback so
// it runs on any machine with mpirun (ANIMAT_MPIEXEC, set by tests/CMakeLists.txt).
#include <cstdlib>
#include <string>

#include "cli.hpp"

namespace animat::test {

// CI runs as root, where Open MPI's mpirun refuses to start without these.
inline const bool kMpirunAsRootAllowed = [] {
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  return true;
}();

// The built animat with `args` (which start with a space), as a shell command.
inline std::string animat_cmd(const std::string& args) { return shell_quote(animat_binary()) + args; }

// `command` on `ranks` MPI ranks.
inline std::string mpirun(int ranks, const std::string& command) {
  return shell_quote(ANIMAT_MPIEXEC) + " --oversubscribe --bind-to none --mca btl self,vader -np " +
         std::to_string(ranks) + " " + command;
}

}  // namespace animat::test
