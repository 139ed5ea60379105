// The closed loop: Ekeberg's CPG driving the lamprey body in water, on both backends.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <thread>

#include "animat/scenes/compare.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/summary.hpp"
#include "paths.hpp"

namespace animat::scenes {
namespace {

Scene swim(std::vector<std::string> overrides = {}) {
  // No trace rows are needed here; a coarse sample interval keeps the locomotion tracker cheap.
  overrides.insert(overrides.begin(), "simulation.sample_interval_s=0.01");
  return load_scene(test::source_dir() / "scenes" / "lamprey_swim.toml", overrides);
}

ExperimentResult run(const Scene& scene) {
  Experiment e(scene);
  return e.run();
}

double speed(const ExperimentResult& r) {
  EXPECT_TRUE(r.locomotion.has_value());
  return r.locomotion ? r.locomotion->speed_m_s : std::nan("");
}

TEST(ClosedLoop, EkebergControllerSwimsForwardHeadFirst) {
  Scene scene = swim();
  Experiment e(scene);
  const ExperimentResult r = e.run();
  ASSERT_FALSE(r.diverged) << r.divergence_reason;
  ASSERT_TRUE(r.oscillation.oscillating) << r.oscillation.reason;
  ASSERT_TRUE(r.locomotion.has_value());
  // docs/reproduction.md measured 0.075 m/s at drive 0.4 + 0.3; "forward" means towards +x, where the
  // head points at t = 0, and faster than drifting (> 1 cm/s).
  EXPECT_GT(r.locomotion->speed_m_s, 0.01);
  EXPECT_GT(r.locomotion->com_end_x_m - r.locomotion->com_start_x_m, 0.05);
  const auto& head = e.mechanics()->link_pose(0);
  const auto& tail = e.mechanics()->link_pose(9);
  EXPECT_GT(head.x_m, tail.x_m) << "the head leads";
  // A straight swimmer on symmetric drive keeps its heading to within a few degrees.
  EXPECT_LT(std::abs(r.locomotion->heading_change_rad), 0.15);
  // The tail swings wider than the head (the wave grows towards the tail).
  EXPECT_GT(r.locomotion->tail_amplitude_m, r.locomotion->head_amplitude_m);
}

// The closed-loop scenes step at 1 ms (lamprey_swim.toml). Forward Euler is first order, so
// halving the step from there should move the figures by about a third of what it moves them
// from 1 ms to 0.25 ms; the 1 ms run has to be within 1 % in speed and 0.2 % in frequency of
// the 0.25 ms one (measured: 0.45 % and 0.04 %).
TEST(ClosedLoop, SwimIsConvergedAtTheSceneTimeStep) {
  const Scene scene = swim();
  ASSERT_EQ(scene.simulation.dt_s, 0.001);
  const ExperimentResult coarse = run(scene);
  const ExperimentResult half = run(swim({"simulation.dt_s=0.0005"}));
  const ExperimentResult fine = run(swim({"simulation.dt_s=0.00025"}));
  for (const auto* r : {&coarse, &half, &fine}) ASSERT_FALSE(r->diverged) << r->divergence_reason;
  const double v1 = speed(coarse), v05 = speed(half), v025 = speed(fine);
  EXPECT_LT(std::abs(v1 - v025) / v025, 0.01) << v1 << " vs " << v025;
  EXPECT_LT(std::abs(coarse.oscillation.frequency_hz - fine.oscillation.frequency_hz) / fine.oscillation.frequency_hz,
            0.002);
  // The error shrinks with the step: 0.5 ms lies between 1 ms and 0.25 ms, closer to 0.25 ms.
  EXPECT_LT(std::abs(v05 - v025), std::abs(v1 - v025));
}

TEST(ClosedLoop, SpeedRisesWithGlobalDriveOverARange) {
  // At a fixed extra drive of 0.3 the speed rises with the global drive from 0.5 to 0.7
  // (measured 0.072 → 0.098 m/s; docs/reproduction.md: 0.075 m/s at 0.4, 0.095 m/s at 0.8). Outside
  // that range it does not: below 0.5 the extra drive is large relative to the global drive, the
  // wave shortens towards one body length and the body swims faster (0.156 m/s at 0.3); at 0.8
  // it levels off (0.095 m/s) and above ~0.85 the segmental pattern breaks down (Ekeberg 1993).
  // docs/reproduction.md has the whole sweep.
  double previous = -1.0;
  for (double global : {0.5, 0.55, 0.6, 0.65, 0.7}) {
    const double v = speed(run(swim({"drive.global=" + std::to_string(global)})));
    EXPECT_GT(v, previous) << "drive.global = " << global;
    previous = v;
  }
}

TEST(ClosedLoop, MoreExtraRostralDriveShortensTheBodyWave) {
  const Scene low_scene = swim({"drive.extra=0.1"}), high_scene = swim({"drive.extra=0.5"});
  const Summary low = summarise(low_scene, run(low_scene));
  const Summary high = summarise(high_scene, run(high_scene));
  ASSERT_TRUE(low.wavelength_body_lengths && high.wavelength_body_lengths);
  const double lambda_low = *low.wavelength_body_lengths;
  const double lambda_high = *high.wavelength_body_lengths;
  EXPECT_LT(lambda_high, 0.75 * lambda_low) << lambda_low << " → " << lambda_high << " body lengths";
}

TEST(ClosedLoop, AsymmetricDriveTurnsTowardsTheMoreExcitedSide) {
  const auto left = run(swim({"drive.asymmetry=0.05"}));
  const auto right = run(swim({"drive.asymmetry=-0.05"}));
  const auto straight = run(swim());
  ASSERT_TRUE(left.locomotion && right.locomotion && straight.locomotion);
  // Left more excited → turns left (heading increases, counter-clockwise), and vice versa, by
  // clearly more than the straight swimmer's drift.
  EXPECT_GT(left.locomotion->heading_change_rad, 0.2);
  EXPECT_LT(right.locomotion->heading_change_rad, -0.2);
  EXPECT_GT(left.locomotion->heading_change_rad, std::abs(straight.locomotion->heading_change_rad) + 0.1);
}

TEST(ClosedLoop, OdeMatchesTheReferenceMechanicsOverTenSeconds) {
  const BackendComparison c = compare_backends(swim());
  ASSERT_FALSE(c.ode.diverged || c.reference.diverged);
  EXPECT_LT(c.speed_rel_diff, 0.02);
  EXPECT_LT(c.joint_angle_rms_diff_rad, 0.02);
  EXPECT_LT(c.head_path_max_dev_mm, 1.0);
  EXPECT_EQ(c.samples_compared, 1001);
}

// FNV-1a over every sampled trace row: a fingerprint of the whole run.
std::uint64_t fingerprint(const Scene& scene) {
  Experiment e(scene);
  std::vector<double> row;
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&] {
    e.sample(row);
    for (double v : row) {
      unsigned char b[sizeof v];
      std::memcpy(b, &v, sizeof v);
      for (unsigned char x : b) h = (h ^ x) * 1099511628211ULL;
    }
  };
  e.start();
  mix();
  while (e.advance())
    if (e.step_index() % e.steps_per_sample() == 0) mix();
  return h;
}

TEST(ClosedLoop, BitIdenticalAloneOrOnTwoThreadsAtOnce) {
  for (const char* backend : {"ode", "reference"}) {
    Scene scene = swim({std::string("mechanics.backend=") + backend, "analysis.settle_s=2", "simulation.duration_s=4"});
    const std::uint64_t alone = fingerprint(scene);
    std::uint64_t a = 0, b = 0;
    std::thread ta([&] { a = fingerprint(scene); });
    std::thread tb([&] { b = fingerprint(scene); });
    ta.join();
    tb.join();
    EXPECT_EQ(a, alone) << backend;
    EXPECT_EQ(b, alone) << backend;
  }
}

TEST(ClosedLoop, CompareRefusesANeuralOnlyScene) {
  const Scene neural_only = load_scene(test::source_dir() / "scenes" / "ekeberg_chain.toml");
  EXPECT_THROW(compare_backends(neural_only), SceneError);
}

TEST(ClosedLoop, TraceHasPosesJointsAndBodyHeader) {
  Experiment e(swim({"simulation.duration_s=3", "analysis.settle_s=1"}));
  const auto cols = e.trace_columns();
  EXPECT_EQ(cols.size(), 1u + 200u + 30u + 9u);
  EXPECT_EQ(cols[201], "link00_x_m");
  EXPECT_EQ(cols.back(), "joint08_rad");
  const TraceHeader h = e.trace_header();
  EXPECT_EQ(h.backend, "ode");
  EXPECT_EQ(h.medium, "water");
  ASSERT_EQ(h.links.size(), 10u);
  EXPECT_DOUBLE_EQ(h.links[0].width_m, 0.020);
  EXPECT_DOUBLE_EQ(h.links[9].width_m, 0.0017);
}

TEST(ClosedLoop, BadBodyKeysNameTheKey) {
  const auto p = test::source_dir() / "scenes" / "lamprey_swim.toml";
  auto message = [&](const std::string& set) {
    try {
      load_scene(p, {set});
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message("body.trunk.widths_m=[0.02, 0.02]").find("body.trunk.widths_m"), std::string::npos);
  EXPECT_NE(message("muscle.trunk.alpha=-1").find("muscle.trunk.alpha"), std::string::npos);
  EXPECT_NE(message("medium.kind=lava").find("medium.kind"), std::string::npos);
  EXPECT_NE(message("mechanics.backend=bullet").find("mechanics.backend"), std::string::npos);
  EXPECT_NE(message("medium.ground.mu=nan").find("medium.ground.mu"), std::string::npos);
  EXPECT_NE(message("wiring.first_segment=95").find("wiring.first_segment"), std::string::npos);
}

}  // namespace
}  // namespace animat::scenes
