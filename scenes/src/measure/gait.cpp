#include "animat/scenes/gait.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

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
  return m;
}

double monotonic_speed_range(const std::vector<double>& v) {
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
