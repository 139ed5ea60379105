// ODE's internal errors end one run, never the process: a body the engine accepts (finite, > 0)
// but whose masses and inertias are subnormal makes ODE fail its own assertions (a degenerate
// mass matrix or quaternion normalisation). Without the error and debug handlers ODE would call
// abort(); with them the failure is an exception at construction or a diverged step.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "animat/engine/body.hpp"
#include "animat/engine/mechanics.hpp"

using namespace animat::engine;

namespace {

// The lamprey's trunk at a density so low that each link's inertia is subnormal (about 1e-309).
Body degenerate_body() {
  BodyParams p = lamprey_body_params();
  p.density_kg_m3 = 1e-300;
  return build_body(p);
}

// Steps until the run ends; returns the reason ODE gave, or "" if it did not fail.
std::string run_until_failure(Mechanics& m, int steps) {
  Actuation a;
  a.torque_nm.assign(static_cast<std::size_t>(m.body().joint_count()), 1e-3);
  a.stance.assign(static_cast<std::size_t>(m.body().limb_count()), false);
  for (int i = 0; i < steps; ++i)
    if (!m.step(a, 1e-3)) return m.status().reason;
  return "";
}

}  // namespace

TEST(EngineOdeErrors, DegenerateMassIsAFailureNotAnAbort) {
  const Body body = degenerate_body();
  ASSERT_GT(body.links[0].inertia_kg_m2, 0.0);  // the engine's own checks let it through
  std::string reason;
  try {
    auto m = make_mechanics(Backend::Ode, body, Medium{}, InitialState{}, MechanicsOptions{});
    reason = run_until_failure(*m, 100);
    EXPECT_TRUE(m->status().diverged);
  } catch (const std::invalid_argument& e) {
    reason = e.what();
  }
  // Either way the reason is ODE's own message, passed on.
  EXPECT_NE(reason.find("ODE"), std::string::npos) << reason;
}

// After one ODE failure the next world is built and stepped normally: the handler left ODE usable.
TEST(EngineOdeErrors, OdeWorksAfterAFailure) {
  try {
    auto bad = make_mechanics(Backend::Ode, degenerate_body(), Medium{}, InitialState{}, MechanicsOptions{});
    run_until_failure(*bad, 100);
  } catch (const std::invalid_argument&) {
  }
  const Body body = build_body(lamprey_body_params());
  auto m = make_mechanics(Backend::Ode, body, Medium{}, InitialState{}, MechanicsOptions{});
  EXPECT_EQ(run_until_failure(*m, 100), "");
  EXPECT_FALSE(m->status().diverged);
}
