// The project's random stream: published reference outputs, the exact form of the uniform
// double, and an integer distribution without modulo bias.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "animat/ga/random.hpp"

namespace {

using animat::ga::Random;

// The reference outputs of xoshiro256** from the state {1, 2, 3, 4}, as produced by its authors'
// C code (quoted in the tests of the rand_xoshiro crate).
TEST(GaRandom, XoshiroMatchesTheReferenceImplementation) {
  Random r = Random::from_state({1, 2, 3, 4});
  const std::vector<std::uint64_t> want = {11520u,
                                           0u,
                                           1509978240u,
                                           1215971899390074240u,
                                           1216172134540287360u,
                                           607988272756665600u,
                                           16172922978634559625u,
                                           8476171486693032832u,
                                           10595114339597558777u,
                                           2904607092377533576u};
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(r.next(), want[i]) << "output " << i;
}

// SplitMix64's published outputs: from 0 (its author's first value, 0xe220a8397b1dcdaf) and from
// the seed the rand_xoshiro crate tests against its reference code.
TEST(GaRandom, SplitMixMatchesTheReferenceImplementation) {
  std::uint64_t x = 0;
  EXPECT_EQ(animat::ga::splitmix64(x), 0xe220a8397b1dcdafu);
  EXPECT_EQ(animat::ga::splitmix64(x), 0x6e789e6aa1b965f4u);
  EXPECT_EQ(animat::ga::splitmix64(x), 0x06c45d188009454fu);
  EXPECT_EQ(animat::ga::splitmix64(x), 0xf88bb8a8724c81ecu);
  x = 1477776061723855037u;
  for (const std::uint64_t want :
       {1985237415132408290u, 2979275885539914483u, 13511426838097143398u, 8488337342461049707u, 15141737807933549159u})
    EXPECT_EQ(animat::ga::splitmix64(x), want);
}

// A seed's state is SplitMix64's first four outputs from it; the outputs after that were computed
// by an independent (Python, arbitrary-precision) implementation of the two algorithms.
TEST(GaRandom, SeedingIsSplitMixThenXoshiro) {
  const Random r0(0);
  EXPECT_EQ(r0.state(),
            (Random::State{0xe220a8397b1dcdafu, 0x6e789e6aa1b965f4u, 0x06c45d188009454fu, 0xf88bb8a8724c81ecu}));
  Random a(0);
  EXPECT_EQ(a.next(), 0x99ec5f36cb75f2b4u);
  EXPECT_EQ(a.next(), 0xbf6e1f784956452au);
  EXPECT_EQ(a.next(), 0x1a5f849d4933e6e0u);
  Random b(42);
  EXPECT_EQ(b.state(),
            (Random::State{0xbdd732262feb6e95u, 0x28efe333b266f103u, 0x47526757130f9f52u, 0x581ce1ff0e4ae394u}));
  EXPECT_EQ(b.next(), 0x15780b2e0c2ec716u);
  EXPECT_EQ(b.next(), 0x6104d9866d113a7eu);
  EXPECT_EQ(b.next(), 0xae17533239e499a1u);
}

TEST(GaRandom, StateRoundTripsAndTheZeroStateIsRefused) {
  Random a(7);
  for (int i = 0; i < 5; ++i) a.next();
  Random b = Random::from_state(a.state());
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.next(), b.next());
  EXPECT_THROW(Random::from_state({0, 0, 0, 0}), std::invalid_argument);
}

// uniform() is the top 53 bits times 2^-53: 0 for the output 0, 1 − 2^-53 (never 1) for the
// largest output.
TEST(GaRandom, UniformIsTheTop53BitsAndStaysBelowOne) {
  Random bits(3), u(3);
  for (int i = 0; i < 1000; ++i) {
    const double x = u.uniform();
    ASSERT_EQ(x, static_cast<double>(bits.next() >> 11) * 0x1p-53);
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
  }
  // From {1, 2, 3, 4} the second output is 0.
  Random zero = Random::from_state({1, 2, 3, 4});
  zero.uniform();
  EXPECT_EQ(zero.uniform(), 0.0);
  // A state whose first output is 2^64 − 1: the output is rotl(s1 · 5, 7) · 9, so s1 follows
  // from the inverses of 9 and 5 modulo 2^64 (Newton's iteration for an odd number's inverse).
  auto inverse = [](std::uint64_t a) {
    std::uint64_t x = a;
    for (int i = 0; i < 6; ++i) x *= 2 - a * x;
    return x;
  };
  const std::uint64_t rotated = ~std::uint64_t{0} * inverse(9);
  const std::uint64_t s1 = ((rotated >> 7) | (rotated << 57)) * inverse(5);
  Random top = Random::from_state({1, s1, 3, 4});
  EXPECT_EQ(top.uniform(), 1.0 - 0x1p-53);
}

// Mean 1/2 and variance 1/12, within five standard errors of a million draws.
TEST(GaRandom, UniformMomentsMatchTheUnitInterval) {
  Random r(11);
  const int n = 1000000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = r.uniform();
    sum += x;
    sum2 += (x - 0.5) * (x - 0.5);
  }
  const double mean = sum / n, var = sum2 / n;
  EXPECT_NEAR(mean, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / n));
  // Var((x − 1/2)²) for x uniform on [0, 1) is 1/80 − 1/144.
  EXPECT_NEAR(var, 1.0 / 12.0, 5.0 * std::sqrt((1.0 / 80.0 - 1.0 / 144.0) / n));
}

// Reference values from the independent implementation, from {1, 2, 3, 4}: for n = 2^63 + 1 the
// first output (11520) lands in the rejected zone, so this exercises Lemire's rejection.
TEST(GaRandom, UniformIntMatchesTheReferenceIncludingRejections) {
  Random r = Random::from_state({1, 2, 3, 4});
  const std::uint64_t n = (std::uint64_t{1} << 63) + 1;
  for (const std::uint64_t want : {7236058096720714768u, 6531673166550522182u, 5390582961875169806u,
                                   7762127939569525534u, 4413079761054109u, 6022813401919593070u})
    EXPECT_EQ(r.uniform_int(n), want);
  Random s(42);
  for (const std::uint64_t want : {83u, 378u, 680u, 924u, 991u, 769u}) EXPECT_EQ(s.uniform_int(1000), want);
}

TEST(GaRandom, UniformIntBounds) {
  Random r(5);
  EXPECT_THROW(r.uniform_int(0), std::invalid_argument);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(r.uniform_int(1), 0u);
  for (const std::uint64_t n : {std::uint64_t{2}, std::uint64_t{3}, std::uint64_t{7}, std::uint64_t{1000},
                                (std::uint64_t{1} << 63) + 1, ~std::uint64_t{0}})
    for (int i = 0; i < 10000; ++i) ASSERT_LT(r.uniform_int(n), n) << "n = " << n;
  // Both ends of a small range occur.
  bool low = false, high = false;
  for (int i = 0; i < 1000; ++i) {
    const auto v = r.uniform_int(3);
    low = low || v == 0;
    high = high || v == 2;
  }
  EXPECT_TRUE(low);
  EXPECT_TRUE(high);
}

// For n = 3 · 2^62 the values below 2^62 are a third of the range. Reducing a 64-bit draw modulo
// n would give them half of the draws (those below 2^62 and those above n both land there).
TEST(GaRandom, UniformIntHasNoModuloBias) {
  Random r(9);
  const std::uint64_t n = std::uint64_t{3} << 62;
  const int draws = 300000;
  int low = 0;
  for (int i = 0; i < draws; ++i)
    if (r.uniform_int(n) < (std::uint64_t{1} << 62)) ++low;
  const double p = 1.0 / 3.0;
  EXPECT_NEAR(static_cast<double>(low) / draws, p, 5.0 * std::sqrt(p * (1 - p) / draws));
  // And every value of a small range equally often (six faces, five standard errors).
  std::vector<int> faces(6, 0);
  const int rolls = 600000;
  for (int i = 0; i < rolls; ++i) ++faces[r.uniform_int(6)];
  for (int f = 0; f < 6; ++f)
    EXPECT_NEAR(static_cast<double>(faces[f]) / rolls, 1.0 / 6.0, 5.0 * std::sqrt((1.0 / 6.0) * (5.0 / 6.0) / rolls));
}

}  // namespace
