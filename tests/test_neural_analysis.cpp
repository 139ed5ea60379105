// Burst analysis on synthetic MN traces with known frequency, phase and lag.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "animat/neural/analysis.hpp"

using namespace animat::neural;

namespace {

// A burst shape like an MN output: zero for half the cycle, a smooth hump for the other half.
double hump(double phase) {
  const double s = std::sin(2.0 * std::numbers::pi * phase);
  return s > 0.0 ? s * s : 0.0;
}

// channel(segment, side, t) sampled every dt for `duration` seconds.
OscillationMetrics analyse(int segments, double dt, double duration,
                           const std::function<double(int, int, double)>& channel, AnalysisParams params = {}) {
  BurstAnalyzer a(segments, params);
  std::vector<double> v(static_cast<std::size_t>(2 * segments));
  for (long k = 0; static_cast<double>(k) * dt <= duration; ++k) {
    const double t = static_cast<double>(k) * dt;
    for (int s = 0; s < segments; ++s) {
      for (int side = 0; side < 2; ++side) v[2 * s + side] = channel(s, side, t);
    }
    a.add_sample(t, v.data());
  }
  return a.finish();
}

}  // namespace

TEST(Analysis, TravellingWaveWithKnownPhases) {
  const double f = 2.7, lag = 0.012;
  const auto m = analyse(100, 0.001, 7.0,
                         [&](int s, int side, double t) { return 0.9 * hump(f * t - lag * s - 0.5 * side) + 0.02; });
  ASSERT_TRUE(m.oscillating) << m.reason;
  EXPECT_NEAR(m.frequency_hz, f, 1e-3);
  EXPECT_NEAR(m.lr_phase, 0.5, 1e-3);
  EXPECT_NEAR(m.phase_lag_per_segment, lag, 2e-4);
  ASSERT_EQ(m.lag_by_segment.size(), 99u);
  for (double l : m.lag_by_segment) EXPECT_NEAR(l, lag, 5e-4);
  // 7 s − 2 s settling − 1 s calibration = 4 s at 2.7 Hz: 10 or 11 onsets per channel.
  for (int b : m.bursts_by_channel) {
    EXPECT_GE(b, 10);
    EXPECT_LE(b, 11);
  }
}

// A lag smaller than the sample interval still comes out right (onsets are interpolated), and a
// tail-to-head wave has a negative lag.
TEST(Analysis, SubSampleLagAndSign) {
  const double f = 4.0, lag = -0.002;  // 0.5 ms per segment, sampled every 2 ms
  const auto m = analyse(20, 0.002, 6.0, [&](int s, int side, double t) { return hump(f * t - lag * s - 0.5 * side); });
  ASSERT_TRUE(m.oscillating) << m.reason;
  EXPECT_NEAR(m.frequency_hz, f, 2e-3);
  EXPECT_LT(m.phase_lag_per_segment, 0.0);
  for (double l : m.lag_by_segment) EXPECT_NEAR(l, lag, 3e-4);
}

TEST(Analysis, LeftRightPhaseOtherThanAntiphase) {
  const auto m = analyse(1, 0.001, 6.0, [&](int, int side, double t) { return hump(2.0 * t - 0.3 * side); });
  ASSERT_TRUE(m.oscillating) << m.reason;
  EXPECT_NEAR(m.lr_phase, 0.3, 2e-3);
  EXPECT_TRUE(m.lag_by_segment.empty());
  EXPECT_EQ(m.phase_lag_per_segment, 0.0);
}

TEST(Analysis, FlatOrTinySignalHasNoBursts) {
  const auto flat = analyse(3, 0.001, 5.0, [](int, int, double) { return 0.3; });
  EXPECT_FALSE(flat.oscillating);
  EXPECT_NE(flat.reason.find("no bursts"), std::string::npos) << flat.reason;
  const auto tiny = analyse(1, 0.001, 5.0, [](int, int side, double t) { return 0.01 * hump(3.0 * t - 0.5 * side); });
  EXPECT_FALSE(tiny.oscillating);
  EXPECT_NE(tiny.reason.find("no bursts"), std::string::npos) << tiny.reason;
  // Oscillation that dies out after calibration: too few bursts.
  const auto dying =
      analyse(1, 0.001, 8.0, [](int, int side, double t) { return t < 3.5 ? hump(2.0 * t - 0.5 * side) : 0.0; });
  EXPECT_FALSE(dying.oscillating);
  EXPECT_NE(dying.reason.find("no bursts"), std::string::npos) << dying.reason;
}

TEST(Analysis, IrregularPeriods) {
  // Alternating long and short cycles (0.25 s and 0.45 s): CV 0.29.
  auto phase = [](double t) {
    const double pair = 0.7;
    const double k = std::floor(t / pair), r = t - k * pair;
    return k * 2.0 + (r < 0.25 ? r / 0.25 : 1.0 + (r - 0.25) / 0.45);
  };
  const auto m = analyse(1, 0.001, 8.0, [&](int, int side, double t) { return hump(phase(t) - 0.5 * side); });
  EXPECT_FALSE(m.oscillating);
  EXPECT_NE(m.reason.find("irregular periods"), std::string::npos) << m.reason;
}

TEST(Analysis, TwoPeaksPerPeriod) {
  // Each burst has two maxima (1.0 and 0.8) with a dip to 0.6 between them: one burst for the
  // hysteresis thresholds, two peaks for the prominence detector.
  auto burst = [](double phase) {
    const double p = phase - std::floor(phase);
    if (p > 0.5) return 0.0;
    const double x = p / 0.5;  // 0..1 across the burst
    return std::max(0.0, std::sin(std::numbers::pi * x)) * (x < 0.5 ? 1.0 : 0.8) *
           (1.0 - 0.4 * std::exp(-std::pow((x - 0.5) / 0.08, 2)));
  };
  const auto m = analyse(1, 0.001, 7.0, [&](int, int side, double t) { return burst(2.0 * t - 0.5 * side); });
  EXPECT_FALSE(m.oscillating);
  EXPECT_NE(m.reason.find("more than one peak"), std::string::npos) << m.reason;
  // The same shape without the dip is fine.
  const auto ok = analyse(1, 0.001, 7.0, [&](int, int side, double t) { return hump(2.0 * t - 0.5 * side); });
  EXPECT_TRUE(ok.oscillating) << ok.reason;
}

TEST(Analysis, RejectsBadInput) {
  AnalysisParams p;
  p.threshold_fraction = 1.5;
  EXPECT_THROW(BurstAnalyzer(2, p), std::invalid_argument);
  p = {};
  p.hysteresis_fraction = 0.6;
  EXPECT_THROW(BurstAnalyzer(2, p), std::invalid_argument);
  EXPECT_THROW(BurstAnalyzer(0), std::invalid_argument);
  BurstAnalyzer a(1);
  const double v[2] = {0.0, 0.0};
  a.add_sample(1.0, v);
  EXPECT_THROW(a.add_sample(1.0, v), std::invalid_argument);
  EXPECT_THROW(a.add_sample(0.5, v), std::invalid_argument);
}
