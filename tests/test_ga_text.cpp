// The std-only helpers every writer shares: the FNV-1a hash and its hexadecimal text, and the
// exact text of a double.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "animat/ga/hash.hpp"
#include "animat/ga/number_text.hpp"

namespace {

using animat::ga::exact_text;

TEST(GaText, Fnv1a64MatchesThePublishedVectors) {
  EXPECT_EQ(animat::ga::fnv1a64(""), 0xcbf29ce484222325u);
  EXPECT_EQ(animat::ga::fnv1a64("a"), 0xaf63dc4c8601ec8cu);
  EXPECT_EQ(animat::ga::fnv1a64("foobar"), 0x85944171f73967e8u);
  EXPECT_EQ(animat::ga::fnv1a64(std::string_view("\0", 1)), 0xaf63bd4c8601b7dfu);
}

TEST(GaText, Hex64HasSixteenDigits) {
  EXPECT_EQ(animat::ga::hex64(0), "0000000000000000");
  EXPECT_EQ(animat::ga::hex64(0xaf63dc4c8601ec8cu), "af63dc4c8601ec8c");
  EXPECT_EQ(animat::ga::hex64(std::numeric_limits<std::uint64_t>::max()), "ffffffffffffffff");
}

double read_back(const std::string& s) {
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  EXPECT_EQ(r.ptr, s.data() + s.size()) << s;
  return v;
}

TEST(GaText, ExactTextIsShortestAndReadsBackBitForBit) {
  EXPECT_EQ(exact_text(0.1), "0.1");
  EXPECT_EQ(exact_text(0.2 + 0.1), "0.30000000000000004");
  EXPECT_EQ(exact_text(250), "250");
  EXPECT_EQ(exact_text(1e-5), "1e-05");
  EXPECT_EQ(exact_text(-0.0), "-0");
  EXPECT_EQ(exact_text(std::numeric_limits<double>::max()), "1.7976931348623157e+308");
  EXPECT_EQ(exact_text(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(exact_text(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(exact_text(std::numeric_limits<double>::quiet_NaN()), "nan");
  for (const double v : {0.1, 1.0 / 3.0, -2.5e-300, 6.02214076e23, std::numeric_limits<double>::denorm_min(),
                         -std::numeric_limits<double>::lowest(), -0.0, 123456789.123456789}) {
    const double back = read_back(exact_text(v));
    EXPECT_EQ(std::memcmp(&back, &v, sizeof v), 0) << exact_text(v);
  }
}

}  // namespace
