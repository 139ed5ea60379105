// The readings of docs/reproduction.md "Speed and frequency" (study.hpp) on inputs whose answer is
// known: a hand-written sweep.csv for the speed along a wave, and a synthetic trace whose MN
// outputs are the half-wave rectified sine of a prescribed wave for the MN shape.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "animat/tools/plot.hpp"
#include "animat/tools/study.hpp"
#include "paths.hpp"
#include "synthetic_trace.hpp"

using namespace animat::tools;

namespace {

const char* kSweep =
    "drive.global,drive.extra,oscillating,frequency_hz,lr_phase,phase_lag_per_segment,wavelength_body_lengths,speed_m_"
    "s,heading_change_rad,diverged\n"
    // global 0.3: the wave crosses 1.0 between extra 0.2 (1.2) and 0.4 (0.8): u = 0.5
    "0.3,0.2,1,3.0,0.5,0.01,1.2,0.10,0,0\n"
    "0.3,0.4,1,3.4,0.5,0.01,0.8,0.20,0,0\n"
    // global 0.4: a diverged point and one without a wave are skipped; 1.0 is met at extra 0.3
    "0.4,0.1,1,3.5,0.5,0.01,1.5,,0,1\n"
    "0.4,0.2,1,3.6,0.5,0.01,,0.05,0,0\n"
    "0.4,0.3,1,4.0,0.5,0.01,1.0,0.30,0,0\n"
    "0.4,0.5,1,4.4,0.5,0.01,0.9,0.25,0,0\n"
    // global 0.5: never reaches 1.0 — left out
    "0.5,0.3,1,4.5,0.5,0.01,1.4,0.30,0,0\n"
    "0.5,0.5,1,4.6,0.5,0.01,1.2,0.28,0,0\n";

struct StudyTest : ::testing::Test {
  std::filesystem::path dir = animat::test::scratch_dir("plot_study");
};

}  // namespace

TEST_F(StudyTest, SpeedAlongWaveInterpolatesInExtraAndSkipsWhatHasNoWave) {
  const auto csv = dir / "sweep.csv";
  std::ofstream(csv) << kSweep;
  const auto pts = speed_along_wave(csv, 1.0);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_DOUBLE_EQ(pts[0].global, 0.3);
  EXPECT_NEAR(pts[0].extra, 0.3, 1e-12);
  EXPECT_NEAR(pts[0].frequency_hz, 3.2, 1e-12);
  EXPECT_NEAR(pts[0].speed_m_s, 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(pts[1].global, 0.4);
  EXPECT_NEAR(pts[1].extra, 0.3, 1e-12);
  EXPECT_NEAR(pts[1].speed_m_s, 0.30, 1e-12);
  EXPECT_EQ(longest_rising_run(pts), 2);
  EXPECT_EQ(longest_rising_run({}), 0);
  // At 1.3 body lengths only global 0.5 brackets it (1.4 → 1.2 at u = 0.5); 0.4 would only
  // through its diverged point (1.5).
  const auto at13 = speed_along_wave(csv, 1.3);
  ASSERT_EQ(at13.size(), 1u);
  EXPECT_DOUBLE_EQ(at13.back().global, 0.5);
  EXPECT_NEAR(at13.back().speed_m_s, 0.29, 1e-12);
}

TEST_F(StudyTest, SpeedVsFrequencyPlotAndBadSweepErrors) {
  const auto csv = dir / "sweep.csv";
  std::ofstream(csv) << kSweep;
  plot_speed_vs_frequency(csv, {1.0, 1.3}, dir / "f.svg");
  std::ifstream in(dir / "f.svg");
  std::stringstream s;
  s << in.rdbuf();
  for (const char* label : {"frequency (Hz)", "speed (m/s)", "wave 1 body lengths", "wave 1.3 body lengths"})
    EXPECT_NE(s.str().find(std::string(">") + label + "</text>"), std::string::npos) << label;
  EXPECT_THROW(plot_speed_vs_frequency(csv, {3.0}, dir / "none.svg"), PlotError);
  EXPECT_FALSE(std::filesystem::exists(dir / "none.svg"));
  const auto bad = dir / "bad.csv";
  std::ofstream(bad) << "drive.global,speed_m_s\n0.3,0.1\n";
  try {
    speed_along_wave(bad, 1.0);
    FAIL() << "no error";
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("drive.extra"), std::string::npos) << e.what();
  }
  EXPECT_THROW(speed_along_wave(csv, 0.0), StudyError);
}

// The synthetic MN outputs are max(0, ±sin): the prescribed wave of amplitude 1, whose shape is
// peak 1, duty 0.5, mean 1/π, fundamental 1, sum 2/π (docs/reproduction.md).
TEST_F(StudyTest, MnShapeOfAPrescribedWave) {
  animat::test::SyntheticTraceSpec spec;
  spec.duration_s = 4.0;
  spec.sample_interval_s = 0.001;
  animat::test::write_synthetic_trace(dir / "trace.csv", spec);
  std::ofstream(dir / "metrics.json") << R"({"frequency_hz": 2.0, "speed_m_s": 0.15, "tail_amplitude_m": 0.04,
    "drive": {"global": 0.4, "extra": 0.3}, "analysis": {"settle_s": 1.0}})";
  const MnShape m = mn_shape(dir);
  EXPECT_EQ(m.drive, "0.4+0.3");
  EXPECT_NEAR(m.peak, 1.0, 1e-4);
  EXPECT_NEAR(m.duty, 0.5, 0.01);
  EXPECT_NEAR(m.mean, 1.0 / std::numbers::pi, 1e-3);
  EXPECT_NEAR(m.fund, 1.0, 1e-3);
  EXPECT_NEAR(m.sum, 2.0 / std::numbers::pi, 2e-3);
  EXPECT_GT(m.peak_phi_rad, 0.0);
  ASSERT_TRUE(m.speed_m_s.has_value());
  EXPECT_DOUBLE_EQ(*m.speed_m_s, 0.15);
  std::filesystem::remove(dir / "metrics.json");
  EXPECT_THROW(mn_shape(dir), StudyError);
}
