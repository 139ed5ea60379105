#pragma once
// The derived results of one run, computed in one place from what the run measured and the scene
// it ran: metrics.json, `animat sweep`, `animat compare`, the printed summary of `animat
// simulate`, `animat analyze` and the fitness functions all read this.
#include <optional>
#include <string>
#include <vector>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::scenes {

struct Summary {
  // Oscillation of the MN outputs after analysis.settle_s (neural::OscillationMetrics).
  bool oscillating = false;
  std::string reason;                  // why not, when not oscillating
  double frequency_hz = 0.0;           // Hz
  double lr_phase = 0.0;               // cycles, 0.5 = antiphase
  double phase_lag_per_segment = 0.0;  // cycles per segment, > 0 head to tail
  std::vector<double> lag_by_segment;
  // One body length holds neural.segments segments, so a lag of x cycles per segment is a wave
  // of 1 / (x · segments) body lengths (paper section 2.3: about one body length at about 1 % of
  // a cycle per segment). None without an oscillation or a head-to-tail wave.
  std::optional<double> wavelength_body_lengths;
  // Closed loop only (none for a neural-only scene, or a run that diverged before settling).
  std::optional<double> speed_m_s;           // m/s, centre of mass, > 0 head first
  std::optional<double> path_speed_m_s;      // m/s
  std::optional<double> heading_change_rad;  // rad, > 0 turned left
  std::optional<double> head_amplitude_m;    // m
  std::optional<double> tail_amplitude_m;    // m
  bool diverged = false;
  std::string divergence_reason;
  // Salamander controller only: the gait over [settle_s, end] (limbs used, phases, duty factors).
  std::optional<GaitMetrics> gait;
};

Summary summarise(const Scene& scene, const ExperimentResult& result);

}  // namespace animat::scenes
