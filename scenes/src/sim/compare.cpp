#include "animat/scenes/compare.hpp"

#include <cmath>
#include <limits>

#include "animat/scenes/summary.hpp"

namespace animat::scenes {
namespace {

Scene on_backend(const Scene& scene, engine::Backend backend) {
  Scene s = scene;
  s.backend = backend;
  return s;
}

nlohmann::ordered_json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json backend_json(const Scene& scene, const ExperimentResult& r) {
  const Summary m = summarise(scene, r);
  nlohmann::ordered_json j;
  j["speed_m_s"] = m.speed_m_s ? number_or_null(*m.speed_m_s) : nullptr;
  j["heading_change_rad"] = m.heading_change_rad ? number_or_null(*m.heading_change_rad) : nullptr;
  j["frequency_hz"] = m.frequency_hz;
  j["phase_lag_per_segment"] = m.phase_lag_per_segment;
  j["diverged"] = m.diverged;
  if (m.diverged) j["divergence_reason"] = m.divergence_reason;
  return j;
}

}  // namespace

BackendComparison compare_backends(const Scene& scene) {
  if (!scene.closed_loop())
    throw SceneError((scene.path.empty() ? std::string("built-in scene") : scene.path.string()) +
                     ": body.kind = none: there is no mechanics to compare (use a closed-loop scene)");
  Experiment ode(on_backend(scene, engine::Backend::Ode));
  Experiment ref(on_backend(scene, engine::Backend::Reference));
  const auto& body = ode.mechanics()->body();
  const long long every = ode.steps_per_sample();
  const double settle_s = scene.analysis.settle_s;

  BackendComparison c;
  double sum_sq = 0.0;
  long long n_sq = 0;
  auto compare_now = [&] {
    const auto& a = ode.mechanics()->link_pose(0);
    const auto& b = ref.mechanics()->link_pose(0);
    c.head_path_max_dev_mm = std::max(c.head_path_max_dev_mm, 1e3 * std::hypot(a.x_m - b.x_m, a.y_m - b.y_m));
    if (ode.time_s() + 1e-12 >= settle_s) {
      for (int j = 0; j < body.trunk_joint_count; ++j) {
        const double d = ode.mechanics()->joint_angle(j) - ref.mechanics()->joint_angle(j);
        sum_sq += d * d;
        ++n_sq;
      }
    }
    ++c.samples_compared;
  };
  ode.start();
  ref.start();
  compare_now();
  for (;;) {
    const bool more_a = ode.advance();
    const bool more_b = ref.advance();
    const bool diverged = ode.result().diverged || ref.result().diverged;
    if (diverged) break;
    if (ode.step_index() % every == 0) compare_now();
    if (!more_a || !more_b) break;
  }
  c.ode = ode.result();
  c.reference = ref.result();
  c.joint_angle_rms_diff_rad = n_sq ? std::sqrt(sum_sq / static_cast<double>(n_sq)) : 0.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (c.ode.locomotion && c.reference.locomotion && !c.ode.diverged && !c.reference.diverged) {
    const double a = c.ode.locomotion->speed_m_s, b = c.reference.locomotion->speed_m_s;
    c.speed_rel_diff = std::abs(a - b) / std::abs(b);
  } else {
    c.speed_rel_diff = nan;
  }
  return c;
}

nlohmann::ordered_json comparison_json(const Scene& scene, const BackendComparison& c) {
  nlohmann::ordered_json j;
  j["scene"] = scene.path.string();
  j["duration_s"] = scene.simulation.duration_s;
  j["dt_s"] = scene.simulation.dt_s;
  j["settle_s"] = scene.analysis.settle_s;
  j["ode"] = backend_json(scene, c.ode);
  j["reference"] = backend_json(scene, c.reference);
  j["speed_rel_diff"] = number_or_null(c.speed_rel_diff);
  j["head_path_max_dev_mm"] = c.head_path_max_dev_mm;
  j["joint_angle_rms_diff_rad"] = c.joint_angle_rms_diff_rad;
  j["samples_compared"] = c.samples_compared;
  return j;
}

}  // namespace animat::scenes
