#pragma once
// ODE against the reference mechanics on one scene: both backends stepped in lockstep (so nothing
// is held but the running sums), compared at every trace sample.
#include <nlohmann/json.hpp>

#include "animat/scenes/experiment.hpp"

namespace animat::scenes {

struct BackendComparison {
  ExperimentResult ode;
  ExperimentResult reference;
  // |speed_ode − speed_ref| / |speed_ref|; NaN when either has no speed (diverged before settling).
  double speed_rel_diff = 0.0;
  // Largest distance between the two head-link centres at the same sample, over the whole run, mm.
  double head_path_max_dev_mm = 0.0;
  // RMS over samples (after analysis.settle_s) and trunk joints of the joint-angle difference, rad.
  double joint_angle_rms_diff_rad = 0.0;
  long long samples_compared = 0;
};

// The scene's own backend setting is ignored: it runs once on each. Throws SceneError for a
// neural-only scene.
BackendComparison compare_backends(const Scene& scene);

nlohmann::ordered_json comparison_json(const Scene& scene, const BackendComparison& c);

}  // namespace animat::scenes
