#pragma once
// Gait analysis of a walking run (the paper, section 4.2, "Results" and Table 1): from the limb
// stance flags sampled at a fixed interval, which limbs are used, their duty factors and stride
// frequency, the left-right and fore-hind phases, whether the anterior trunk contracts with the
// ipsilateral flexor, the trunk's wave against the stride (standing or travelling), and the walking
// oscillators' own rhythm. Also the walking fitness (the paper's section 4.2, "Evaluation").
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace animat::scenes {

inline constexpr int kGaitLimbs = 4;  // Body::limbs order: fore-left, fore-right, hind-left, hind-right

struct GaitSamples {
  double sample_interval_s = 0.005;                  // s between samples
  std::vector<std::array<bool, kGaitLimbs>> stance;  // per sample, per limb
  // Per sample (optional, same length as stance or empty): left minus right output of the
  // anterior trunk MNs (mean over the region), and left minus right forelimb flexor MN output.
  std::vector<double> anterior_trunk_lr;
  std::vector<double> fore_flexor_lr;
  // Per sample (optional, same length as stance or empty): each trunk joint's angle, rad (> 0 bent
  // to the left), joint 0 nearest the head.
  std::vector<std::vector<double>> trunk_joint_angles;
  // Per sample (optional, same length as stance or empty): the EIN outputs of the walking
  // oscillators, anterior left, anterior right, posterior left, posterior right.
  std::vector<std::array<double, 4>> walking_ein;
  // Per sample (optional, same length as stance or empty): the body's heading, rad
  // (LocomotionTracker::body_heading: the trunk links' mass-weighted angle, continuous).
  std::vector<double> body_heading_rad;
};

struct GaitParams {
  int min_touchdowns = 2;        // a limb is used when it touches down at least this often
  double phase_tolerance = 0.1;  // cycles: within this of 0 is "in phase", of 0.5 "antiphase" [I]
  double min_correlation = 0.5;  // trunk/flexor correlation above this counts as contracting together [I]
  // A trot: four limbs used, left-right within the first of 0.5 at both girdles and fore-hind
  // within the second of 0.5, cycles [I].
  double trot_left_right_tolerance = 0.1;
  double trot_fore_hind_tolerance = 0.15;
  // The trunk's wave is standing when the axial coherence of its joints' phases (see GaitMetrics)
  // reaches this: a wave travelling at a uniform lag over the trunk reaches it when the lag from the
  // first to the last joint is under about 0.18 cycle [I].
  double standing_coherence = 0.8;
  double tonic_sd = 0.02;  // an oscillator whose left EIN output varies less than this (sd) is tonic [I]
};

// One trunk joint's bending over the stride: the fundamental of its angle at the stride frequency.
struct TrunkJointWave {
  double phase = 0.0;          // cycles in [0, 1): when in the reference limb's stride it bends most to the left
  double amplitude_rad = 0.0;  // rad
};

// One walking oscillator's own rhythm, from its EIN outputs.
struct WalkingOscillatorRhythm {
  bool oscillating = false;                // its left EIN's output varies (sd > tonic_sd) and bursts at least twice
  double mean_output = 0.0;                // left EIN, dimensionless
  double sd_output = 0.0;                  // left EIN, dimensionless
  std::optional<double> frequency_hz;      // bursts of the left EIN per s
  std::optional<double> left_right_phase;  // right EIN's bursts in the left's cycles
};

struct LimbGait {
  bool used = false;
  int touchdowns = 0;                         // swing → stance transitions
  double duty_factor = 0.0;                   // fraction of samples in stance
  std::optional<double> stride_frequency_hz;  // touchdowns per s over the span between the first and last
};

struct GaitMetrics {
  std::array<LimbGait, kGaitLimbs> limbs;
  int limbs_used = 0;
  // Phases as fractions of a cycle in [0, 1): the touchdown of the second limb within the stride of
  // the first (circular mean). 0.5 = antiphase.
  std::optional<double> fore_left_right_phase;     // fore-right in fore-left's stride
  std::optional<double> hind_left_right_phase;     // hind-right in hind-left's stride
  std::optional<double> fore_hind_phase;           // hind-left in fore-left's stride
  std::string fore_hind;                           // "in phase", "antiphase", "between", or "n/a"
  std::optional<double> stride_frequency_hz;       // mean over the used limbs
  std::optional<double> trunk_flexor_correlation;  // Pearson r of anterior_trunk_lr and fore_flexor_lr
  bool anterior_trunk_with_ipsilateral_flexor = false;
  // Four limbs, left-right and fore-hind antiphase within GaitParams' trot tolerances.
  bool trot = false;
  // The trunk's wave, each joint's phase against the touchdowns of the reference limb (the first
  // used of fore-left, fore-right, hind-left, hind-right; -1: none, no wave measured).
  int trunk_reference_limb = -1;
  std::vector<TrunkJointWave> trunk_joints;
  // |Σ a_j² e^{i·4π·phase_j}| / Σ a_j²: 1 when every joint bends in phase or in antiphase with the
  // others (a standing wave), near 0 for a wave travelling a full cycle along the trunk.
  std::optional<double> trunk_wave_coherence;
  std::string trunk_wave = "n/a";                              // "standing", "travelling" or "n/a"
  std::array<WalkingOscillatorRhythm, 2> walking_oscillators;  // anterior, posterior
  std::optional<double> oscillators_phase;  // posterior left EIN's bursts in the anterior left's cycles
  // The body's heading averaged over the reference limb's last whole stride minus averaged over
  // its first (rad, > 0 to the left): within a stride the trunk's wave swings the heading by up to
  // a few tenths of a rad, which a whole stride's mean cancels. Needs body_heading_rad and three
  // touchdowns of the reference limb.
  std::optional<double> heading_change_rad;
};

GaitMetrics analyse_gait(const GaitSamples& samples, const GaitParams& params = {});
// "in phase", "antiphase" or "between" for a phase in cycles.
std::string classify_phase(double phase, double tolerance);

// The walking fitness: fit_max_speed · fit_speed_range · fit_limbs. Each factor rises linearly
// from its floor to 1 over its ramp and is clipped. Floors and ramps are not recovered from the
// paper (only their digit counts): the defaults are documented placeholders.
struct WalkingFitnessParams {
  double floor = 0.05;                // of every factor, dimensionless
  double speed_full_m_s = 0.3;        // max speed at which fit_max_speed reaches 1 (from 0), m/s
  double range_full_m_s = 0.3;        // speed range at which fit_speed_range reaches 1 (from 0), m/s
  double ground_full_fraction = 0.4;  // a limb's ground-time fraction at which its factor reaches 1 (from 0)
  friend bool operator==(const WalkingFitnessParams&, const WalkingFitnessParams&) = default;
};

struct WalkingFitness {
  double max_speed_m_s = 0.0;
  double speed_range_m_s = 0.0;  // the rising range (monotonic_speed_range)
  double fit_max_speed = 0.0, fit_speed_range = 0.0, fit_limbs = 0.0;
  double fitness = 0.0;
};

// speeds_m_s: forward speed at each excitation level, in increasing order of excitation.
// ground_fraction: each limb's time on the ground as a fraction of the run (one run's, e.g. the
// fastest level's, or a mean; the caller decides). every_level: the speed range's reading
// (monotonic_speed_range). Defined with the other stages' fitness functions in
// scenes/src/stages/fitness.cpp.
WalkingFitness walking_fitness(const std::vector<double>& speeds_m_s,
                               const std::array<double, kGaitLimbs>& ground_fraction,
                               const WalkingFitnessParams& params = {}, bool every_level = false);

// The speed range where speed rises strictly with excitation, 0 if it does not. every_level =
// false: the widest max − min over runs of consecutive levels where it rises; true: the highest
// level's speed minus the lowest's, counted only when speed rises at every step between levels.
double monotonic_speed_range(const std::vector<double>& speeds_m_s, bool every_level = false);

}  // namespace animat::scenes
