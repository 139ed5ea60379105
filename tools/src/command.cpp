#include "command.hpp"

#include "animat/ga/number_text.hpp"
#include "animat/scenes/problem.hpp"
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

CLI::Option* add_setting_option(CLI::App& app, std::vector<std::string>& flags,
                                const std::vector<std::string>& stages) {
  std::string help =
      "set a number of the stage's fitness, recorded in the spec of every run (repeatable; docs/evolution.md "
      "sections 2 and 4):";
  for (const auto& n : stages)
    for (const auto& x : scenes::stage_settings(n))
      help += "\n  " + n + ": " + x.name + " (" + x.unit + ", default " + ga::exact_text(x.default_value) + ", " +
              ga::exact_text(x.min) + " to " + ga::exact_text(x.max) + "): " + x.meaning;
  return app.add_option("--setting", flags, help)->type_name("NAME=VALUE")->take_all();
}

std::map<std::string, double> parse_settings(const std::vector<std::string>& flags) {
  std::map<std::string, double> settings;
  for (const auto& t : flags) {
    const auto eq = t.find('=');
    const auto v = eq == std::string::npos ? std::nullopt : scenes::text::parse_finite_number(t.substr(eq + 1));
    if (!v) throw UserError("--setting " + t + ": expected NAME=NUMBER, e.g. range_full_hz=20");
    settings[t.substr(0, eq)] = *v;
  }
  return settings;
}

}  // namespace animat::tools
