// The fitness functions of every stage on measured inputs (docs/evolution.md sections 2 and 4).
#include "animat/scenes/fitness.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "animat/scenes/gait.hpp"

namespace animat::scenes::fitness {
namespace {
double clip01(double x) { return std::clamp(x, 0.0, 1.0); }
// A relative change with a denominator that cannot vanish: |x| below 1e-9 counts as 1e-9.
double relative(double change, double base) { return change / std::max(std::abs(base), 1e-9); }
}  // namespace

double ramp(double x, double full) { return kFitnessFloor + (1.0 - kFitnessFloor) * clip01(x / full); }

OscillatorScore score_oscillator(std::span<const OscillatorLevel> levels_in, std::size_t connections,
                                 bool count_connections, int types, const OscillatorFitnessParams& p) {
  OscillatorScore s;
  // A level above the frequency bound is scored as one without a usable rhythm.
  std::vector<OscillatorLevel> levels(levels_in.begin(), levels_in.end());
  if (p.max_frequency_hz > 0.0)
    for (auto& l : levels) l.oscillating = l.oscillating && l.frequency_hz <= p.max_frequency_hz;
  double antiphase = 0.0;
  for (const auto& l : levels) {
    if (!l.oscillating) continue;
    ++s.oscillating_levels;
    antiphase += clip01(1.0 - 4.0 * std::abs(l.lr_phase - 0.5));
  }
  if (s.oscillating_levels > 0) s.fit_antiphase = antiphase / s.oscillating_levels;
  // Only a rise counts: the paper wants a frequency that "increases monotonically" with drive, so
  // a range is measured over a run of consecutive oscillating levels each faster than the last.
  for (std::size_t a = 0; a < levels.size(); ++a) {
    if (!levels[a].oscillating) continue;
    for (std::size_t b = a + 1;
         b < levels.size() && levels[b].oscillating && levels[b].frequency_hz > levels[b - 1].frequency_hz; ++b)
      s.range_hz = std::max(s.range_hz, levels[b].frequency_hz - levels[a].frequency_hz);
  }
  s.fit_range = ramp(s.range_hz, p.range_full_hz);
  if (count_connections) {
    const double used = static_cast<double>(std::min(connections, kPossibleConnections));
    s.fit_few = (1.0 - (1.0 - p.few_at_all) * used / static_cast<double>(kPossibleConnections)) *
                std::pow(p.per_type, std::clamp(types, 0, 3));
  }
  s.fitness = s.oscillating_levels >= 2 ? s.fit_antiphase * s.fit_range * s.fit_few : 0.0;
  return s;
}

CouplingScore score_coupling(const std::array<CouplingPoint, 3>& p) {
  CouplingScore s;
  for (const auto& x : p) s.v_max_m_s = std::max(s.v_max_m_s, x.speed_m_s);
  for (const auto& x : p)
    if (!x.oscillating || x.speed_m_s < kStoppedSpeedMS) return s;
  double wave = 0.0;
  for (const auto& x : p) wave += clip01(x.wave_fraction);
  s.fit_wave = wave / static_cast<double>(p.size());
  s.fit_speed = ramp(s.v_max_m_s, kFullSpeedMS);
  const double gain = std::max(p[1].speed_m_s, p[2].speed_m_s) - p[0].speed_m_s;
  s.fit_adjust = ramp(relative(gain, p[0].speed_m_s), kFullRelativeChange);
  s.fit_freq = ramp(relative(p[1].frequency_hz - p[0].frequency_hz, p[0].frequency_hz), kFullRelativeChange);
  const double lag_change =
      relative(std::abs(p[2].phase_lag_per_segment - p[0].phase_lag_per_segment), p[0].phase_lag_per_segment);
  const double f_drift = relative(std::abs(p[2].frequency_hz - p[0].frequency_hz), p[0].frequency_hz);
  s.fit_lag = ramp(lag_change, kFullRelativeChange) * std::max(kFitnessFloor, 1.0 - f_drift / kFullRelativeChange);
  s.fitness = s.fit_wave * s.fit_speed * s.fit_adjust * s.fit_freq * s.fit_lag;
  return s;
}

FeedbackScore score_feedback(double progress, double heading_change_rad, double v_feedback_m_s,
                             double v_no_feedback_m_s) {
  FeedbackScore s;
  s.fit_progress = ramp(progress, 1.0);
  s.fit_heading = std::max(kFitnessFloor, std::cos(heading_change_rad));
  s.fit_speed =
      std::max(kFitnessFloor, 1.0 - std::abs(relative(v_feedback_m_s - v_no_feedback_m_s, v_no_feedback_m_s)));
  s.fitness = s.fit_progress * s.fit_heading * s.fit_speed;
  return s;
}

}  // namespace animat::scenes::fitness

namespace animat::scenes {
namespace {
// The walking fitness' ramp: v / full clipped to [floor, 1] (full ≤ 0: 1 for any v > 0).
double walking_ramp(double v, double full, double floor) {
  const double f = full > 0.0 ? v / full : (v > 0.0 ? 1.0 : 0.0);
  return std::clamp(f, floor, 1.0);
}
}  // namespace

WalkingFitness walking_fitness(const std::vector<double>& speeds, const std::array<double, kGaitLimbs>& ground,
                               const WalkingFitnessParams& p, bool every_level) {
  if (speeds.empty()) throw std::invalid_argument("walking_fitness: no excitation levels");
  WalkingFitness f;
  f.max_speed_m_s = *std::max_element(speeds.begin(), speeds.end());
  f.speed_range_m_s = monotonic_speed_range(speeds, every_level);
  f.fit_max_speed = walking_ramp(f.max_speed_m_s, p.speed_full_m_s, p.floor);
  f.fit_speed_range = walking_ramp(f.speed_range_m_s, p.range_full_m_s, p.floor);
  f.fit_limbs = 1.0;
  for (double g : ground) f.fit_limbs *= walking_ramp(g, p.ground_full_fraction, p.floor);
  f.fitness = f.fit_max_speed * f.fit_speed_range * f.fit_limbs;
  return f;
}

}  // namespace animat::scenes
