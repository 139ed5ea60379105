#include "animat/scenes/gait.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace animat::scenes {
namespace {

// Sample indices where a limb goes from swing to stance.
std::vector<std::size_t> touchdowns(const GaitSamples& s, std::size_t limb) {
  std::vector<std::size_t> out;
  for (std::size_t i = 1; i < s.stance.size(); ++i)
    if (s.stance[i][limb] && !s.stance[i - 1][limb]) out.push_back(i);
  return out;
}

// Circular mean of where b's touchdowns fall within a's strides, in [0, 1).
std::optional<double> relative_phase(const std::vector<std::size_t>& a, const std::vector<std::size_t>& b) {
  double c = 0.0, s = 0.0;
  int n = 0;
  for (std::size_t tb : b) {
    auto it = std::upper_bound(a.begin(), a.end(), tb);
    if (it == a.begin() || it == a.end()) continue;
    const double start = static_cast<double>(*(it - 1)), end = static_cast<double>(*it);
    const double phi = (static_cast<double>(tb) - start) / (end - start);
    c += std::cos(2.0 * std::numbers::pi * phi);
    s += std::sin(2.0 * std::numbers::pi * phi);
    ++n;
  }
  if (n == 0) return std::nullopt;
  double phase = std::atan2(s, c) / (2.0 * std::numbers::pi);
  if (phase < 0.0) phase += 1.0;
  if (phase >= 1.0) phase -= 1.0;
  return phase;
}

std::optional<double> pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return std::nullopt;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (sxx <= 0.0 || syy <= 0.0) return std::nullopt;
  return sxy / std::sqrt(sxx * syy);
}

// Burst onsets of a signal: it rises through mean + sd/4 after having been below mean − sd/4
// (the hysteresis keeps noise at the mean from counting as bursts).
std::vector<std::size_t> burst_onsets(const std::vector<double>& x, double mean, double sd) {
  std::vector<std::size_t> out;
  bool low = false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] < mean - 0.25 * sd) low = true;
    if (low && x[i] >= mean + 0.25 * sd) {
      out.push_back(i);
      low = false;
    }
  }
  return out;
}

std::pair<double, double> mean_sd(const std::vector<double>& x) {
  double m = 0.0, v = 0.0;
  for (double a : x) m += a;
  m /= static_cast<double>(x.size());
  for (double a : x) v += (a - m) * (a - m);
  return {m, std::sqrt(v / static_cast<double>(x.size()))};
}

WalkingOscillatorRhythm oscillator_rhythm(const std::vector<double>& left, const std::vector<double>& right, double dt,
                                          const GaitParams& p) {
  WalkingOscillatorRhythm r;
  if (left.empty()) return r;
  const auto [ml, sl] = mean_sd(left);
  const auto [mr, sr] = mean_sd(right);
  r.mean_output = ml;
  r.sd_output = sl;
  const auto on_l = burst_onsets(left, ml, sl);
  r.oscillating = sl > p.tonic_sd && on_l.size() >= 2;
  if (!r.oscillating) return r;
  r.frequency_hz = static_cast<double>(on_l.size() - 1) / (static_cast<double>(on_l.back() - on_l.front()) * dt);
  if (sr > p.tonic_sd) r.left_right_phase = relative_phase(on_l, burst_onsets(right, mr, sr));
  return r;
}

// Each trunk joint's fundamental over the reference limb's complete strides: the stride phase runs
// linearly from 0 at one touchdown to 1 at the next.
std::vector<TrunkJointWave> trunk_waves(const std::vector<std::vector<double>>& angles,
                                        const std::vector<std::size_t>& td) {
  std::vector<TrunkJointWave> out;
  if (td.size() < 2 || angles.empty()) return out;
  const std::size_t joints = angles.front().size();
  for (std::size_t j = 0; j < joints; ++j) {
    double mean = 0.0;
    std::size_t n = 0;
    for (std::size_t i = td.front(); i < td.back(); ++i, ++n) mean += angles[i][j];
    mean /= static_cast<double>(n);
    double c = 0.0, s = 0.0;
    for (std::size_t k = 0; k + 1 < td.size(); ++k) {
      for (std::size_t i = td[k]; i < td[k + 1]; ++i) {
        const double phi = static_cast<double>(i - td[k]) / static_cast<double>(td[k + 1] - td[k]);
        c += (angles[i][j] - mean) * std::cos(2.0 * std::numbers::pi * phi);
        s += (angles[i][j] - mean) * std::sin(2.0 * std::numbers::pi * phi);
      }
    }
    TrunkJointWave w;
    w.amplitude_rad = 2.0 * std::hypot(c, s) / static_cast<double>(n);
    double phase = std::atan2(s, c) / (2.0 * std::numbers::pi);
    if (phase < 0.0) phase += 1.0;
    if (phase >= 1.0) phase -= 1.0;
    w.phase = phase;
    out.push_back(w);
  }
  return out;
}

// Axial coherence of the joints' phases, weighted by their squared amplitudes: doubling each
// phase maps in phase and antiphase onto the same direction.
std::optional<double> axial_coherence(const std::vector<TrunkJointWave>& w) {
  double c = 0.0, s = 0.0, total = 0.0;
  for (const auto& j : w) {
    const double a2 = j.amplitude_rad * j.amplitude_rad;
    c += a2 * std::cos(4.0 * std::numbers::pi * j.phase);
    s += a2 * std::sin(4.0 * std::numbers::pi * j.phase);
    total += a2;
  }
  if (!(total > 0.0)) return std::nullopt;
  return std::hypot(c, s) / total;
}

}  // namespace

std::string classify_phase(double phase, double tolerance) {
  const double to_zero = std::min(phase, 1.0 - phase);
  if (to_zero <= tolerance) return "in phase";
  if (std::abs(phase - 0.5) <= tolerance) return "antiphase";
  return "between";
}

GaitMetrics analyse_gait(const GaitSamples& s, const GaitParams& p) {
  if (!(s.sample_interval_s > 0.0)) throw std::invalid_argument("analyse_gait: sample_interval_s must be > 0");
  GaitMetrics m;
  std::array<std::vector<std::size_t>, kGaitLimbs> td;
  double freq_sum = 0.0;
  int freq_n = 0;
  for (std::size_t k = 0; k < kGaitLimbs; ++k) {
    LimbGait& l = m.limbs[k];
    td[k] = touchdowns(s, k);
    l.touchdowns = static_cast<int>(td[k].size());
    std::size_t on = 0;
    for (const auto& row : s.stance) on += row[k] ? 1 : 0;
    l.duty_factor = s.stance.empty() ? 0.0 : static_cast<double>(on) / static_cast<double>(s.stance.size());
    l.used = l.touchdowns >= p.min_touchdowns;
    if (td[k].size() >= 2) {
      const double span = static_cast<double>(td[k].back() - td[k].front()) * s.sample_interval_s;
      l.stride_frequency_hz = static_cast<double>(td[k].size() - 1) / span;
    }
    if (l.used) {
      ++m.limbs_used;
      if (l.stride_frequency_hz) {
        freq_sum += *l.stride_frequency_hz;
        ++freq_n;
      }
    }
  }
  if (freq_n > 0) m.stride_frequency_hz = freq_sum / freq_n;
  auto used = [&](std::size_t k) { return m.limbs[k].used; };
  if (used(0) && used(1)) m.fore_left_right_phase = relative_phase(td[0], td[1]);
  if (used(2) && used(3)) m.hind_left_right_phase = relative_phase(td[2], td[3]);
  if (used(0) && used(2)) m.fore_hind_phase = relative_phase(td[0], td[2]);
  m.fore_hind = m.fore_hind_phase ? classify_phase(*m.fore_hind_phase, p.phase_tolerance) : "n/a";
  m.trunk_flexor_correlation = pearson(s.anterior_trunk_lr, s.fore_flexor_lr);
  m.anterior_trunk_with_ipsilateral_flexor =
      m.trunk_flexor_correlation && *m.trunk_flexor_correlation > p.min_correlation;
  auto near_half = [](const std::optional<double>& phase, double tolerance) {
    return phase && std::abs(*phase - 0.5) <= tolerance;
  };
  m.trot = m.limbs_used == kGaitLimbs && near_half(m.fore_left_right_phase, p.trot_left_right_tolerance) &&
           near_half(m.hind_left_right_phase, p.trot_left_right_tolerance) &&
           near_half(m.fore_hind_phase, p.trot_fore_hind_tolerance);

  // The stride the trunk's wave and the heading are measured against: the first used limb of
  // fore-left, fore-right, hind-left, hind-right with a whole stride.
  int reference_limb = -1;
  for (std::size_t k = 0; k < kGaitLimbs && reference_limb < 0; ++k)
    if (used(k) && td[k].size() >= 2) reference_limb = static_cast<int>(k);
  if (!s.trunk_joint_angles.empty()) {
    if (s.trunk_joint_angles.size() != s.stance.size())
      throw std::invalid_argument("analyse_gait: trunk_joint_angles needs one row per stance sample");
    m.trunk_reference_limb = reference_limb;
    if (m.trunk_reference_limb >= 0) {
      m.trunk_joints = trunk_waves(s.trunk_joint_angles, td[static_cast<std::size_t>(m.trunk_reference_limb)]);
      m.trunk_wave_coherence = axial_coherence(m.trunk_joints);
      if (m.trunk_wave_coherence)
        m.trunk_wave = *m.trunk_wave_coherence >= p.standing_coherence ? "standing" : "travelling";
    }
  }
  if (!s.body_heading_rad.empty()) {
    if (s.body_heading_rad.size() != s.stance.size())
      throw std::invalid_argument("analyse_gait: body_heading_rad needs one row per stance sample");
    if (reference_limb >= 0 && td[static_cast<std::size_t>(reference_limb)].size() >= 3) {
      const auto& t = td[static_cast<std::size_t>(reference_limb)];
      auto stride_mean = [&](std::size_t from, std::size_t to) {
        double sum = 0.0;
        for (std::size_t i = from; i < to; ++i) sum += s.body_heading_rad[i];
        return sum / static_cast<double>(to - from);
      };
      m.heading_change_rad = stride_mean(t[t.size() - 2], t.back()) - stride_mean(t[0], t[1]);
    }
  }
  if (!s.walking_ein.empty()) {
    if (s.walking_ein.size() != s.stance.size())
      throw std::invalid_argument("analyse_gait: walking_ein needs one row per stance sample");
    std::array<std::vector<double>, 4> ein;
    for (const auto& row : s.walking_ein)
      for (std::size_t c = 0; c < 4; ++c) ein[c].push_back(row[c]);
    for (std::size_t g = 0; g < 2; ++g)
      m.walking_oscillators[g] = oscillator_rhythm(ein[2 * g], ein[2 * g + 1], s.sample_interval_s, p);
    if (m.walking_oscillators[0].oscillating && m.walking_oscillators[1].oscillating) {
      const auto [m0, s0] = mean_sd(ein[0]);
      const auto [m2, s2] = mean_sd(ein[2]);
      m.oscillators_phase = relative_phase(burst_onsets(ein[0], m0, s0), burst_onsets(ein[2], m2, s2));
    }
  }
  return m;
}

double monotonic_speed_range(const std::vector<double>& v, bool every_level) {
  if (every_level) {
    for (std::size_t i = 1; i < v.size(); ++i)
      if (!(v[i] > v[i - 1])) return 0.0;
    return v.size() > 1 ? v.back() - v.front() : 0.0;
  }
  double best = 0.0;
  std::size_t start = 0;
  for (std::size_t i = 1; i <= v.size(); ++i) {
    if (i == v.size() || !(v[i] > v[i - 1])) {
      if (i - 1 > start) best = std::max(best, v[i - 1] - v[start]);
      start = i;
    }
  }
  return best;
}

}  // namespace animat::scenes
