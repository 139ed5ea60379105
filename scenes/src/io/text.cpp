#include "animat/scenes/text.hpp"

#include "animat/ga/number_text.hpp"

#include <sstream>
#include <charconv>
#include <cstdio>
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

std::vector<GridPoint> parse_grid(std::string_view spec, std::size_t max_values) {
  // The stop counts as on the grid within this fraction of a step, so 0.2:1.0:0.1 includes 1.0
  // although 0.8 / 0.1 is not exactly 8 in binary.
  constexpr double kSlack = 1e-9;
  constexpr int kRangeDigits = 12;
  const auto too_many = [&] { return GridError("more than " + std::to_string(max_values) + " values"); };
  std::vector<GridPoint> points;
  if (spec.find(':') != std::string_view::npos) {
    const auto parts = split(spec, ':');
    const auto number = [&](std::size_t i) {
      return parts.size() == 3 ? parse_finite_number(trim(parts[i])) : std::nullopt;
    };
    const auto start = number(0), stop = number(1), step = number(2);
    if (!start || !stop || !step) throw GridError("a range is START:STOP:STEP, three finite numbers");
    if (!(*step > 0)) throw GridError("STEP must be > 0");
    if (*stop < *start) throw GridError("STOP must be >= START");
    const double span = (*stop - *start) / *step;
    if (!(span + 1 <= static_cast<double>(max_values))) throw too_many();
    const auto count = static_cast<std::size_t>(std::floor(span + kSlack)) + 1;
    for (std::size_t i = 0; i < count; ++i) {
      GridPoint p;
      p.value = *start + static_cast<double>(i) * *step;
      p.text = ga::rounded_text(p.value, kRangeDigits);
      points.push_back(std::move(p));
    }
  } else {
    const auto parts = split(spec, ',');
    if (parts.size() > max_values) throw too_many();
    for (const auto part : parts) {
      const std::string_view v = trim(part);
      const auto x = parse_finite_number(v);
      if (!x) throw GridError("'" + std::string(v) + "' is not a finite number");
      points.push_back({*x, std::string(v)});
    }
  }
  if (points.size() > max_values) throw too_many();
  return points;
}

std::string fixed(double x, int decimals) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(decimals);
  o << x;
  return o.str();
}

std::string table_cell(const std::optional<double>& v, const char* format) {
  if (!v || !std::isfinite(*v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, *v);
  return buf;
}

}  // namespace animat::scenes::text
