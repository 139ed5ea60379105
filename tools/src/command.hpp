#pragma once
// Each subcommand lives in its own tools/src/cmd_*.cpp and registers itself here, so commands can
// be added without touching main.cpp.
#include <cstddef>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>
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

// The one check of every integer option's text, run before CLI11 converts it: decimal digits
// with an optional sign ('-' only where the type is signed). Leading zeros are dropped, so "010"
// is ten: CLI11 alone reads integers with strtoll's base 0, so "010" would be octal 8, "08" an
// error, "0x10" sixteen and "-1" 2^64 − 1 for an unsigned option. Attach it with
// ->transform(decimal_integer<T>()) (a transform may rewrite the text, and runs before every
// ->check, so a range check sees the decimal text).
template <class T>
CLI::Validator decimal_integer() {
  static_assert(std::is_integral_v<T>, "decimal_integer is for integer options");
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::size_t digits = 0;
        if (!text.empty() && (text[0] == '+' || (std::is_signed_v<T> && text[0] == '-'))) digits = 1;
        const std::size_t first = digits;
        if (first == text.size()) return "'" + text + "' is not a decimal integer";
        for (std::size_t i = first; i < text.size(); ++i)
          if (text[i] < '0' || text[i] > '9')
            return "'" + text + "' is not a " + (std::is_signed_v<T> ? "" : "non-negative ") + "decimal integer";
        std::size_t zeros = first;
        while (zeros + 1 < text.size() && text[zeros] == '0') ++zeros;
        text.erase(first, zeros - first);
        return {};
      },
      "", "decimal_integer");
}

// For every path option: an empty text ("--out ''") names no file, and is refused naming the
// option (CLI11 prefixes its name) instead of failing later on an empty path.
inline CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& text) -> std::string { return text.empty() ? "an empty path names no file or directory" : ""; },
      "", "non_empty_path");
}

// A number option's range, printed exactly (ga::exact_text's digits): CLI::Range prints its
// bounds with std::to_string, so [0, DBL_MAX] would show as a 309-digit number.
CLI::Validator number_in_range(double lo, double hi);

// add_option for an integer, with decimal_integer<T>() attached.
template <class T>
CLI::Option* add_integer_option(CLI::App& app, const std::string& name, T& value, const std::string& help) {
  return app.add_option(name, value, help)->transform(decimal_integer<T>());
}

// --lanes K of evolve, table1 and reproduce: genomes each evaluating thread takes together
// (ga::ThreadPoolEvaluator, the MPI evaluator), 1 to kMaxLanes; results never depend on it.
inline constexpr std::size_t kMaxLanes = 64;
CLI::Option* add_lanes_option(CLI::App& app, std::size_t& lanes);

// --setting NAME=VALUE of evolve and table1 (repeatable), its help listing the settings of the
// stages named with unit, default and range (StageSpec::stage_settings; the stage checks them).
CLI::Option* add_setting_option(CLI::App& app, std::vector<std::string>& flags, const std::vector<std::string>& stages);
// Those flags as a name → value map. Throws UserError for a flag that is not NAME=NUMBER.
std::map<std::string, double> parse_settings(const std::vector<std::string>& flags);

}  // namespace animat::tools
