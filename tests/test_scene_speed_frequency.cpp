// The closed-loop side of docs/reproduction.md "Speed and frequency": along a wave of one body
// length (drive.extra chosen per drive.global so the wave is 1.00 body length; the CPG has no
// feedback, so the wave is the same for every muscle set) the shipped muscles swim slower as the
// CPG beats faster, and scenes/lamprey_swim_stiff.toml swims faster. Full 10 s runs (speed
// measured over 5-10 s, as in the tables), three drives per scene.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/scene.hpp"
#include "paths.hpp"

using namespace animat;
using namespace animat::scenes;

namespace {

struct Point {
  double frequency_hz, wave_bl, speed_m_s;
};

Point swim(const std::string& scene_file, const std::string& global, const std::string& extra) {
  // No trace is written; a coarse sample interval keeps the locomotion tracker cheap.
  Experiment e(load_scene(test::shipped_scene(scene_file),
                          {"drive.global=" + global, "drive.extra=" + extra, "simulation.sample_interval_s=0.01"}));
  const ExperimentResult r = e.run();
  EXPECT_FALSE(r.diverged) << r.divergence_reason;
  EXPECT_TRUE(r.locomotion.has_value());
  const double lag = r.oscillation.phase_lag_per_segment;
  return {r.oscillation.frequency_hz, lag > 0 ? 1.0 / (lag * e.scene().cpg.segments) : std::nan(""),
          r.locomotion ? r.locomotion->speed_m_s : std::nan("")};
}

// drive.global 0.3, 0.4, 0.5 with the extra that gives one body length (the table's 0.324,
// 0.46, 0.541): 3.48, 4.05, 4.52 Hz.
const std::vector<std::pair<std::string, std::string>> kOneBodyLength{
    {"0.3", "0.324"}, {"0.4", "0.46"}, {"0.5", "0.541"}};

}  // namespace

TEST(SpeedFrequency, AlongOneBodyLengthShippedSlowsAndStiffSpeedsUp) {
  std::vector<Point> ship, stiff;
  for (const auto& [g, e] : kOneBodyLength) {
    ship.push_back(swim("lamprey_swim.toml", g, e));
    stiff.push_back(swim("lamprey_swim_stiff.toml", g, e));
  }
  for (std::size_t i = 0; i < ship.size(); ++i) {
    // The wave is one body length to within 1 % (0.996-1.000 measured) and the same CPG drives both.
    EXPECT_NEAR(ship[i].wave_bl, 1.0, 0.01);
    EXPECT_EQ(ship[i].frequency_hz, stiff[i].frequency_hz);
    if (i == 0) continue;
    EXPECT_GT(ship[i].frequency_hz, ship[i - 1].frequency_hz);
    // Measured: shipped 0.1669, 0.1307, 0.1068 m/s; stiff 0.3880, 0.4248, 0.4994 m/s.
    EXPECT_LT(ship[i].speed_m_s, ship[i - 1].speed_m_s) << "shipped, drive.global " << kOneBodyLength[i].first;
    EXPECT_GT(stiff[i].speed_m_s, stiff[i - 1].speed_m_s) << "stiff, drive.global " << kOneBodyLength[i].first;
  }
}

// The stiff set's speeds at the three checked drives stay in the paper's "0.# to 0.## m/s", head
// first (measured 0.384, 0.242, 0.361 m/s).
TEST(SpeedFrequency, StiffSetSpeedsAtTheCheckedDrivesAreInThePapersRange) {
  for (const auto& [g, e] :
       std::vector<std::pair<std::string, std::string>>{{"0.4", "0.3"}, {"0.8", "0.3"}, {"0.25", "0.2"}}) {
    const Point p = swim("lamprey_swim_stiff.toml", g, e);
    EXPECT_GT(p.speed_m_s, 0.01) << g << " + " << e;
    EXPECT_LT(p.speed_m_s, 1.0) << g << " + " << e;
  }
}
