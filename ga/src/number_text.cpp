#include "animat/ga/number_text.hpp"

#include <charconv>

namespace animat::ga {

std::string exact_text(double v) {
  char buf[32];  // the longest shortest form is 24 characters ("-2.2250738585072014e-308")
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace animat::ga
