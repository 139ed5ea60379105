#pragma once
// The small text helpers every reader of the project's plain-text inputs needs (trace.csv, speed
// tables, --vary and --every values): one definition of a blank, a field and a number.
#include <optional>
#include <string_view>
#include <vector>

namespace animat::scenes::text {

// Without leading and trailing blanks (space, tab, CR, LF): a CR is what a file written on
// Windows leaves at the end of each line. Inline: the trace reader calls it for every field.
constexpr bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
constexpr std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

// The fields between separators, in order, empty ones kept and none trimmed: "a,,b" gives three
// fields, "a," two, "" one.
std::vector<std::string_view> split(std::string_view s, char sep);

// The whole of `s` as one number, or nothing: no blanks, no trailing characters, an optional
// leading '+'; the C locale's syntax whatever the process locale ("1.5", ".5", "-2e-3", "nan",
// "inf"). A text that names a value out of double's range gives nothing.
std::optional<double> parse_number(std::string_view s);
// parse_number, and nothing unless the value is finite (no "nan", no "inf").
std::optional<double> parse_finite_number(std::string_view s);
// The whole of `s` as one int, with the same rules (no fraction, no exponent).
std::optional<int> parse_int(std::string_view s);

}  // namespace animat::scenes::text
