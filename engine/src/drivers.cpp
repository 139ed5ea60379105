#include "animat/engine/drivers.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace animat::engine {

void travelling_wave_outputs(const Body& body, const TravellingWave& w, double t_s, std::vector<double>& m_left,
                             std::vector<double>& m_right) {
  const auto nj = body.joints.size();
  m_left.resize(nj);
  m_right.resize(nj);
  const double two_pi = 2.0 * std::numbers::pi;
  for (int j = 0; j < body.trunk_joint_count; ++j) {
    const double s = std::sin(two_pi * (w.frequency_hz * t_s - j * w.lag_cycles_per_joint));
    m_left[j] = w.trunk_amplitude * std::max(0.0, s);
    m_right[j] = w.trunk_amplitude * std::max(0.0, -s);
  }
  for (const Limb& limb : body.limbs) {
    // Trot: fore-left with hind-right, fore-right with hind-left.
    const bool first_diagonal = (limb.side == Side::Left) == (limb.girdle == Girdle::Fore);
    const double phase = first_diagonal ? 0.0 : 0.5;
    const double s = std::sin(two_pi * (w.frequency_hz * t_s + phase));
    const auto j = static_cast<std::size_t>(limb.joint);
    m_left[j] = w.limb_amplitude * std::max(0.0, s);
    m_right[j] = w.limb_amplitude * std::max(0.0, -s);
  }
}

}  // namespace animat::engine
