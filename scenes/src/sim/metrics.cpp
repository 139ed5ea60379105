#include "animat/scenes/metrics.hpp"

#include <array>
#include <cmath>
#include <optional>

#include "animat/scenes/summary.hpp"

namespace animat::scenes {
namespace {

// A quantity that does not exist for this run (no oscillation, diverged before settling) is
// null, never a made-up number.
nlohmann::ordered_json or_null(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

void add_locomotion(nlohmann::ordered_json& j, const Experiment& experiment, const ExperimentResult& result,
                    const Summary& sum) {
  j["diverged"] = sum.diverged;
  if (sum.diverged) j["divergence_reason"] = sum.divergence_reason;
  j["speed_m_s"] = or_null(sum.speed_m_s);
  j["path_speed_m_s"] = or_null(sum.path_speed_m_s);
  j["wavelength_body_lengths"] = or_null(sum.wavelength_body_lengths);
  j["heading_change_rad"] = or_null(sum.heading_change_rad);
  j["head_amplitude_m"] = or_null(sum.head_amplitude_m);
  j["tail_amplitude_m"] = or_null(sum.tail_amplitude_m);
  const Scene& s = experiment.scene();
  const auto& loc = result.locomotion;
  j["backend"] = engine::to_string(s.backend);
  j["medium"] = engine::to_string(s.medium.kind);
  j["body"] = to_string(s.body_kind);
  j["body_mass_kg"] = experiment.mechanics()->body().total_mass_kg();
  if (loc) {
    j["com_start_m"] = {loc->com_start_x_m, loc->com_start_y_m};
    j["com_end_m"] = {loc->com_end_x_m, loc->com_end_y_m};
  }
}

nlohmann::ordered_json gait_json(const GaitMetrics& g) {
  static const std::array<const char*, kGaitLimbs> names{"fore_left", "fore_right", "hind_left", "hind_right"};
  nlohmann::ordered_json limbs;
  for (std::size_t k = 0; k < kGaitLimbs; ++k) {
    const auto& l = g.limbs[k];
    limbs[names[k]] = {{"used", l.used},
                       {"touchdowns", l.touchdowns},
                       {"duty_factor", l.duty_factor},
                       {"stride_frequency_hz", or_null(l.stride_frequency_hz)}};
  }
  nlohmann::ordered_json j;
  j["limbs_used"] = g.limbs_used;
  j["limbs"] = limbs;
  j["fore_left_right_phase"] = or_null(g.fore_left_right_phase);
  j["hind_left_right_phase"] = or_null(g.hind_left_right_phase);
  j["fore_hind_phase"] = or_null(g.fore_hind_phase);
  j["fore_hind"] = g.fore_hind;
  j["stride_frequency_hz"] = or_null(g.stride_frequency_hz);
  j["trunk_flexor_correlation"] = or_null(g.trunk_flexor_correlation);
  j["anterior_trunk_with_ipsilateral_flexor"] = g.anterior_trunk_with_ipsilateral_flexor;
  j["trot"] = g.trot;
  j["heading_change_rad"] = or_null(g.heading_change_rad);
  nlohmann::ordered_json wave;
  wave["reference_limb"] =
      g.trunk_reference_limb >= 0 ? nlohmann::ordered_json(names[g.trunk_reference_limb]) : nullptr;
  wave["kind"] = g.trunk_wave;
  wave["coherence"] = or_null(g.trunk_wave_coherence);
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (const auto& w : g.trunk_joints) joints.push_back({{"phase", w.phase}, {"amplitude_rad", w.amplitude_rad}});
  wave["joints"] = joints;
  j["trunk_wave"] = wave;
  nlohmann::ordered_json osc;
  static const std::array<const char*, 2> segments{"anterior", "posterior"};
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& o = g.walking_oscillators[k];
    osc[segments[k]] = {{"oscillating", o.oscillating},
                        {"ein_mean_output", o.mean_output},
                        {"ein_sd_output", o.sd_output},
                        {"frequency_hz", or_null(o.frequency_hz)},
                        {"left_right_phase", or_null(o.left_right_phase)}};
  }
  osc["anterior_posterior_phase"] = or_null(g.oscillators_phase);
  j["walking_oscillators"] = osc;
  return j;
}

}  // namespace

nlohmann::ordered_json metrics_json(const Experiment& experiment, const ExperimentResult& result) {
  const Scene& s = experiment.scene();
  const Summary m = summarise(s, result);
  nlohmann::ordered_json j;
  j["oscillating"] = m.oscillating;
  if (!m.oscillating) j["reason"] = m.reason;
  j["frequency_hz"] = m.frequency_hz;
  j["lr_phase"] = m.lr_phase;
  j["phase_lag_per_segment"] = m.phase_lag_per_segment;
  j["lag_by_segment"] = m.lag_by_segment;
  if (experiment.closed_loop()) add_locomotion(j, experiment, result, m);
  if (m.gait) j["gait"] = gait_json(*m.gait);
  j["scene"] = s.path.string();
  j["description"] = s.description;
  j["segments"] = s.cpg.segments;
  j["units"] = experiment.controller().unit_count();
  j["duration_s"] = result.simulated_s;
  j["dt_s"] = s.simulation.dt_s;
  j["sample_interval_s"] = static_cast<double>(experiment.steps_per_sample()) * s.simulation.dt_s;
  j["steps"] = result.steps;
  j["drive"] = {{"global", s.drive.global},
                {"extra", s.drive.extra},
                {"extra_segments", s.drive.extra_segments},
                {"asymmetry", s.drive.asymmetry}};
  j["initial"] = {{"kick_left", s.initial.kick_left}};
  if (s.controller == ControllerKind::Salamander) {
    const auto& d = s.salamander_drive;
    j["controller"] = to_string(s.controller);
    j["drive"]["walking"] = d.walking;
    j["drive"]["walking_asymmetry"] = d.walking_asymmetry;
    j["drive"]["limb_flexor"] = d.limb_flexor;
    j["drive"]["walking_silent"] = d.walking_silent;
    if (d.switch_time_s > 0.0)
      j["drive"]["after_switch"] = {{"time_s", d.switch_time_s},
                                    {"global", d.after_global},
                                    {"walking", d.after_walking},
                                    {"limb_flexor", d.after_limb_flexor},
                                    {"walking_silent", d.after_walking_silent}};
    j["walking"] = {{"anterior_joints", s.walking.anterior_joints},
                    {"kick_left", s.walking.kick_left},
                    {"connections", s.walking.connections.size()}};
  }
  j["analysis"] = {{"settle_s", s.analysis.settle_s},
                   {"first_lag_segment", s.analysis.first_lag_segment},
                   {"last_lag_segment", s.analysis.last_lag_segment}};
  return j;
}

}  // namespace animat::scenes
