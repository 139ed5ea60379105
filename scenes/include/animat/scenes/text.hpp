#pragma once
// The small text helpers every reader of the project's plain-text inputs needs (trace.csv, speed
// tables, --vary, --frequencies and --every values): one definition of a blank, a field, a number
// and a grid of values; and the cell of a measured value in a table printed for a reader.
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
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

// A grid of values typed on the command line (--vary, --frequencies): "START:STOP:STEP" (STOP
// included when it lies on the grid, to 1e-9 of a step; each value computed from its index, so
// rounding does not drift) or "V1,V2,...". Blanks around each number are ignored.
struct GridPoint {
  double value = 0.0;  // start + i · step, or the number typed
  // The value as text to apply or print: for a list the number as typed; for a range 12
  // significant digits, enough for any step a user types, and it turns 0.2 + 3 · 0.1 =
  // 0.50000000000000011 back into the "0.5" the user meant.
  std::string text;
};
// What is wrong with a grid; what() is the reason alone ("STEP must be > 0"), for the caller to
// prefix with the option and the text it was given.
struct GridError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
// The points of `spec`, at most `max_values` of them (a typo such as 0:1:1e-9 fails here rather
// than running for hours). Throws GridError: "a range is START:STOP:STEP, three finite numbers",
// "STEP must be > 0", "STOP must be >= START", "more than N values", "'x' is not a finite number".
std::vector<GridPoint> parse_grid(std::string_view spec, std::size_t max_values);

// x with `decimals` digits after the point (a figure for a reader, as the reproduction report
// prints its figures).
std::string fixed(double x, int decimals);

// A measured value in a table for a reader (the sweep's printed table, Table 1): printf's
// `format` of one double ("%.3f"), or "-" for no value or one that is not finite.
std::string table_cell(const std::optional<double>& v, const char* format);

}  // namespace animat::scenes::text
