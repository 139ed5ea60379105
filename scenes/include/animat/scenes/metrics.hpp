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
// com_start_m, com_end_m. The salamander controller adds gait{limbs_used, limbs{fore_left, ...:
// used, touchdowns, duty_factor, stride_frequency_hz}, fore_left_right_phase,
// hind_left_right_phase, fore_hind_phase, fore_hind, stride_frequency_hz,
// trunk_flexor_correlation, anterior_trunk_with_ipsilateral_flexor} after those, controller,
// drive{walking, limb_flexor, after_switch} and walking{anterior_joints, kick_left, connections}.
// Quantities that do not exist for the run are null.
nlohmann::ordered_json metrics_json(const Experiment& experiment, const ExperimentResult& result);

}  // namespace animat::scenes
