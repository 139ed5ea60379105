#pragma once
// The frequency response of a body alone (`animat response`, docs/reproduction.md "Speed and
// frequency"): the scene's body, medium and muscles driven open loop by a prescribed travelling
// wave of MN outputs, no CPG, over a list of frequencies. Each frequency is its own run through
// the loop's stage functions (loop.hpp) with a TravellingWaveController; after the settle time it
// is measured over whole cycles.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "animat/engine/body.hpp"
#include "animat/engine/drivers.hpp"
#include "animat/scenes/controller.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::scenes {

// A prescribed travelling wave as a controller (engine::TravellingWave; no network, no MN
// channels to record). The wave is a function of time: stage "neural" sets the controller's clock
// to the start of the step, and stage "actuate" evaluates the wave there, so the muscles see the
// wave at the instant the step starts.
class TravellingWaveController final : public Controller {
 public:
  TravellingWaveController(const engine::Body& body, const engine::TravellingWave& wave);

  int mn_pairs() const override { return 0; }
  void mn_outputs(std::span<double>) const override {}
  void sense(const engine::Mechanics&) override {}
  void step(double t_s, double dt_s) override;
  void motor_output(std::span<double> m_left, std::span<double> m_right) const override;

 private:
  const engine::Body& body_;
  engine::TravellingWave wave_;
  double t_s_ = 0.0;
  mutable std::vector<double> left_, right_;  // scratch of engine::travelling_wave_outputs
};

// The drive of one response run besides its frequency.
struct ResponseDrive {
  double amplitude = 0.5;             // MN output scale A in [0, 1], trunk and limbs
  double lag_cycles_per_joint = 0.1;  // in [-1, 1], not 0: cycles between neighbouring joints
};

struct JointResponse {
  double amplitude_rad = 0.0;  // fundamental of the joint angle
  double phase_deg = 0.0;      // of that fundamental against the joint's MN wave; < 0: lags
};

struct ResponsePoint {
  double frequency_hz = 0.0;
  int cycles = 0;  // whole cycles measured after the settle time
  bool diverged = false;
  std::string reason;
  std::vector<JointResponse> joints;
  double speed_m_s = 0.0;  // head first > 0 (LocomotionTracker's definition)
  double heading_change_rad = 0.0;
  double head_amplitude_m = 0.0;
  double tail_amplitude_m = 0.0;
  double wave_speed_m_s = 0.0;  // f · wavelength
  double slip = 0.0;            // speed / wave speed
};

// One open-loop run at `frequency_hz` from a straight body at rest, stepped at
// simulation.dt_s on the scene's backend: settle for analysis.settle_s, then the largest whole
// number of cycles that fits in simulation.duration_s. Each joint's angle is taken against its
// own MN wave M_L − M_R = A sin ψ_j, ψ_j = 2π(f t − j·lag): with φ_j ≈ a sin(ψ_j + θ),
// (2/T)∫φ sin ψ = a cos θ and (2/T)∫φ cos ψ = a sin θ. A divergence ends the run: `diverged`
// and `reason` say so and nothing else is measured.
ResponsePoint measure_response(const Scene& scene, const engine::Body& body, const ResponseDrive& drive,
                               double frequency_hz);

// measure_response for every frequency on `threads` worker threads (ga::parallel_for): the
// points in the order given, whatever the thread count.
std::vector<ResponsePoint> measure_responses(const Scene& scene, const engine::Body& body, const ResponseDrive& drive,
                                             const std::vector<double>& frequencies_hz, std::size_t threads);

// response.csv: frequency_hz, amplitude, lag_cycles_per_joint, cycles, diverged, speed_m_s,
// wave_speed_m_s, slip, tail_amplitude_m, head_amplitude_m, heading_change_rad, then
// jointJJ_amplitude_rad and jointJJ_phase_deg for the `trunk_joints` joints (empty fields when
// diverged); numbers in ga::exact_text.
std::string response_csv(const std::vector<ResponsePoint>& points, const ResponseDrive& drive, int trunk_joints);

}  // namespace animat::scenes
