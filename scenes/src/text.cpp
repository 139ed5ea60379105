#include "animat/scenes/text.hpp"

#include <charconv>
#include <cmath>

namespace animat::scenes::text {
namespace {
// from_chars takes a sign only when it is '-'; "+-1" must still fail.
std::string_view without_plus(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  return s;
}

template <class Number>
std::optional<Number> parse_whole(std::string_view s) {
  s = without_plus(s);
  Number v{};
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}
}  // namespace

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t pos = s.find(sep, start);
    if (pos == std::string_view::npos) {
      parts.push_back(s.substr(start));
      return parts;
    }
    parts.push_back(s.substr(start, pos - start));
    start = pos + 1;
  }
}

std::optional<double> parse_number(std::string_view s) { return parse_whole<double>(s); }

std::optional<double> parse_finite_number(std::string_view s) {
  const auto v = parse_number(s);
  if (!v || !std::isfinite(*v)) return std::nullopt;
  return v;
}

std::optional<int> parse_int(std::string_view s) { return parse_whole<int>(s); }

}  // namespace animat::scenes::text
