// The reproduced behaviours of docs/reproduction.md on the full-length runs of the shipped scenes
// (CTest label "long": `tools/scripts/animat test-long`, or ctest -L long). Each expectation is the
// paper's or the reconstruction's (docs/reproduction.md); each tolerance says where it comes from. None was widened to
// pass: where our figures differ from the reference, docs/reproduction.md reports the difference.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/sweep.hpp"
#include "paths.hpp"

using namespace animat;

namespace {

scenes::Scene shipped(const char* name, const std::vector<std::string>& sets = {}) {
  return scenes::load_scene(test::source_dir() / "scenes" / name, sets);
}

std::vector<scenes::SweepPoint> sweep(const scenes::Scene& base, const std::string& vary) {
  return scenes::run_sweep(base, {scenes::parse_sweep_axis(vary, base)}, 2);
}

scenes::ExperimentResult run(scenes::Scene scene) {
  scenes::Experiment exp(std::move(scene));
  return exp.run();
}

// docs/reproduction.md gives its check values to two significant digits: 3.5 Hz stands for [3.45, 3.55).
// Our frequency is the mean over ≥ 15 cycles, exact to a few mHz, so the tolerance is the
// rounding half-width plus 0.01 Hz.
constexpr double kFrequencyTol_Hz = 0.06;

// Lags: docs/reproduction.md rounds to 0.01 % (±0.005 %) and says neither which segments its mean covers
// nor how it timed the bursts. Averaging segments 6-95 or 21-80 instead of our 11-90 moves the
// mean lag at 0.4 + 0.3 by 0.018 % (measured); twice that plus the rounding is 0.04 %.
constexpr double kLagTol = 0.0004;  // fraction of a cycle per segment

// Speeds: docs/reproduction.md's check values have two digits (0.075 = [0.0745, 0.0755), ±0.7 %) and no
// stated averaging window. The speed is still creeping up after 5 s: averaged from 4 s it is
// 1.0 % lower than from 5 s, from 10 s (of 20) 0.76 % higher (re-measured at 0.4 + 0.3, at both
// 0.5 and 1 ms). ±3 % was set from an earlier, wrong 2.3 % for the first; it was not widened.
constexpr double kSpeedRelTol = 0.03;

}  // namespace

// Ekeberg 1993 / 10: one isolated segment, left/right antiphase, 1.65 Hz at drive 0.2 rising
// monotonically to 5.5 Hz at 1.0.
TEST(LongReproduction, SegmentFrequencyRisesWithDrive) {
  const auto p = sweep(shipped("ekeberg_segment.toml"), "drive.global=0.2,0.4,0.6,1.0");
  const double expected[] = {1.65, 3.2, 4.0, 5.5};
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(p[i].oscillating) << p[i].values[0];
    EXPECT_NEAR(p[i].frequency_hz, expected[i], kFrequencyTol_Hz) << "drive " << p[i].values[0];
    EXPECT_NEAR(p[i].lr_phase, 0.5, 0.01) << "drive " << p[i].values[0];  // antiphase
    if (i > 0) {
      EXPECT_GT(p[i].frequency_hz, p[i - 1].frequency_hz);
    }
  }
}

// paper §2 / 10: more extra rostral drive gives a larger lag (a shorter wave) and a higher
// frequency; at drive 0.4 the lags are 0.32, 0.76, 1.24 % at 3.5, 3.8, 4.2 Hz, and 0.8 + 0.3
// gives 5.25 Hz and 0.59 %. Without extra drive the chain is synchronous.
TEST(LongReproduction, ChainExtraDriveSetsTheLag) {
  const auto base = shipped("ekeberg_chain.toml");
  const auto p = sweep(base, "drive.extra=0,0.1,0.3,0.6");
  ASSERT_EQ(p.size(), 4u);
  for (const auto& x : p) ASSERT_TRUE(x.oscillating) << x.values[0];
  EXPECT_NEAR(p[0].phase_lag_per_segment, 0.0, 1e-6);
  EXPECT_NEAR(p[0].frequency_hz, 3.24, kFrequencyTol_Hz);
  const double lag[] = {0.0032, 0.0076, 0.0124}, freq[] = {3.5, 3.8, 4.2};
  for (size_t i = 1; i < 4; ++i) {
    EXPECT_NEAR(p[i].phase_lag_per_segment, lag[i - 1], kLagTol) << "extra " << p[i].values[0];
    EXPECT_NEAR(p[i].frequency_hz, freq[i - 1], kFrequencyTol_Hz) << "extra " << p[i].values[0];
    EXPECT_GT(p[i].phase_lag_per_segment, p[i - 1].phase_lag_per_segment);
    EXPECT_GT(p[i].frequency_hz, p[i - 1].frequency_hz);
  }
  const auto fast = run(shipped("ekeberg_chain.toml", {"drive.global=0.8", "drive.extra=0.3"}));
  EXPECT_NEAR(fast.oscillation.frequency_hz, 5.25, kFrequencyTol_Hz);
  EXPECT_NEAR(fast.oscillation.phase_lag_per_segment, 0.0059, kLagTol);
}

// Closed loop (paper §2): more extra drive shortens the body wave, and from a wave of
// about 1.8 body lengths down to 0.8 the lamprey swims faster the shorter its wave.
TEST(LongReproduction, ClosedLoopMoreExtraShortensTheWaveAndSpeedsUp) {
  const auto p = sweep(shipped("lamprey_swim.toml"), "drive.extra=0.2:0.6:0.1");
  ASSERT_EQ(p.size(), 5u);
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(p[i].oscillating && p[i].wavelength_body_lengths && p[i].speed_m_s) << p[i].values[0];
    EXPECT_FALSE(p[i].diverged);
    if (i == 0) continue;
    EXPECT_GT(p[i].phase_lag_per_segment, p[i - 1].phase_lag_per_segment) << p[i].values[0];
    EXPECT_LT(*p[i].wavelength_body_lengths, *p[i - 1].wavelength_body_lengths) << p[i].values[0];
    EXPECT_GT(*p[i].speed_m_s, *p[i - 1].speed_m_s) << p[i].values[0];
  }
  // The end points: paper §2's "about one body length" lies inside the range.
  EXPECT_GT(*p.front().wavelength_body_lengths, 1.5);
  EXPECT_LT(*p.back().wavelength_body_lengths, 0.9);
}

// Closed loop: the speed rises with the global drive over a range. At extra 0.3 it does
// from 0.5 to 0.7 (below 0.5 the fixed extra is a larger share of the drive, the lag grows and
// the speed is higher still; docs/reproduction.md §4 shows the whole curve).
TEST(LongReproduction, ClosedLoopSpeedRisesWithGlobalDriveFrom05To07) {
  const auto p = sweep(shipped("lamprey_swim.toml"), "drive.global=0.5:0.7:0.1");
  ASSERT_EQ(p.size(), 3u);
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(p[i].speed_m_s && p[i].oscillating) << p[i].values[0];
    EXPECT_GT(*p[i].speed_m_s, 0.0) << "head first";
    if (i > 0) {
      EXPECT_GT(*p[i].speed_m_s, *p[i - 1].speed_m_s) << p[i].values[0];
      EXPECT_GT(p[i].frequency_hz, p[i - 1].frequency_hz) << p[i].values[0];
    }
  }
}

// docs/reproduction.md: steady speeds 0.075 m/s (0.4 + 0.3), 0.095 (0.8 + 0.3), 0.15 (0.25 + 0.2).
TEST(LongReproduction, ClosedLoopSpeedsMatchModelSection10) {
  struct Case {
    const char* global;
    const char* extra;
    double speed_m_s;
  };
  for (const Case c : {Case{"0.4", "0.3", 0.075}, Case{"0.8", "0.3", 0.095}, Case{"0.25", "0.2", 0.15}}) {
    const auto r = run(
        shipped("lamprey_swim.toml", {std::string("drive.global=") + c.global, std::string("drive.extra=") + c.extra}));
    ASSERT_TRUE(r.locomotion.has_value());
    EXPECT_FALSE(r.diverged);
    EXPECT_NEAR(r.locomotion->speed_m_s, c.speed_m_s, kSpeedRelTol * c.speed_m_s) << c.global << " + " << c.extra;
  }
}

// ODE against the reference mechanics on the lamprey swim: speeds within 2 %.
TEST(LongReproduction, OdeAndReferenceSwimAtTheSameSpeed) {
  const auto ode = run(shipped("lamprey_swim.toml", {"mechanics.backend=ode"}));
  const auto ref = run(shipped("lamprey_swim.toml", {"mechanics.backend=reference"}));
  ASSERT_TRUE(ode.locomotion && ref.locomotion);
  EXPECT_NEAR(ode.locomotion->speed_m_s, ref.locomotion->speed_m_s, 0.02 * ref.locomotion->speed_m_s);
}

// paper §2: asymmetric drive turns the body towards the more excited side (asymmetry > 0 is
// added on the left; heading > 0 is a left turn). Symmetric drive keeps the heading within
// 0.05 rad (measured 0.019); 0.05 of asymmetry turns it by about 0.45 rad in 10 s, each way.
TEST(LongReproduction, AsymmetricDriveTurnsTowardsTheExcitedSide) {
  const auto p = sweep(shipped("lamprey_swim.toml"), "drive.asymmetry=-0.05,0,0.05");
  ASSERT_EQ(p.size(), 3u);
  for (const auto& x : p) ASSERT_TRUE(x.heading_change_rad) << x.values[0];
  EXPECT_LT(*p[0].heading_change_rad, -0.3);
  EXPECT_LT(std::abs(*p[1].heading_change_rad), 0.05);
  EXPECT_GT(*p[2].heading_change_rad, 0.3);
}

// paper §3.3: without feedback the lamprey does not cross a band flowing faster than it swims,
// it turns until it swims perpendicular to its initial heading. Our 21 %-faster band does that;
// with the edge cells of speed_barrier_feedback.toml the body crosses (it also swims 2.4× faster
// in still water, which docs/reproduction.md §7 reports as the larger part of the story).
TEST(LongReproduction, SpeedBarrier) {
  const auto plain = shipped("speed_barrier.toml");
  const double far_edge_m = plain.medium.water.counter_flow.x_start_m + plain.medium.water.counter_flow.width_m;
  const auto without = run(plain);
  ASSERT_TRUE(without.locomotion && !without.diverged);
  EXPECT_LT(without.locomotion->com_end_x_m, far_edge_m);
  EXPECT_GT(std::abs(without.locomotion->heading_change_rad), 1.2);  // perpendicular is π/2 = 1.57

  const auto with = run(shipped("speed_barrier_feedback.toml"));
  ASSERT_TRUE(with.locomotion && !with.diverged);
  EXPECT_GT(with.locomotion->com_end_x_m, far_edge_m + 1.0);  // well past: > 1 m beyond the band
  EXPECT_LT(std::abs(with.locomotion->heading_change_rad), 0.2);
}
