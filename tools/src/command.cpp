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

}  // namespace animat::tools
