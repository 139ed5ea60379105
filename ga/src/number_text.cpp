#include "animat/ga/number_text.hpp"

#include <algorithm>
#include <charconv>

namespace animat::ga {

void append_rounded_text(std::string& out, double v, int significant_digits) {
  char buf[32];  // the longest is 24 characters ("-2.2250738585072014e-308")
  const auto r =
      std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, std::clamp(significant_digits, 1, 17));
  out.append(buf, r.ptr);
}

std::string rounded_text(double v, int significant_digits) {
  std::string s;
  append_rounded_text(s, v, significant_digits);
  return s;
}

std::string exact_text(double v) { return rounded_text(v, 17); }

}  // namespace animat::ga
