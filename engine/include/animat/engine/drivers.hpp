#pragma once
// Prescribed MN-like activation patterns that drive a body open loop through the muscle stage:
// stand-ins for the neural CPG in tests, benchmarks and backend comparisons (the closed loop lives
// in scenes/).
#include "animat/engine/mechanics.hpp"

namespace animat::engine {

// Trunk: left MN of joint j = amplitude·max(0, sin 2π(f t − j·lag)), right MN the half cycle
// after (left/right antiphase), so a wave travels from head to tail. Limbs (if any): a trot:
// fore-left and hind-right in phase, the other diagonal in antiphase; flexor = amplitude·max(0,
// sin 2π(f t + phase)), extensor the other half, so stance (flexor > extensor) is half a cycle.
struct TravellingWave {
  double frequency_hz = 3.0;          // Hz
  double lag_cycles_per_joint = 0.1;  // cycle fraction between neighbouring trunk joints (1 wave per body)
  double trunk_amplitude = 0.5;       // MN output scale, dimensionless (outputs are in [0, 1])
  double limb_amplitude = 0.5;        // MN output scale, dimensionless
};

// MN outputs of every joint at time t (left/flexor, right/extensor; Body::joints order).
void travelling_wave_outputs(const Body& body, const TravellingWave& wave, double t_s, std::vector<double>& m_left,
                             std::vector<double>& m_right);

}  // namespace animat::engine
