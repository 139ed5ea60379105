#pragma once
// metrics.json of a run: the oscillation metrics plus what produced them (scene, network size,
// timing, the resolved drive), so a metrics file stands on its own.
#include <nlohmann/json.hpp>

#include "animat/scenes/experiment.hpp"

namespace animat::scenes {

// Keys, in this order (ordered_json keeps it): oscillating, reason (only when not oscillating),
// frequency_hz, lr_phase, phase_lag_per_segment, lag_by_segment, then scene, description,
// segments, units, duration_s, dt_s, sample_interval_s, steps, drive{global, extra,
// extra_segments, asymmetry}, initial{kick_left}, analysis{settle_s, first_lag_segment,
// last_lag_segment}. A closed-loop scene adds, after lag_by_segment: diverged,
// divergence_reason (only when diverged), speed_m_s, path_speed_m_s, wavelength_body_lengths,
// heading_change_rad, head_amplitude_m, tail_amplitude_m, backend, medium, body, body_mass_kg,
// com_start_m, com_end_m. Quantities that do not exist for the run are null.
nlohmann::ordered_json metrics_json(const Experiment& experiment, const ExperimentResult& result);

}  // namespace animat::scenes
