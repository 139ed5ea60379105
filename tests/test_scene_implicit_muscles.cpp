// The implicit muscle spring-damper (mechanics.muscles = implicit, docs/model-mechanics.md): with
// the damping δ ten times the shipped one (300 N·mm·ms) the explicit step diverges at the scenes'
// 1 ms (δ dt / I > 2 on the light tail links); the implicit step runs on both backends and swims
// at the speed of an explicit run at a tenth of the step.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/scene.hpp"
#include "paths.hpp"

using namespace animat;
using namespace animat::scenes;

namespace {

ExperimentResult swim(const std::string& backend, const std::string& muscles, const std::string& dt) {
  Experiment e(load_scene(test::shipped_scene("lamprey_swim.toml"),
                          {"muscle.trunk.delta=3e-4", "mechanics.backend=" + backend, "mechanics.muscles=" + muscles,
                           "simulation.dt_s=" + dt, "simulation.sample_interval_s=0.01"}));
  return e.run();
}

}  // namespace

TEST(ImplicitMuscles, StrongDampingDivergesExplicitAndRunsImplicitOnBothBackends) {
  for (const std::string backend : {"ode", "reference"}) {
    SCOPED_TRACE(backend);
    const ExperimentResult explicit_1ms = swim(backend, "explicit", "0.001");
    EXPECT_TRUE(explicit_1ms.diverged);
    EXPECT_LT(explicit_1ms.simulated_s, 0.05) << explicit_1ms.divergence_reason;

    const ExperimentResult implicit_1ms = swim(backend, "implicit", "0.001");
    const ExperimentResult explicit_fine = swim(backend, "explicit", "0.0001");
    ASSERT_FALSE(implicit_1ms.diverged) << implicit_1ms.divergence_reason;
    ASSERT_FALSE(explicit_fine.diverged) << explicit_fine.divergence_reason;
    ASSERT_TRUE(implicit_1ms.locomotion && explicit_fine.locomotion);
    // Measured: 0.08211 (implicit, 1 ms) against 0.08217 m/s (explicit, 0.1 ms), 0.07 % apart.
    const double fine = explicit_fine.locomotion->speed_m_s;
    EXPECT_NEAR(implicit_1ms.locomotion->speed_m_s, fine, 0.005 * fine);
  }
}
