// One isolated Ekeberg segment (the Ekeberg 1993 check).
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "cpg_run.hpp"

using namespace animat::neural;
using animat::test::CpgRun;
using animat::test::run_cpg;

namespace {
Cpg one_segment() {
  CpgParams p;
  p.segments = 1;
  return build_cpg(p);
}
OscillationMetrics at_drive(const Cpg& cpg, double drive) {
  CpgRun run;
  run.duration_s = 6.0;
  run.drive.global = drive;
  return run_cpg(cpg, run);
}
}  // namespace

// Left/right antiphase and a frequency rising with the drive, across the working range; the
// drive → frequency table is recorded for the report (Ekeberg 1993: 0.2 → 1.65 Hz, 0.4 → 3.2,
// 0.6 → 4.0, 1.0 → 5.5).
TEST(Segment, AntiphaseAndFrequencyRisesWithDrive) {
  const Cpg cpg = one_segment();
  double previous = 0.0;
  for (double drive = 0.2; drive <= 1.0001; drive += 0.1) {
    const OscillationMetrics m = at_drive(cpg, drive);
    char key[32], value[64];
    std::snprintf(key, sizeof key, "drive_%.1f", drive);
    std::snprintf(value, sizeof value, "f=%.3f Hz lr=%.4f", m.frequency_hz, m.lr_phase);
    RecordProperty(key, value);
    ASSERT_TRUE(m.oscillating) << "drive " << drive << ": " << m.reason;
    EXPECT_GE(m.lr_phase, 0.45) << "drive " << drive;
    EXPECT_LE(m.lr_phase, 0.55) << "drive " << drive;
    EXPECT_GT(m.frequency_hz, previous) << "drive " << drive;
    previous = m.frequency_hz;
  }
}

TEST(Segment, SilentBelowThresholdDrive) {
  const Cpg cpg = one_segment();
  for (double drive : {0.0, 0.05, 0.1, 0.15}) {
    const OscillationMetrics m = at_drive(cpg, drive);
    EXPECT_FALSE(m.oscillating) << "drive " << drive;
    EXPECT_NE(m.reason.find("no bursts"), std::string::npos) << m.reason;
  }
}

// The lowest oscillating drive, found on a 0.01 grid, gives the lowest frequency: the paper's
// lower bound for Ekeberg's model is 1.6 Hz.
TEST(Segment, LowestFrequencyNearPaperBound) {
  const Cpg cpg = one_segment();
  double lowest_drive = -1.0, lowest_f = 0.0;
  for (int k = 10; k <= 30; ++k) {
    const double drive = 0.01 * k;
    const OscillationMetrics m = at_drive(cpg, drive);
    if (m.oscillating) {
      lowest_drive = drive;
      lowest_f = m.frequency_hz;
      break;
    }
  }
  char value[64];
  std::snprintf(value, sizeof value, "drive=%.2f f=%.3f Hz", lowest_drive, lowest_f);
  RecordProperty("lowest_oscillation", value);
  ASSERT_GT(lowest_drive, 0.0);
  EXPECT_NEAR(lowest_f, 1.6, 0.25);
}
