// The 100-segment Ekeberg chain (paper §2-2.4, section 10).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "cpg_run.hpp"

using namespace animat::neural;
using animat::test::CpgRun;
using animat::test::run_cpg;

namespace {

struct ChainCase {
  double global;
  double extra;
};

const Cpg& chain() {
  static const Cpg cpg = build_cpg(CpgParams{});
  return cpg;
}

OscillationMetrics run_chain(ChainCase c) {
  CpgRun run;
  run.duration_s = 8.0;
  run.drive.global = c.global;
  run.drive.extra = c.extra;  // on the first 5 segments (paper §2 [I])
  const OscillationMetrics m = run_cpg(chain(), run);
  char key[48], value[96];
  std::snprintf(key, sizeof key, "drive_%.2f_extra_%.2f", c.global, c.extra);
  std::snprintf(value, sizeof value, "f=%.3f Hz lag=%.4f %%/segment lr=%.4f", m.frequency_hz,
                100.0 * m.phase_lag_per_segment, m.lr_phase);
  testing::Test::RecordProperty(key, value);
  return m;
}

double mean(const std::vector<double>& v, int first, int last) {
  double s = 0.0;
  for (int i = first; i <= last; ++i) s += v[i];
  return s / (last - first + 1);
}

}  // namespace

TEST(Chain, SynchronousWithoutExtraDrive) {
  const OscillationMetrics m = run_chain({0.4, 0.0});
  ASSERT_TRUE(m.oscillating) << m.reason;
  EXPECT_NEAR(m.lr_phase, 0.5, 0.05);
  EXPECT_LT(std::abs(m.phase_lag_per_segment), 5e-4);
}

// Extra rostral drive: a head-to-tail wave with a lag that is constant over segments 11-90 and
// falls towards 0 in the last ten. The first ten are smaller too, except the lag across the edge
// of the extra-drive region (segments 4 → 5), which is a step of several times the mean.
TEST(Chain, HeadToTailWaveWithConstantLag) {
  const OscillationMetrics m = run_chain({0.4, 0.3});
  ASSERT_TRUE(m.oscillating) << m.reason;
  EXPECT_NEAR(m.lr_phase, 0.5, 0.05);
  const auto& lag = m.lag_by_segment;
  ASSERT_EQ(lag.size(), 99u);
  const double middle = mean(lag, 10, 89);
  EXPECT_DOUBLE_EQ(middle, m.phase_lag_per_segment);
  EXPECT_GT(middle, 0.0);
  for (int i = 10; i <= 89; ++i) EXPECT_NEAR(lag[i], middle, 0.1 * middle) << "segment " << i;
  for (int i = 90; i <= 98; ++i) EXPECT_LT(lag[i], middle) << "segment " << i;
  EXPECT_LT(lag[98], 0.5 * middle);
  const int edge = 4;  // lag between segment 4 (last with extra drive) and 5
  for (int i = 0; i < 10; ++i) {
    if (i != edge) {
      EXPECT_LT(lag[i], middle) << "segment " << i;
    }
  }
  char value[48];
  std::snprintf(value, sizeof value, "%.4f %%/segment", 100.0 * lag[edge]);
  RecordProperty("lag_at_extra_drive_edge", value);
}

// More extra drive, larger lag (shorter wavelength); the frequency changes much less.
TEST(Chain, MoreExtraDriveLargerLag) {
  const OscillationMetrics a = run_chain({0.4, 0.1});
  const OscillationMetrics b = run_chain({0.4, 0.3});
  const OscillationMetrics c = run_chain({0.4, 0.6});
  for (const auto* m : {&a, &b, &c}) ASSERT_TRUE(m->oscillating) << m->reason;
  EXPECT_GT(a.phase_lag_per_segment, 0.0);
  EXPECT_GT(b.phase_lag_per_segment, a.phase_lag_per_segment);
  EXPECT_GT(c.phase_lag_per_segment, b.phase_lag_per_segment);
  const double lag_change = c.phase_lag_per_segment / a.phase_lag_per_segment - 1.0;
  const double f_change = c.frequency_hz / a.frequency_hz - 1.0;
  EXPECT_GT(lag_change, 3.0 * f_change);
}

// Global drive changes the frequency much more than the lag (paper §2: nearly independent).
TEST(Chain, GlobalDriveChangesFrequencyMoreThanLag) {
  const OscillationMetrics lo = run_chain({0.4, 0.3});
  const OscillationMetrics hi = run_chain({0.8, 0.3});
  ASSERT_TRUE(lo.oscillating) << lo.reason;
  ASSERT_TRUE(hi.oscillating) << hi.reason;
  const double f_change = std::abs(hi.frequency_hz / lo.frequency_hz - 1.0);
  const double lag_change = std::abs(hi.phase_lag_per_segment / lo.phase_lag_per_segment - 1.0);
  EXPECT_GT(f_change, 0.25);
  EXPECT_GT(f_change, 1.5 * lag_change);
}

// The analysis does not depend on sampling every step: a trace sampled every 10 ms (20 steps)
// gives the same figures (burst onsets are interpolated between samples).
TEST(Chain, SameMetricsFromCoarseSamples) {
  CpgRun fine, coarse;
  fine.drive.extra = coarse.drive.extra = 0.3;
  coarse.sample_every = 20;
  const OscillationMetrics a = run_cpg(chain(), fine);
  const OscillationMetrics b = run_cpg(chain(), coarse);
  ASSERT_TRUE(b.oscillating) << b.reason;
  EXPECT_NEAR(b.frequency_hz, a.frequency_hz, 1e-3 * a.frequency_hz);
  EXPECT_NEAR(b.lr_phase, a.lr_phase, 2e-3);
  EXPECT_NEAR(b.phase_lag_per_segment, a.phase_lag_per_segment, 2e-4);
}
