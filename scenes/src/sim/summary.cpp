#include "animat/scenes/summary.hpp"

namespace animat::scenes {

Summary summarise(const Scene& scene, const ExperimentResult& result) {
  const auto& m = result.oscillation;
  Summary s;
  s.oscillating = m.oscillating;
  s.reason = m.reason;
  s.frequency_hz = m.frequency_hz;
  s.lr_phase = m.lr_phase;
  s.phase_lag_per_segment = m.phase_lag_per_segment;
  s.lag_by_segment = m.lag_by_segment;
  if (m.oscillating && m.phase_lag_per_segment > 1e-9)
    s.wavelength_body_lengths = 1.0 / (m.phase_lag_per_segment * scene.cpg.segments);
  if (const auto& l = result.locomotion) {
    s.speed_m_s = l->speed_m_s;
    s.path_speed_m_s = l->path_speed_m_s;
    s.heading_change_rad = l->heading_change_rad;
    s.head_amplitude_m = l->head_amplitude_m;
    s.tail_amplitude_m = l->tail_amplitude_m;
  }
  s.diverged = result.diverged;
  s.divergence_reason = result.divergence_reason;
  s.gait = result.gait;
  return s;
}

}  // namespace animat::scenes
