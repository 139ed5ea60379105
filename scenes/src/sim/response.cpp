#include "animat/scenes/response.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>

#include "animat/engine/mechanics.hpp"
#include "animat/ga/number_text.hpp"
#include "animat/ga/parallel.hpp"
#include "animat/scenes/locomotion.hpp"
#include "animat/scenes/loop.hpp"

namespace animat::scenes {

TravellingWaveController::TravellingWaveController(const engine::Body& body, const engine::TravellingWave& wave)
    : body_(body), wave_(wave) {}

void TravellingWaveController::step(double t_s, double) { t_s_ = t_s; }

void TravellingWaveController::motor_output(std::span<double> m_left, std::span<double> m_right) const {
  engine::travelling_wave_outputs(body_, wave_, t_s_, left_, right_);
  std::copy(left_.begin(), left_.end(), m_left.begin());
  std::copy(right_.begin(), right_.end(), m_right.begin());
}

ResponsePoint measure_response(const Scene& scene, const engine::Body& body, const ResponseDrive& drive,
                               double frequency_hz) {
  const double f = frequency_hz;
  ResponsePoint p;
  p.frequency_hz = f;
  const double dt = scene.simulation.dt_s;
  const double settle = scene.analysis.settle_s;
  p.cycles = static_cast<int>(std::floor((scene.simulation.duration_s - settle) * f + 1e-9));
  const auto settle_steps = static_cast<long long>(std::llround(settle / dt));
  const auto measure_steps = static_cast<long long>(std::llround(p.cycles / (f * dt)));

  engine::TravellingWave wave;
  wave.frequency_hz = f;
  wave.lag_cycles_per_joint = drive.lag_cycles_per_joint;
  wave.trunk_amplitude = drive.amplitude;
  wave.limb_amplitude = drive.amplitude;
  auto plant_body = std::make_unique<engine::Body>(body);
  auto mechanics = engine::make_mechanics(scene.backend, *plant_body, scene.medium, {}, scene.mechanics);
  Plant plant(std::move(plant_body), std::move(mechanics));
  TravellingWaveController controller(*plant.body, wave);
  engine::Mechanics& mech = *plant.mechanics;
  LocomotionTracker tracker(settle);
  tracker.add_sample(0.0, mech);

  const int nj = body.trunk_joint_count;
  std::vector<std::complex<double>> sum(static_cast<std::size_t>(nj));
  const double two_pi = 2.0 * std::numbers::pi;
  for (long long i = 0; i < settle_steps + measure_steps; ++i) {
    stages::sense(controller, plant);
    stages::neural(controller, mech.time_s(), dt);
    stages::actuate(controller, plant);
    if (!stages::mechanics(plant, dt)) {
      p.diverged = true;
      p.reason = mech.status().reason;
      return p;
    }
    const double t = static_cast<double>(i + 1) * dt;
    if (i + 1 < settle_steps) continue;
    tracker.add_sample(t, mech);
    if (i + 1 == settle_steps) continue;  // the window is (settle, end]: one sample per step
    for (int j = 0; j < nj; ++j) {
      const double psi = two_pi * (f * t - j * drive.lag_cycles_per_joint);
      sum[static_cast<std::size_t>(j)] += mech.joint_angle(j) * std::complex<double>(std::sin(psi), std::cos(psi));
    }
  }
  const double scale = 2.0 / static_cast<double>(measure_steps);
  for (const auto& s : sum) {
    const auto z = s * scale;
    p.joints.push_back({std::abs(z), std::arg(z) * 180.0 / std::numbers::pi});
  }
  if (const auto loco = tracker.finish()) {
    p.speed_m_s = loco->speed_m_s;
    p.heading_change_rad = loco->heading_change_rad;
    p.head_amplitude_m = loco->head_amplitude_m;
    p.tail_amplitude_m = loco->tail_amplitude_m;
  }
  // Joints are one link length apart, so a lag of x cycles per joint is a wave of L / x.
  const double lag = drive.lag_cycles_per_joint;
  const double wavelength = lag != 0.0 ? body.links[0].length_m / std::abs(lag) : 0.0;
  p.wave_speed_m_s = f * wavelength;
  p.slip = p.wave_speed_m_s > 0 ? p.speed_m_s / p.wave_speed_m_s : 0.0;
  return p;
}

std::vector<ResponsePoint> measure_responses(const Scene& scene, const engine::Body& body, const ResponseDrive& drive,
                                             const std::vector<double>& frequencies_hz, std::size_t threads) {
  std::vector<ResponsePoint> points(frequencies_hz.size());
  // The lowest failing frequency's error is rethrown, whatever the thread count.
  ga::parallel_for(frequencies_hz.size(), threads,
                   [&](std::size_t i) { points[i] = measure_response(scene, body, drive, frequencies_hz[i]); });
  return points;
}

std::string response_csv(const std::vector<ResponsePoint>& points, const ResponseDrive& drive, int trunk_joints) {
  using ga::exact_text;
  std::string csv =
      "frequency_hz,amplitude,lag_cycles_per_joint,cycles,diverged,speed_m_s,wave_speed_m_s,slip,"
      "tail_amplitude_m,head_amplitude_m,heading_change_rad";
  char name[48];
  for (const char* column : {"amplitude_rad", "phase_deg"}) {
    for (int j = 0; j < trunk_joints; ++j) {
      std::snprintf(name, sizeof name, ",joint%02d_%s", j, column);
      csv += name;
    }
  }
  csv += "\n";
  // Appended field by field: no temporary strings per number.
  const auto field = [&csv](double v) {
    csv += ',';
    csv += exact_text(v);
  };
  for (const auto& p : points) {
    csv += exact_text(p.frequency_hz);
    field(drive.amplitude);
    field(drive.lag_cycles_per_joint);
    csv += ',';
    csv += std::to_string(p.cycles);
    csv += p.diverged ? ",1" : ",0";
    if (p.diverged) {
      csv.append(6 + 2 * static_cast<std::size_t>(trunk_joints), ',');
      csv += '\n';
      continue;
    }
    for (const double v :
         {p.speed_m_s, p.wave_speed_m_s, p.slip, p.tail_amplitude_m, p.head_amplitude_m, p.heading_change_rad})
      field(v);
    for (const auto& j : p.joints) field(j.amplitude_rad);
    for (const auto& j : p.joints) field(j.phase_deg);
    csv += '\n';
  }
  return csv;
}

}  // namespace animat::scenes
