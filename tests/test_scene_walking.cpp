// The salamander's walking: gait analysis on synthetic stance sequences, the walking fitness on
// hand-made speeds, the foot-state rule through the controller, the walking scene keys, and the
// shipped hand-picked walking controller on the ground.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/gait.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/salamander.hpp"
#include "animat/scenes/scene.hpp"
#include "paths.hpp"

using namespace animat;
using scenes::GaitSamples;

namespace {

// A stance sequence: limb k is on the ground while the cycle phase (t·f − offset[k]) mod 1 < duty.
GaitSamples synthetic(std::array<double, 4> offset, std::array<bool, 4> moving, double duty = 0.6, double f = 2.0,
                      double seconds = 4.0, double dt = 0.005) {
  GaitSamples g;
  g.sample_interval_s = dt;
  const int n = static_cast<int>(seconds / dt);
  for (int i = 0; i < n; ++i) {
    std::array<bool, 4> row{};
    for (std::size_t k = 0; k < 4; ++k) {
      double ph = std::fmod(i * dt * f - offset[k] + 10.0, 1.0);
      row[k] = moving[k] ? ph < duty : true;
    }
    g.stance.push_back(row);
  }
  return g;
}

// The shipped evolved walker (scenes/genomes/README.md).
const char* const kShippedWalker = "genomes/walking_table1_run08.toml";
const char* const kShippedWalkerGenome = "genomes/walking_table1_run08.best.json";
// The demo's walker, a trot (scenes/genomes/README.md; docs/reproduction.md §7b).
const char* const kDemoWalker = "genomes/walker.toml";
const char* const kDemoWalkerGenome = "genomes/walker.best.json";
const char* const kDemoWalkerSwim = "genomes/walker_swim.toml";

}  // namespace

TEST(Gait, TrotIsLeftRightAndForeHindAntiphase) {
  // Fore-left with hind-right, fore-right with hind-left.
  const auto m = scenes::analyse_gait(synthetic({0.0, 0.5, 0.5, 0.0}, {true, true, true, true}));
  EXPECT_EQ(m.limbs_used, 4);
  EXPECT_NEAR(*m.fore_left_right_phase, 0.5, 0.01);
  EXPECT_NEAR(*m.hind_left_right_phase, 0.5, 0.01);
  EXPECT_NEAR(*m.fore_hind_phase, 0.5, 0.01);
  EXPECT_EQ(m.fore_hind, "antiphase");
  EXPECT_NEAR(*m.stride_frequency_hz, 2.0, 0.01);
  for (const auto& l : m.limbs) EXPECT_NEAR(l.duty_factor, 0.6, 0.01);
}

TEST(Gait, PaceIsForeHindInPhase) {
  // Ipsilateral limbs together.
  const auto m = scenes::analyse_gait(synthetic({0.0, 0.5, 0.0, 0.5}, {true, true, true, true}, 0.5, 1.5));
  EXPECT_NEAR(*m.fore_left_right_phase, 0.5, 0.01);
  EXPECT_NEAR(std::min(*m.fore_hind_phase, 1.0 - *m.fore_hind_phase), 0.0, 0.01);
  EXPECT_EQ(m.fore_hind, "in phase");
  EXPECT_NEAR(*m.stride_frequency_hz, 1.5, 0.01);
}

TEST(Gait, BetweenAndHindlimbsOnly) {
  const auto between = scenes::analyse_gait(synthetic({0.0, 0.5, 0.25, 0.75}, {true, true, true, true}));
  EXPECT_EQ(between.fore_hind, "between");
  EXPECT_NEAR(*between.fore_hind_phase, 0.25, 0.01);
  // Forelimbs never lifted (always on the ground): they are not used.
  const auto hind = scenes::analyse_gait(synthetic({0.0, 0.0, 0.0, 0.5}, {false, false, true, true}));
  EXPECT_EQ(hind.limbs_used, 2);
  EXPECT_FALSE(hind.limbs[0].used);
  EXPECT_FALSE(hind.limbs[1].used);
  EXPECT_EQ(hind.limbs[0].duty_factor, 1.0);
  EXPECT_FALSE(hind.fore_left_right_phase);
  EXPECT_NEAR(*hind.hind_left_right_phase, 0.5, 0.01);
  EXPECT_EQ(hind.fore_hind, "n/a");
}

TEST(Gait, TrunkWithIpsilateralFlexor) {
  auto g = synthetic({0.0, 0.5, 0.5, 0.0}, {true, true, true, true});
  for (std::size_t i = 0; i < g.stance.size(); ++i) {
    const double s = std::sin(0.1 * static_cast<double>(i));
    g.fore_flexor_lr.push_back(s);
    g.anterior_trunk_lr.push_back(0.5 * s + 0.1);
  }
  EXPECT_TRUE(scenes::analyse_gait(g).anterior_trunk_with_ipsilateral_flexor);
  for (auto& v : g.anterior_trunk_lr) v = -v;
  EXPECT_FALSE(scenes::analyse_gait(g).anterior_trunk_with_ipsilateral_flexor);
}

TEST(Gait, TrotNeedsFourLimbsAndAntiphaseWithinItsTolerances) {
  EXPECT_TRUE(scenes::analyse_gait(synthetic({0.0, 0.5, 0.5, 0.0}, {true, true, true, true})).trot);
  EXPECT_TRUE(scenes::analyse_gait(synthetic({0.0, 0.5, 0.4, 0.9}, {true, true, true, true})).trot);
  // Fore-hind 0.3: outside 0.5 ± 0.15.
  EXPECT_FALSE(scenes::analyse_gait(synthetic({0.0, 0.5, 0.3, 0.8}, {true, true, true, true})).trot);
  // Pace (fore-hind in phase), bound (left and right together), two limbs.
  EXPECT_FALSE(scenes::analyse_gait(synthetic({0.0, 0.5, 0.0, 0.5}, {true, true, true, true})).trot);
  EXPECT_FALSE(scenes::analyse_gait(synthetic({0.0, 0.0, 0.5, 0.5}, {true, true, true, true})).trot);
  EXPECT_FALSE(scenes::analyse_gait(synthetic({0.0, 0.0, 0.0, 0.5}, {false, false, true, true})).trot);
}

namespace {
// Nine trunk joints bending as cos(2π(f·t − phase_j)) · amplitude_j, on the stance sequence's
// sampling (a trot at f = 2 Hz: fore-left touches down at t·f = 0, 1, 2, ...).
void add_trunk(GaitSamples& g, const std::vector<double>& phase, const std::vector<double>& amplitude, double f = 2.0) {
  for (std::size_t i = 0; i < g.stance.size(); ++i) {
    const double t = static_cast<double>(i) * g.sample_interval_s;
    std::vector<double> row;
    for (std::size_t j = 0; j < phase.size(); ++j)
      row.push_back(amplitude[j] * std::cos(2.0 * std::numbers::pi * (f * t - phase[j])));
    g.trunk_joint_angles.push_back(row);
  }
}
}  // namespace

TEST(Gait, TrunkWaveStandingAgainstTheGirdles) {
  // The anterior trunk bends left a quarter stride after the fore-left touchdown, the posterior
  // trunk in antiphase with it (a node between joints 3 and 4), with unequal amplitudes.
  auto g = synthetic({0.0, 0.5, 0.5, 0.0}, {true, true, true, true});
  add_trunk(g, {0.25, 0.25, 0.25, 0.25, 0.75, 0.75, 0.75, 0.75, 0.75}, {0.6, 0.5, 0.4, 0.1, 0.2, 0.3, 0.3, 0.2, 0.1});
  const auto m = scenes::analyse_gait(g);
  EXPECT_EQ(m.trunk_reference_limb, 0);
  ASSERT_EQ(m.trunk_joints.size(), 9u);
  for (std::size_t j = 0; j < 9; ++j) EXPECT_NEAR(m.trunk_joints[j].phase, j < 4 ? 0.25 : 0.75, 0.01) << j;
  EXPECT_NEAR(m.trunk_joints[0].amplitude_rad, 0.6, 0.01);
  EXPECT_NEAR(m.trunk_joints[8].amplitude_rad, 0.1, 0.01);
  ASSERT_TRUE(m.trunk_wave_coherence);
  EXPECT_NEAR(*m.trunk_wave_coherence, 1.0, 0.01);
  EXPECT_EQ(m.trunk_wave, "standing");
}

// The heading change is measured stride against stride: a body turning at 0.05 rad/s whose heading
// swings ±0.3 rad with each stride (the trunk's wave) changes by 0.05 rad/s times the time from
// the first whole stride to the last, whatever the swing; an instantaneous reading would be off
// by up to 0.6 rad. No heading samples, or fewer than three touchdowns: no value.
TEST(Gait, HeadingChangeIsStrideMeanAgainstStrideMean) {
  auto g = synthetic({0.0, 0.5, 0.5, 0.0}, {true, true, true, true});  // 2 Hz, 4 s
  for (std::size_t i = 0; i < g.stance.size(); ++i) {
    const double t = static_cast<double>(i) * g.sample_interval_s;
    g.body_heading_rad.push_back(0.05 * t + 0.3 * std::sin(2.0 * std::numbers::pi * (2.0 * t + 0.1)));
  }
  const auto m = scenes::analyse_gait(g);
  ASSERT_TRUE(m.heading_change_rad);
  // Fore-left starts in stance and touches down (swing to stance) at 0.5, 1.0, ..., 3.5 s: its
  // first whole stride is 0.5-1.0 s, its last 3.0-3.5 s.
  EXPECT_NEAR(*m.heading_change_rad, 0.05 * 2.5, 1e-9);
  EXPECT_FALSE(scenes::analyse_gait(synthetic({0.0, 0.5, 0.5, 0.0}, {true, true, true, true})).heading_change_rad);
  auto short_walk = synthetic({0.0, 0.5, 0.5, 0.0}, {true, true, true, true}, 0.6, 2.0, 0.9);
  short_walk.body_heading_rad.assign(short_walk.stance.size(), 0.0);
  EXPECT_FALSE(scenes::analyse_gait(short_walk).heading_change_rad);
  short_walk.body_heading_rad.pop_back();
  EXPECT_THROW(scenes::analyse_gait(short_walk), std::invalid_argument);
}

TEST(Gait, TrunkWaveTravelling) {
  // A wave travelling head to tail, one cycle along the nine joints (swimming's): phases j/9.
  auto g = synthetic({0.0, 0.5, 0.5, 0.0}, {true, true, true, true});
  std::vector<double> phase, amplitude(9, 0.3);
  for (int j = 0; j < 9; ++j) phase.push_back(j / 9.0);
  add_trunk(g, phase, amplitude);
  const auto m = scenes::analyse_gait(g);
  ASSERT_EQ(m.trunk_joints.size(), 9u);
  for (std::size_t j = 0; j < 9; ++j) EXPECT_NEAR(m.trunk_joints[j].phase, static_cast<double>(j) / 9.0, 0.01) << j;
  EXPECT_LT(*m.trunk_wave_coherence, 0.05);
  EXPECT_EQ(m.trunk_wave, "travelling");
  // A short lag (0.1 cycle over the trunk) is still nearly standing; 0.3 is not.
  for (double span : {0.1, 0.3}) {
    auto h = synthetic({0.0, 0.5, 0.5, 0.0}, {true, true, true, true});
    std::vector<double> p;
    for (int j = 0; j < 9; ++j) p.push_back(span * j / 8.0);
    add_trunk(h, p, amplitude);
    EXPECT_EQ(scenes::analyse_gait(h).trunk_wave, span < 0.2 ? "standing" : "travelling") << span;
  }
  // Referenced to the hindlimb when the forelimbs are not used.
  auto hind = synthetic({0.0, 0.0, 0.0, 0.5}, {false, false, true, true});
  add_trunk(hind, phase, amplitude);
  EXPECT_EQ(scenes::analyse_gait(hind).trunk_reference_limb, 2);
  // No limb used: no wave.
  auto none = synthetic({0.0, 0.0, 0.0, 0.0}, {false, false, false, false});
  add_trunk(none, phase, amplitude);
  const auto n = scenes::analyse_gait(none);
  EXPECT_EQ(n.trunk_wave, "n/a");
  EXPECT_TRUE(n.trunk_joints.empty());
}

TEST(Gait, WalkingOscillatorsOscillatingOrTonic) {
  auto g = synthetic({0.0, 0.5, 0.5, 0.0}, {true, true, true, true});
  // Anterior: a 3 Hz burst, right half a cycle after left. Posterior: tonic at 0.77.
  for (std::size_t i = 0; i < g.stance.size(); ++i) {
    const double t = static_cast<double>(i) * g.sample_interval_s;
    const double l = std::max(0.0, std::sin(2.0 * std::numbers::pi * 3.0 * t));
    const double r = std::max(0.0, -std::sin(2.0 * std::numbers::pi * 3.0 * t));
    g.walking_ein.push_back({l, r, 0.77, 0.77});
  }
  const auto m = scenes::analyse_gait(g);
  const auto& a = m.walking_oscillators[0];
  EXPECT_TRUE(a.oscillating);
  ASSERT_TRUE(a.frequency_hz && a.left_right_phase);
  EXPECT_NEAR(*a.frequency_hz, 3.0, 0.02);
  EXPECT_NEAR(*a.left_right_phase, 0.5, 0.01);
  const auto& p = m.walking_oscillators[1];
  EXPECT_FALSE(p.oscillating);
  EXPECT_NEAR(p.mean_output, 0.77, 1e-9);
  EXPECT_FALSE(p.frequency_hz);
  EXPECT_FALSE(m.oscillators_phase);

  // Both oscillating, the posterior's left and right together (locked in phase), a quarter cycle
  // after the anterior.
  for (std::size_t i = 0; i < g.stance.size(); ++i) {
    const double t = static_cast<double>(i) * g.sample_interval_s;
    const double q = std::max(0.0, std::sin(2.0 * std::numbers::pi * (3.0 * t - 0.25)));
    g.walking_ein[i][2] = q;
    g.walking_ein[i][3] = q;
  }
  const auto both = scenes::analyse_gait(g);
  ASSERT_TRUE(both.walking_oscillators[1].left_right_phase && both.oscillators_phase);
  EXPECT_NEAR(
      std::min(*both.walking_oscillators[1].left_right_phase, 1.0 - *both.walking_oscillators[1].left_right_phase), 0.0,
      0.01);
  EXPECT_NEAR(*both.oscillators_phase, 0.25, 0.01);
}

TEST(WalkingFitness, SpeedRangeCountsOnlyWhereSpeedRises) {
  EXPECT_DOUBLE_EQ(scenes::monotonic_speed_range({0.01, 0.02, 0.05, 0.04, 0.06}), 0.04);
  EXPECT_DOUBLE_EQ(scenes::monotonic_speed_range({0.05, 0.04, 0.03}), 0.0);
  EXPECT_DOUBLE_EQ(scenes::monotonic_speed_range({0.10, 0.01, 0.02, 0.03, 0.04}), 0.03);
  EXPECT_DOUBLE_EQ(scenes::monotonic_speed_range({0.02, 0.02, 0.03}), 0.01);  // equal speeds break a run
  EXPECT_DOUBLE_EQ(scenes::monotonic_speed_range({0.2}), 0.0);
  // Over every level: the whole range when speed rises at every step, else none.
  EXPECT_DOUBLE_EQ(scenes::monotonic_speed_range({0.01, 0.02, 0.05, 0.06}, true), 0.05);
  EXPECT_DOUBLE_EQ(scenes::monotonic_speed_range({0.01, 0.02, 0.05, 0.04, 0.06}, true), 0.0);
  EXPECT_DOUBLE_EQ(scenes::monotonic_speed_range({0.001, 0.303, 0.035}, true), 0.0);  // a peak in the middle
  EXPECT_DOUBLE_EQ(scenes::monotonic_speed_range({0.02, 0.02, 0.03}, true), 0.0);
  EXPECT_DOUBLE_EQ(scenes::monotonic_speed_range({-0.02, 0.0, 0.03}, true), 0.05);
  EXPECT_DOUBLE_EQ(scenes::monotonic_speed_range({0.2}, true), 0.0);
}

TEST(WalkingFitness, FactorsRampFromTheFloorAndClip) {
  const std::array<double, 4> all_ground{0.5, 0.5, 0.5, 0.5};
  auto f = scenes::walking_fitness({0.05, 0.10, 0.15}, all_ground);
  EXPECT_DOUBLE_EQ(f.max_speed_m_s, 0.15);
  EXPECT_DOUBLE_EQ(f.fit_max_speed, 0.5);
  EXPECT_NEAR(f.fit_speed_range, 0.1 / 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(f.fit_limbs, 1.0);
  EXPECT_NEAR(f.fitness, 0.5 * 0.1 / 0.3, 1e-12);
  // A falling speed: no range, the factor sits on its floor.
  f = scenes::walking_fitness({0.4, 0.3}, all_ground);
  EXPECT_DOUBLE_EQ(f.fit_max_speed, 1.0);
  EXPECT_DOUBLE_EQ(f.fit_speed_range, 0.05);
  // Two limbs never on the ground: two floors in the product; one at 20 % of 40 %: 0.5.
  f = scenes::walking_fitness({0.1, 0.2}, {0.0, 0.5, 0.0, 0.2});
  EXPECT_NEAR(f.fit_limbs, 0.05 * 0.05 * 0.5, 1e-12);
  // A peak at the middle level: a rising range of 0.3 m/s read over runs of levels, none over every level.
  f = scenes::walking_fitness({0.0, 0.3, 0.1}, all_ground);
  EXPECT_DOUBLE_EQ(f.fit_speed_range, 1.0);
  f = scenes::walking_fitness({0.0, 0.3, 0.1}, all_ground, {}, true);
  EXPECT_DOUBLE_EQ(f.speed_range_m_s, 0.0);
  EXPECT_DOUBLE_EQ(f.fit_speed_range, 0.05);
  EXPECT_DOUBLE_EQ(f.fitness, 0.05);
}

namespace {
const char* kWalk = R"(
description = "walk"
[simulation]
duration_s = 1.0
dt_s = 0.001
[analysis]
settle_s = 0.2
[initial]
kick_left = 0.0
[controller]
kind = "salamander"
[drive]
global = 0.0
walking = 0.5
[body]
kind = "salamander"
[medium]
kind = "ground"
)";
}  // namespace

TEST(SalamanderController, StanceIsFlexorAboveExtensor) {
  scenes::Experiment e(scenes::parse_scene(kWalk, "walk.toml"));
  const auto& c = e.controller();
  ASSERT_EQ(c.mn_pairs(), 104);
  std::vector<double> mn(2 * 104);
  int stance = 0, swing = 0;
  for (int k = 0; k < 800; ++k) {
    ASSERT_TRUE(e.step());
    c.mn_outputs(mn);
    // The foot state after the step follows the MNs the step's actuation read.
    for (int limb = 0; limb < 4; ++limb) {
      const bool on = mn[200 + 2 * limb] > mn[200 + 2 * limb + 1];
      EXPECT_EQ(e.mechanics()->foot_pinned(limb), on) << "step " << k << " limb " << limb;
      (on ? stance : swing)++;
    }
  }
  EXPECT_GT(stance, 0);
  EXPECT_GT(swing, 0);
}

TEST(SalamanderScene, KeysAreValidated) {
  // Walking keys need the salamander controller, which needs the salamander body.
  EXPECT_THROW(scenes::parse_scene("drive.walking = 0.5\n", "x.toml"), scenes::SceneError);
  EXPECT_THROW(scenes::parse_scene("[controller]\nkind = \"salamander\"\n[body]\nkind = \"lamprey\"\n", "x.toml"),
               scenes::SceneError);
  const std::string base = kWalk;
  // An excitatory cell with a negative weight, named by its key.
  try {
    scenes::parse_scene(base + "[[walking.connections]]\nfrom = \"anterior.EIN\"\nto = \"fore.flexor\"\nweight = -1\n",
                        "x.toml");
    FAIL() << "accepted a negative weight from an EIN";
  } catch (const scenes::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("x.toml: walking.connections[0].weight = -1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(scenes::parse_scene(base + "[[walking.connections]]\nfrom = \"fore.flexor\"\nto = \"fore.flexor\"\n"
                                          "weight = 1\n",
                                   "x.toml"),
               scenes::SceneError);
  EXPECT_THROW(scenes::parse_scene(base + "[[walking.connections]]\nfrom = \"anterior.EIN\"\nto = \"hind.flexor\"\n"
                                          "weight = 1\n",
                                   "x.toml"),
               scenes::SceneError);
  EXPECT_THROW(scenes::parse_scene(base, "x.toml", {"walking.anterior_joints=9"}), scenes::SceneError);
  EXPECT_THROW(scenes::parse_scene(base, "x.toml", {"drive.switch_time_s=2"}), scenes::SceneError);
  const auto s = scenes::parse_scene(base +
                                         "[[walking.connections]]\nfrom = \"posterior.CIN\"\nto = \"anterior.EIN\"\n"
                                         "side = \"contralateral\"\nweight = -0.5\n",
                                     "x.toml");
  ASSERT_EQ(s.walking.connections.size(), 1u);
  EXPECT_TRUE(s.walking.connections[0].contralateral);
  EXPECT_EQ(s.walking.connections[0].weight, -0.5);
}

TEST(SalamanderScene, DriveSwitchesDuringTheRun) {
  auto s = scenes::parse_scene(
      kWalk, "walk.toml",
      {"drive.switch_time_s=0.5", "drive.after_switch.global=0.4", "drive.after_switch.limb_flexor=0.7"});
  scenes::Experiment e(s);
  const auto& c = dynamic_cast<const scenes::SalamanderController&>(e.controller());
  const auto& sal = c.cpg();
  const int swim_ein = sal.swimming().unit(neural::UnitType::EIN, neural::Side::Left, 10);
  const int walk_ein = sal.walking_unit(neural::WalkingSegment::Anterior, neural::UnitType::EIN, neural::Side::Left);
  const int flexor = sal.limb_mn(neural::WalkingSegment::Posterior, true, neural::Side::Right);
  while (e.time_s() < 0.45) e.step();
  EXPECT_EQ(c.network_state()->drive[swim_ein], 0.0);
  EXPECT_EQ(c.network_state()->drive[walk_ein], 0.5);
  while (e.time_s() < 0.55) e.step();
  EXPECT_EQ(c.network_state()->drive[swim_ein], 0.4);
  EXPECT_EQ(c.network_state()->drive[walk_ein], 0.0);
  EXPECT_EQ(c.network_state()->external[flexor], 0.7);
}

// The shipped scene's hand-picked controller steps forward on the ground with all four limbs, a
// trot: left and right in antiphase, fore and hind in antiphase. (Its speed is small, about 2 cm/s,
// and it turns: docs/reproduction.md, "Walking".)
TEST(SalamanderScene, ShippedWalkerTrotsForward) {
  scenes::Experiment e(scenes::load_scene(test::shipped_scene("salamander_walk.toml")));
  const auto r = e.run();
  ASSERT_FALSE(r.diverged);
  ASSERT_TRUE(r.locomotion);
  ASSERT_TRUE(r.gait);
  EXPECT_GT(r.locomotion->speed_m_s, 0.01);
  EXPECT_EQ(r.gait->limbs_used, 4);
  EXPECT_NEAR(*r.gait->fore_left_right_phase, 0.5, 0.05);
  EXPECT_NEAR(*r.gait->hind_left_right_phase, 0.5, 0.05);
  EXPECT_EQ(r.gait->fore_hind, "antiphase");
  for (const auto& l : r.gait->limbs) {
    EXPECT_GT(l.duty_factor, 0.3);
    EXPECT_LT(l.duty_factor, 0.9);
  }
}

// The shipped evolved walker (Table 1 run 8, scenes/genomes/): forward on all four limbs, left and
// right in antiphase at both girdles (fore-hind "between": docs/reproduction.md §7b).
TEST(SalamanderScene, ShippedEvolvedWalkerWalksOnFourLimbs) {
  scenes::Experiment e(scenes::load_scene(test::shipped_scene(kShippedWalker)));
  const auto r = e.run();
  ASSERT_FALSE(r.diverged);
  ASSERT_TRUE(r.locomotion);
  ASSERT_TRUE(r.gait);
  EXPECT_GT(r.locomotion->speed_m_s, 0.05);
  EXPECT_EQ(r.gait->limbs_used, 4);
  ASSERT_TRUE(r.gait->fore_left_right_phase && r.gait->hind_left_right_phase);
  EXPECT_NEAR(*r.gait->fore_left_right_phase, 0.5, 0.05);
  EXPECT_NEAR(*r.gait->hind_left_right_phase, 0.5, 0.05);
  for (const auto& l : r.gait->limbs) EXPECT_GT(l.duty_factor, 0.3);
  // Its walking oscillators burst in left-right antiphase at the stride's 2.8 Hz, and its trunk's
  // wave travels (docs/reproduction.md §7b, "The walking oscillators, ...").
  for (const auto& o : r.gait->walking_oscillators) {
    EXPECT_TRUE(o.oscillating);
    ASSERT_TRUE(o.frequency_hz && o.left_right_phase);
    EXPECT_NEAR(*o.frequency_hz, 2.8, 0.1);
    EXPECT_NEAR(*o.left_right_phase, 0.5, 0.05);
  }
  EXPECT_EQ(r.gait->trunk_wave, "travelling");
}

// Its genome (best.json of the stage interface) on the walking scene, at the scene file's drive,
// is the same controller: the same run to the last bit.
TEST(SalamanderScene, ShippedWalkerGenomeOnTheWalkingSceneIsTheShippedScene) {
  const auto from_scene = scenes::Experiment(scenes::load_scene(test::shipped_scene(kShippedWalker))).run();
  scenes::Scene s = scenes::load_scene(test::shipped_scene("salamander_walk.toml"));
  scenes::apply_genome(s, scenes::GenomeFile::read(test::shipped_scene(kShippedWalkerGenome)));
  s.salamander_drive.walking = scenes::load_scene(test::shipped_scene(kShippedWalker)).salamander_drive.walking;
  const auto from_genome = scenes::Experiment(s).run();
  ASSERT_TRUE(from_scene.locomotion && from_genome.locomotion);
  EXPECT_EQ(from_genome.locomotion->speed_m_s, from_scene.locomotion->speed_m_s);
  EXPECT_EQ(from_genome.locomotion->heading_change_rad, from_scene.locomotion->heading_change_rad);
}

// The shipped walker's own controller in water (docs/reproduction.md §7b, "The walker in
// water"): at drive.walking = 0 its walking oscillators sit in a tonic state (EINs fire without
// input) and its evolved projections make it swim backwards; with the walking CPG held silent
// (drive.walking_silent, as scenes/salamander_swim.toml sets it) the walking interneurons stay at
// 0 after the settle time and the same controller swims forwards. Dropping only the projections
// onto the anterior trunk MNs, with the oscillators left tonic, also gives a forward swim.
TEST(SalamanderScene, ShippedWalkerSwimsForwardsWithItsWalkingCpgSilent) {
  struct Swim {
    double speed_m_s = std::nan("");
    double max_walking_output = 0.0;
  };
  // without_anterior_trunk: the genome's projections onto the anterior trunk MNs dropped.
  auto swim = [](const char* silent, bool without_anterior_trunk = false) {
    scenes::Scene s = scenes::load_scene(test::shipped_scene("salamander_swim.toml"),
                                         {std::string("drive.walking_silent=") + silent});
    scenes::apply_genome(s, scenes::GenomeFile::read(test::shipped_scene(kShippedWalkerGenome)));
    if (without_anterior_trunk)
      std::erase_if(s.walking.connections, [](const neural::WalkingConnection& c) {
        return c.to == neural::WalkingEnd{neural::WalkingSegment::Anterior, neural::WalkingCell::Trunk};
      });
    scenes::Experiment e(s);
    const auto& c = dynamic_cast<const scenes::SalamanderController&>(e.controller());
    Swim out;
    e.start();
    while (e.advance()) {
      if (e.time_s() < s.analysis.settle_s) continue;
      for (auto seg : neural::kWalkingSegments)
        for (auto t : {neural::UnitType::EIN, neural::UnitType::CIN, neural::UnitType::LIN})
          for (auto side : {neural::Side::Left, neural::Side::Right})
            out.max_walking_output =
                std::max(out.max_walking_output, c.network_state()->output[c.cpg().walking_unit(seg, t, side)]);
    }
    const auto r = e.result();
    EXPECT_FALSE(r.diverged) << silent;
    if (r.locomotion) out.speed_m_s = r.locomotion->speed_m_s;
    return out;
  };
  const Swim tonic = swim("false"), held = swim("true");
  EXPECT_GT(tonic.max_walking_output, 0.1);
  EXPECT_LT(tonic.speed_m_s, -0.05);
  // The cause: the tonic oscillators' projections onto the anterior trunk MNs. Without those the
  // same tonic state leaves the swim forwards.
  const Swim tonic_no_anterior_trunk = swim("false", true);
  EXPECT_GT(tonic_no_anterior_trunk.max_walking_output, 0.1);
  EXPECT_GT(tonic_no_anterior_trunk.speed_m_s, 0.01);
  EXPECT_EQ(held.max_walking_output, 0.0);
  EXPECT_GT(held.speed_m_s, 0.01);
  // The shipped swimming scene holds the walking CPG silent.
  EXPECT_TRUE(scenes::load_scene(test::shipped_scene("salamander_swim.toml")).salamander_drive.walking_silent);
}

// drive.walking_asymmetry reaches the walking pathway of each side: the left side's walking
// interneurons and limb MNs get drive.walking + a, the right side's drive.walking − a.
TEST(SalamanderScene, WalkingAsymmetryIsAddedOnTheLeftSubtractedOnTheRight) {
  auto s = scenes::parse_scene(kWalk, "walk.toml", {"drive.walking_asymmetry=0.1"});
  scenes::Experiment e(s);
  const auto& sal = dynamic_cast<const scenes::SalamanderController&>(e.controller()).cpg();
  e.step();
  const auto& drive = dynamic_cast<const scenes::SalamanderController&>(e.controller()).network_state()->drive;
  for (auto seg : neural::kWalkingSegments) {
    EXPECT_DOUBLE_EQ(drive[sal.walking_unit(seg, neural::UnitType::CIN, neural::Side::Left)], 0.6);
    EXPECT_DOUBLE_EQ(drive[sal.walking_unit(seg, neural::UnitType::CIN, neural::Side::Right)], 0.4);
    EXPECT_DOUBLE_EQ(drive[sal.limb_mn(seg, false, neural::Side::Left)], 0.6);
    EXPECT_DOUBLE_EQ(drive[sal.limb_mn(seg, true, neural::Side::Right)], 0.4);
  }
  // With the lamprey controller there is no walking pathway to make asymmetric.
  EXPECT_THROW(scenes::parse_scene("drive.walking_asymmetry = 0.1\n", "x.toml"), scenes::SceneError);
  EXPECT_THROW(scenes::parse_scene(kWalk, "x.toml", {"drive.walking_asymmetry=11"}), scenes::SceneError);
}

// Turning while walking (the paper, section 4.2: asymmetric drive turns the salamander): the
// shipped walker, 12 s, drive.walking_asymmetry ±0.2. It turns to the side of the *weaker* drive,
// the opposite of the swimmer (docs/reproduction.md §7b measured it, and that smaller asymmetries
// do not steer it monotonically). Heading changes against the symmetric run's (the walker turns
// left in its first seconds), more than 0.5 rad either way.
TEST(SalamanderScene, AsymmetricWalkingDriveTurnsTheShippedWalker) {
  auto heading = [](const char* asymmetry) {
    scenes::Experiment e(
        scenes::load_scene(test::shipped_scene(kShippedWalker),
                           {"simulation.duration_s=12", std::string("drive.walking_asymmetry=") + asymmetry}));
    const auto r = e.run();
    EXPECT_FALSE(r.diverged) << asymmetry;
    return r.locomotion ? r.locomotion->heading_change_rad : std::nan("");
  };
  const double straight = heading("0"), more_left = heading("0.2"), more_right = heading("-0.2");
  EXPECT_LT(more_left - straight, -0.5) << "heading " << straight << " rad symmetric, " << more_left
                                        << " with more drive on the left";
  EXPECT_GT(more_right - straight, 0.5) << "heading " << straight << " rad symmetric, " << more_right
                                        << " with more drive on the right";
}

// The demo's walker replays its run: its scene at the fastest level gives best.json's max speed to
// the last bit.
TEST(SalamanderScene, DemoWalkerSceneIsItsRun) {
  const auto r = scenes::Experiment(scenes::load_scene(test::shipped_scene(kDemoWalker))).run();
  ASSERT_TRUE(r.locomotion);
  const auto best = scenes::GenomeFile::read(test::shipped_scene(kDemoWalkerGenome));
  double max_speed = std::nan("");
  for (const auto& [name, value] : best.metrics)
    if (name == "max_speed_m_s") max_speed = value;
  EXPECT_EQ(r.locomotion->speed_m_s, max_speed);
}

// The demo's walker over 12 s walks (settle 1 s) at drive.walking 0.35, 0.40, ..., 0.90, between
// the levels its fitness used (docs/reproduction.md §7b, "The demo's walker"): a trot at every
// drive (four limbs, left and right in antiphase at both girdles, fore and hind in antiphase),
// faster from one drive to the next at all steps but two, and its heading kept within 0.3 rad
// (stride mean against stride mean) at all drives but two. Below 0.35 it stands.
TEST(SalamanderScene, DemoWalkerTrotsAtEveryDriveAndSpeedsUp) {
  std::vector<double> speed;
  int straight = 0, rising = 0;
  for (int i = 7; i <= 18; ++i) {
    const double drive = 0.05 * i;
    const auto r = scenes::Experiment(scenes::load_scene(test::shipped_scene(kDemoWalker),
                                                         {"simulation.duration_s=12", "analysis.settle_s=1",
                                                          "drive.walking=" + std::to_string(drive)}))
                       .run();
    ASSERT_FALSE(r.diverged) << drive;
    ASSERT_TRUE(r.locomotion && r.gait) << drive;
    EXPECT_TRUE(r.gait->trot) << "drive " << drive;
    ASSERT_TRUE(r.gait->heading_change_rad) << drive;
    if (std::abs(*r.gait->heading_change_rad) < 0.3) ++straight;
    if (!speed.empty() && r.locomotion->speed_m_s > speed.back()) ++rising;
    speed.push_back(r.locomotion->speed_m_s);
    std::cout << "drive " << drive << ": " << r.locomotion->speed_m_s << " m/s, heading " << *r.gait->heading_change_rad
              << " rad, stride " << r.gait->stride_frequency_hz.value_or(0) << " Hz\n";
  }
  EXPECT_GE(rising, 9);     // of 11 steps
  EXPECT_GE(straight, 10);  // of 12 drives
  EXPECT_GT(speed.back(), speed.front() + 0.05);
  const auto still =
      scenes::Experiment(scenes::load_scene(test::shipped_scene(kDemoWalker),
                                            {"simulation.duration_s=12", "analysis.settle_s=1", "drive.walking=0.3"}))
          .run();
  ASSERT_TRUE(still.locomotion && still.gait);
  EXPECT_LT(std::abs(still.locomotion->speed_m_s), 0.01);
  EXPECT_EQ(still.gait->limbs_used, 0);
}

// The same controller in water with its swimming pathway excited, its limbs held back and its
// walking CPG silent: it swims forwards and straight.
TEST(SalamanderScene, DemoWalkerSwimsWithItsLimbsHeld) {
  const auto r = scenes::Experiment(scenes::load_scene(test::shipped_scene(kDemoWalkerSwim))).run();
  ASSERT_FALSE(r.diverged);
  ASSERT_TRUE(r.locomotion);
  EXPECT_GT(r.locomotion->speed_m_s, 0.3);
  EXPECT_LT(std::abs(r.locomotion->heading_change_rad), 0.2);
  EXPECT_FALSE(r.gait && r.gait->limbs_used > 0);
}
