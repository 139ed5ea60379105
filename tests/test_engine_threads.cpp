// Determinism across threads, and divergence as a flagged result.
#include <gtest/gtest.h>

#include "animat/engine/parameter_error.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <thread>

#include "animat/engine/body.hpp"
#include "animat/engine/drivers.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/engine/muscle.hpp"

using namespace animat::engine;

namespace {
constexpr double kDt = 5e-4;  // s

// Every link's pose and velocity after `steps` steps, as raw doubles.
std::vector<double> simulate(Backend backend, bool salamander, int steps) {
  const Body body = build_body(salamander ? salamander_body_params() : lamprey_body_params());
  Medium medium = salamander ? ground_medium() : water_medium();
  medium.ground.mu = 0.1;
  TravellingWave wave;
  wave.limb_amplitude = 0.1;
  auto m = make_mechanics(backend, body, medium);
  std::vector<double> l, r;
  Actuation a;
  for (int i = 0; i < steps; ++i) {
    travelling_wave_outputs(body, wave, m->time_s(), l, r);
    muscle_actuation(body, l, r, *m, a);
    m->step(a, kDt);
  }
  std::vector<double> out;
  for (int i = 0; i < body.link_count(); ++i) {
    const Pose2& p = m->link_pose(i);
    const Twist2& v = m->link_velocity(i);
    out.insert(out.end(), {p.x_m, p.y_m, p.theta_rad, v.vx_m_s, v.vy_m_s, v.omega_rad_s});
  }
  return out;
}

bool bit_identical(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

class EngineThreads : public ::testing::TestWithParam<Backend> {};
std::string backend_name(const ::testing::TestParamInfo<Backend>& info) { return to_string(info.param); }
}  // namespace

TEST_P(EngineThreads, TwoWorldsOnTwoThreadsMatchOneAloneBitForBit) {
  for (bool salamander : {false, true}) {
    const int steps = 4000;
    const std::vector<double> alone = simulate(GetParam(), salamander, steps);
    std::vector<double> a, b;
    std::thread ta([&] { a = simulate(GetParam(), salamander, steps); });
    std::thread tb([&] { b = simulate(GetParam(), salamander, steps); });
    ta.join();
    tb.join();
    EXPECT_TRUE(bit_identical(alone, a)) << (salamander ? "salamander" : "lamprey");
    EXPECT_TRUE(bit_identical(alone, b)) << (salamander ? "salamander" : "lamprey");
  }
}

TEST_P(EngineThreads, AbsurdTorqueDivergesWithAReasonAndStops) {
  const Body body = build_body(lamprey_body_params());
  auto m = make_mechanics(GetParam(), body, water_medium());
  Actuation a = Actuation::zero(body);
  a.torque_nm[4] = 1.0e3;  // N·m: ~10⁶ times the muscle's α
  int steps = 0;
  while (m->step(a, kDt)) {
    ++steps;
    ASSERT_LT(steps, 1000) << "never flagged";
  }
  EXPECT_TRUE(m->status().diverged);
  EXPECT_NE(m->status().reason.find("exceeds"), std::string::npos) << m->status().reason;
  EXPECT_GT(m->status().time_s, 0.0);
  const double t = m->time_s();
  EXPECT_FALSE(m->step(a, kDt));  // stays stopped
  EXPECT_EQ(m->time_s(), t);
}

TEST_P(EngineThreads, NonFiniteTorqueDivergesWithoutStepping) {
  const Body body = build_body(salamander_body_params());
  auto m = make_mechanics(GetParam(), body, ground_medium());
  Actuation a = Actuation::zero(body);
  ASSERT_TRUE(m->step(a, kDt));
  a.torque_nm[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(m->step(a, kDt));
  EXPECT_TRUE(m->status().diverged);
  EXPECT_NE(m->status().reason.find("joint 2"), std::string::npos) << m->status().reason;
  EXPECT_DOUBLE_EQ(m->time_s(), kDt);
  EXPECT_TRUE(std::isfinite(m->link_pose(0).x_m));
}

TEST_P(EngineThreads, BadInputIsRejectedClearly) {
  const Body body = build_body(lamprey_body_params());
  InitialState init;
  init.joint_angles_rad = {0.1, 0.2};
  EXPECT_THROW(make_mechanics(GetParam(), body, water_medium(), init), std::invalid_argument);
  Medium bad = ground_medium();
  bad.ground.mu = -1.0;
  try {
    make_mechanics(GetParam(), body, bad);
    FAIL() << "negative mu accepted";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field, "ground.mu") << e.what();
  }
  auto m = make_mechanics(GetParam(), body, water_medium());
  Actuation short_act;
  short_act.torque_nm.assign(3, 0.0);
  EXPECT_THROW(m->step(short_act, kDt), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Backends, EngineThreads, ::testing::Values(Backend::Ode, Backend::Reference), backend_name);
