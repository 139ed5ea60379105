#pragma once
// The project's random stream: xoshiro256** (Blackman & Vigna 2018) seeded through SplitMix64,
// with its own distributions. std:: distributions are not used anywhere in the GA because their
// algorithms differ between standard libraries, and a seed must give the same run everywhere.
// The state is four 64-bit words and can be read and restored exactly (checkpoints).
#include <array>
#include <cstdint>

namespace animat::ga {

class Random {
 public:
  using State = std::array<std::uint64_t, 4>;

  // The four state words are the first four outputs of SplitMix64 started at `seed`, as the
  // xoshiro authors recommend; this never gives the all-zero state.
  explicit Random(std::uint64_t seed);

  // Restores a state read back from state(). Throws std::invalid_argument for the all-zero
  // state, the one xoshiro cannot leave.
  static Random from_state(const State& state);
  const State& state() const { return s_; }

  std::uint64_t next();  // 64 uniform bits

  // Uniform on [0, 1): the top 53 bits of next() scaled by 2^-53, so every value is a multiple of
  // 2^-53 and 1 is never returned. One next() per call.
  double uniform();

  // Uniform on {0, ..., n − 1} with no modulo bias (Lemire 2019, multiply-and-reject). n ≥ 1;
  // n = 0 throws std::invalid_argument. One next() per call, occasionally more (a rejection
  // happens with probability < n / 2^64).
  std::uint64_t uniform_int(std::uint64_t n);

  friend bool operator==(const Random&, const Random&) = default;

 private:
  Random() = default;
  State s_{};
};

// One SplitMix64 step (Steele, Lea & Flood 2014): advances `x` and returns the mixed output.
std::uint64_t splitmix64(std::uint64_t& x);

}  // namespace animat::ga
