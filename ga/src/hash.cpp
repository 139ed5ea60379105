#include "animat/ga/hash.hpp"

#include <charconv>

namespace animat::ga {

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325u;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3u;
  }
  return h;
}

std::string hex64(std::uint64_t v) {
  char buf[16];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, 16);
  const std::string digits(buf, r.ptr);
  return std::string(16 - digits.size(), '0') + digits;
}

}  // namespace animat::ga
