#include "command.hpp"

#include "animat/ga/number_text.hpp"
#include "animat/scenes/text.hpp"

namespace animat::tools {

CLI::Validator number_in_range(double lo, double hi) {
  const std::string range = "[" + ga::exact_text(lo) + ", " + ga::exact_text(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        const auto v = scenes::text::parse_number(text);
        if (!v) return "'" + text + "' is not a number";
        if (!(*v >= lo && *v <= hi)) return text + " is outside " + range;
        return {};
      },
      "in " + range, "number_in_range");
}

CLI::Option* add_lanes_option(CLI::App& app, std::size_t& lanes) {
  return add_integer_option(app, "--lanes", lanes,
                            "genomes each evaluating thread takes together, 1-" + std::to_string(kMaxLanes) +
                                ", default 1: the stages oscillator and oscillator_bio step their one-segment networks "
                                "together in vector lanes, the other stages evaluate them one after the other; the "
                                "results do not depend on it")
      ->check(CLI::Range(std::size_t{1}, kMaxLanes));
}

}  // namespace animat::tools
