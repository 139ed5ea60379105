// The stage fitness functions (scenes/fitness.hpp) on hand-made measurements: each factor against
// its formula in docs/evolution.md section 2, and the cases that must score 0.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "animat/scenes/fitness.hpp"

namespace animat::scenes::fitness {
namespace {

TEST(SceneFitness, RampRunsFromTheFloorToOne) {
  EXPECT_EQ(ramp(-1.0, 2.0), kFitnessFloor);
  EXPECT_EQ(ramp(0.0, 2.0), kFitnessFloor);
  EXPECT_DOUBLE_EQ(ramp(1.0, 2.0), kFitnessFloor + 0.5 * (1.0 - kFitnessFloor));
  EXPECT_EQ(ramp(2.0, 2.0), 1.0);
  EXPECT_EQ(ramp(7.0, 2.0), 1.0);
}

TEST(SceneFitness, OscillatorRangeCountsOnlyARisingRun) {
  // 2, 3, 2.5, 6 Hz: the rise 2 → 3 (1 Hz) and 2.5 → 6 (3.5 Hz); the fall breaks the run.
  std::vector<OscillatorLevel> l{{true, 2.0, 0.5}, {true, 3.0, 0.5}, {true, 2.5, 0.5}, {true, 6.0, 0.5}};
  auto s = score_oscillator(l, 8, true);
  EXPECT_DOUBLE_EQ(s.range_hz, 3.5);
  EXPECT_DOUBLE_EQ(s.fit_range, ramp(3.5, kFullRangeHz));
  EXPECT_EQ(s.oscillating_levels, 4);
  // A silent level also breaks the run: 2 → (none) → 6 is no range at all.
  l[1].oscillating = false;
  l[2].oscillating = false;
  s = score_oscillator(l, 8, true);
  EXPECT_EQ(s.range_hz, 0.0);
  EXPECT_EQ(s.fit_range, kFitnessFloor);
  // Monotonic rise over all four levels.
  l = {{true, 1.0, 0.5}, {true, 4.0, 0.5}, {true, 8.0, 0.5}, {true, 12.0, 0.5}};
  EXPECT_DOUBLE_EQ(score_oscillator(l, 8, true).range_hz, 11.0);
  EXPECT_EQ(score_oscillator(l, 8, true).fit_range, 1.0);
}

TEST(SceneFitness, OscillatorAntiphaseAndConnections) {
  std::vector<OscillatorLevel> l{{true, 2.0, 0.5}, {true, 4.0, 0.375}, {false, 0.0, 0.0}, {false, 0.0, 0.0}};
  auto s = score_oscillator(l, 12, true);
  EXPECT_DOUBLE_EQ(s.fit_antiphase, (1.0 + 0.5) / 2.0);  // |0.375 − 0.5| = 1/8 → 1 − 4/8
  EXPECT_DOUBLE_EQ(s.fit_few, 1.0 - 12.0 / 48.0);
  EXPECT_DOUBLE_EQ(s.fitness, s.fit_antiphase * s.fit_range * s.fit_few);
  // In phase scores 0 on that level; the bio stage does not count connections.
  l[1].lr_phase = 0.0;
  s = score_oscillator(l, 24, false);
  EXPECT_DOUBLE_EQ(s.fit_antiphase, 0.5);
  EXPECT_EQ(s.fit_few, 1.0);
  // Fewer connections is better, all else equal.
  EXPECT_GT(score_oscillator(l, 4, true).fitness, score_oscillator(l, 20, true).fitness);
}

TEST(SceneFitness, OscillatorSettingsMoveTheirFactors) {
  std::vector<OscillatorLevel> l{{true, 2.0, 0.5}, {true, 6.0, 0.5}, {true, 14.0, 0.5}, {true, 40.0, 0.5}};
  const OscillatorScore d = score_oscillator(l, 12, true, 3);
  EXPECT_EQ(d.fit_few, 1.0 - 12.0 / 48.0);  // the defaults: types not counted, 0.5 at all 24
  EXPECT_EQ(d.range_hz, 38.0);
  OscillatorFitnessParams p;
  p.per_type = 0.8;
  EXPECT_DOUBLE_EQ(score_oscillator(l, 12, true, 2, p).fit_few, (1.0 - 12.0 / 48.0) * 0.64);
  EXPECT_GT(score_oscillator(l, 12, true, 2, p).fitness, score_oscillator(l, 12, true, 3, p).fitness);
  EXPECT_EQ(score_oscillator(l, 12, false, 3, p).fit_few, 1.0);  // the bio stage counts nothing
  p = {};
  p.few_at_all = 0.1;
  EXPECT_DOUBLE_EQ(score_oscillator(l, 12, true, 3, p).fit_few, 1.0 - 0.9 * 0.5);
  EXPECT_DOUBLE_EQ(score_oscillator(l, 24, true, 3, p).fit_few, 0.1);
  p = {};
  p.range_full_hz = 50.0;
  EXPECT_DOUBLE_EQ(score_oscillator(l, 12, true, 3, p).fit_range, ramp(38.0, 50.0));
  // A bound of 20 Hz drops the 40 Hz level: the range is 2-14 Hz over three levels.
  p = {};
  p.max_frequency_hz = 20.0;
  const OscillatorScore b = score_oscillator(l, 12, true, 3, p);
  EXPECT_EQ(b.oscillating_levels, 3);
  EXPECT_EQ(b.range_hz, 12.0);
}

TEST(SceneFitness, OscillatorNeedsTwoOscillatingLevels) {
  std::vector<OscillatorLevel> l{{true, 2.0, 0.5}, {false, 0.0, 0.0}, {false, 0.0, 0.0}, {false, 0.0, 0.0}};
  EXPECT_EQ(score_oscillator(l, 4, true).fitness, 0.0);
  l[3] = {true, 9.0, 0.5};
  EXPECT_GT(score_oscillator(l, 4, true).fitness, 0.0);
}

std::array<CouplingPoint, 3> swimmer() {
  // Reference, more global drive (faster), more extra drive (longer lag, same frequency).
  return {{{true, 4.0, 0.008, 1.0, 0.10}, {true, 6.0, 0.008, 1.0, 0.15}, {true, 4.0, 0.012, 0.5, 0.12}}};
}

TEST(SceneFitness, CouplingFactorsFollowTheirFormulas) {
  const auto s = score_coupling(swimmer());
  EXPECT_DOUBLE_EQ(s.fit_wave, (1.0 + 1.0 + 0.5) / 3.0);
  EXPECT_DOUBLE_EQ(s.v_max_m_s, 0.15);
  EXPECT_DOUBLE_EQ(s.fit_speed, ramp(0.15, kFullSpeedMS));
  EXPECT_DOUBLE_EQ(s.fit_adjust, ramp(0.05 / 0.10, kFullRelativeChange));  // 0.15 − 0.10 over 0.10
  EXPECT_DOUBLE_EQ(s.fit_freq, ramp(0.5, kFullRelativeChange));            // 4 → 6 Hz
  EXPECT_DOUBLE_EQ(s.fit_lag, ramp(0.5, kFullRelativeChange) * 1.0);       // 0.8 → 1.2 %, f unchanged
  EXPECT_DOUBLE_EQ(s.fitness, s.fit_wave * s.fit_speed * s.fit_adjust * s.fit_freq * s.fit_lag);
}

TEST(SceneFitness, CouplingPenalisesFrequencyDriftUnderExtraDrive) {
  auto p = swimmer();
  p[2].frequency_hz = 5.0;  // +25 % with the extra drive: half of kFullRelativeChange
  const auto s = score_coupling(p);
  EXPECT_DOUBLE_EQ(s.fit_lag, ramp(0.5, kFullRelativeChange) * (1.0 - 0.25 / kFullRelativeChange));
  p[2].frequency_hz = 8.0;  // doubled: the independence factor is at its floor
  EXPECT_DOUBLE_EQ(score_coupling(p).fit_lag, ramp(0.5, kFullRelativeChange) * kFitnessFloor);
}

TEST(SceneFitness, CouplingWithoutWaveOrSwimmingScoresZero) {
  auto p = swimmer();
  p[1].oscillating = false;
  EXPECT_EQ(score_coupling(p).fitness, 0.0);
  p = swimmer();
  p[2].speed_m_s = 0.5 * kStoppedSpeedMS;  // stopped
  EXPECT_EQ(score_coupling(p).fitness, 0.0);
  p[2].speed_m_s = -0.05;  // backwards
  EXPECT_EQ(score_coupling(p).fitness, 0.0);
  // Speed falling with drive: fit_adjust at its floor, fitness still positive.
  p = swimmer();
  p[1].speed_m_s = p[2].speed_m_s = 0.05;
  EXPECT_EQ(score_coupling(p).fit_adjust, kFitnessFloor);
  EXPECT_GT(score_coupling(p).fitness, 0.0);
}

TEST(SceneFitness, FeedbackFactorsFollowTheirFormulas) {
  auto s = score_feedback(1.2, 0.0, 0.1, 0.1);
  EXPECT_EQ(s.fit_progress, 1.0);
  EXPECT_EQ(s.fit_heading, 1.0);
  EXPECT_EQ(s.fit_speed, 1.0);
  EXPECT_EQ(s.fitness, 1.0);
  s = score_feedback(0.5, std::numbers::pi / 3.0, 0.12, 0.1);
  EXPECT_DOUBLE_EQ(s.fit_progress, ramp(0.5, 1.0));
  EXPECT_NEAR(s.fit_heading, 0.5, 1e-12);
  EXPECT_NEAR(s.fit_speed, 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(s.fitness, s.fit_progress * s.fit_heading * s.fit_speed);
  // Turned perpendicular (the no-feedback failure of paper section 3.3) or around: the floor.
  EXPECT_EQ(score_feedback(0.1, std::numbers::pi / 2.0, 0.1, 0.1).fit_heading, kFitnessFloor);
  EXPECT_EQ(score_feedback(0.1, std::numbers::pi, 0.1, 0.1).fit_heading, kFitnessFloor);
  // Pushed back (negative progress) or twice as fast without the barrier: floors.
  EXPECT_EQ(score_feedback(-0.3, 0.0, 0.1, 0.1).fit_progress, kFitnessFloor);
  EXPECT_EQ(score_feedback(1.0, 0.0, 0.2, 0.1).fit_speed, kFitnessFloor);
}

}  // namespace
}  // namespace animat::scenes::fitness
