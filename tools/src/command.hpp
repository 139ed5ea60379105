#pragma once
// Each subcommand lives in its own tools/src/cmd_*.cpp and registers itself here, so commands can
// be added without touching main.cpp.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace animat::tools {

struct Command {
  std::string name;
  std::string summary;
  // Adds the subcommand's options to `sub`; returns the function that runs it (exit status).
  std::function<std::function<int()>(CLI::App& sub)> setup;
};

std::vector<Command>& command_registry();

struct RegisterCommand {
  explicit RegisterCommand(Command c) { command_registry().push_back(std::move(c)); }
};

// A user-facing error: printed as "animat: <message>" with exit status 1 (2 for usage).
struct UserError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace animat::tools
