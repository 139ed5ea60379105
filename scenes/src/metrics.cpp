#include "animat/scenes/metrics.hpp"

namespace animat::scenes {

nlohmann::ordered_json metrics_json(const Experiment& experiment, const ExperimentResult& result) {
  const Scene& s = experiment.scene();
  const auto& m = result.oscillation;
  nlohmann::ordered_json j;
  j["oscillating"] = m.oscillating;
  if (!m.oscillating) j["reason"] = m.reason;
  j["frequency_hz"] = m.frequency_hz;
  j["lr_phase"] = m.lr_phase;
  j["phase_lag_per_segment"] = m.phase_lag_per_segment;
  j["lag_by_segment"] = m.lag_by_segment;
  j["scene"] = s.path.string();
  j["description"] = s.description;
  j["segments"] = s.cpg.segments;
  j["units"] = experiment.cpg().network().unit_count();
  j["duration_s"] = result.simulated_s;
  j["dt_s"] = s.simulation.dt_s;
  j["sample_interval_s"] = static_cast<double>(experiment.steps_per_sample()) * s.simulation.dt_s;
  j["steps"] = result.steps;
  j["drive"] = {{"global", s.drive.global},
                {"extra", s.drive.extra},
                {"extra_segments", s.drive.extra_segments},
                {"asymmetry", s.drive.asymmetry}};
  j["initial"] = {{"kick_left", s.initial.kick_left}};
  j["analysis"] = {{"settle_s", s.analysis.settle_s},
                   {"first_lag_segment", s.analysis.first_lag_segment},
                   {"last_lag_segment", s.analysis.last_lag_segment}};
  return j;
}

}  // namespace animat::scenes
