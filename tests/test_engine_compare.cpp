// ODE against the reference mechanics on the lamprey in water and on a walking-like salamander on
// ground with pinned feet, both driven by a prescribed pattern (a stand-in for the closed loop).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "animat/engine/body.hpp"
#include "animat/engine/drivers.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/engine/muscle.hpp"

using namespace animat::engine;

namespace {
constexpr double kDt = 5e-4;  // s

struct RunResult {
  double speed_m_s = 0.0;                   // centre-of-mass speed over the second half
  std::vector<std::vector<double>> angles;  // trunk joint angles sampled every 10 ms
  int pin_events = 0;
};

RunResult run(Backend backend, const Body& body, const Medium& medium, const TravellingWave& wave, double duration_s,
              const MechanicsOptions& options = {}) {
  auto m = make_mechanics(backend, body, medium, {}, options);
  std::vector<double> l, r, angles;
  Actuation a;
  RunResult out;
  Vec2 c_half{};
  const int steps = static_cast<int>(std::lround(duration_s / kDt));
  std::vector<std::uint8_t> was(body.limbs.size(), 0);
  for (int i = 0; i < steps; ++i) {
    travelling_wave_outputs(body, wave, m->time_s(), l, r);
    muscle_actuation(body, l, r, *m, a);
    EXPECT_TRUE(m->step(a, kDt)) << m->status().reason;
    for (std::size_t k = 0; k < was.size(); ++k) {
      if (m->foot_pinned(static_cast<int>(k)) && !was[k]) ++out.pin_events;
      was[k] = m->foot_pinned(static_cast<int>(k)) ? 1 : 0;
    }
    if (i + 1 == steps / 2) c_half = m->centre_of_mass();
    if ((i + 1) % 20 == 0) {
      m->joint_angles(angles);
      angles.resize(static_cast<std::size_t>(body.trunk_joint_count));
      out.angles.push_back(angles);
    }
  }
  const Vec2 c = m->centre_of_mass();
  out.speed_m_s = std::hypot(c.x - c_half.x, c.y - c_half.y) / (duration_s / 2.0);
  return out;
}

double rms_diff(const RunResult& a, const RunResult& b) {
  double s = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.angles.size(); ++i)
    for (std::size_t j = 0; j < a.angles[i].size(); ++j) {
      const double d = a.angles[i][j] - b.angles[i][j];
      s += d * d;
      ++n;
    }
  return std::sqrt(s / static_cast<double>(n));
}
}  // namespace

TEST(EngineCompare, LampreySwimOdeMatchesReferenceOver10s) {
  const Body body = build_body(lamprey_body_params());
  const TravellingWave wave;  // 3 Hz, one wave per body
  const RunResult ode = run(Backend::Ode, body, water_medium(), wave, 10.0);
  const RunResult ref = run(Backend::Reference, body, water_medium(), wave, 10.0);
  const double rel = std::abs(ode.speed_m_s - ref.speed_m_s) / ref.speed_m_s;
  const double rms = rms_diff(ode, ref);
  std::cout << "lamprey swim: speed ode " << ode.speed_m_s << " m/s, reference " << ref.speed_m_s << " m/s, rel diff "
            << rel << ", joint-angle RMS diff " << rms << " rad\n";
  EXPECT_GT(ref.speed_m_s, 0.05);  // it swims (head first: see the travelling-wave test)
  EXPECT_LT(rel, 0.02);
  EXPECT_LT(rms, 0.02);
}

TEST(EngineCompare, WalkingLikeBodyWithPinnedFeetOdeMatchesReference) {
  const Body body = build_body(salamander_body_params());
  Medium ground = ground_medium();
  ground.ground.mu = 0.1;
  TravellingWave wave;
  wave.frequency_hz = 1.0;
  wave.lag_cycles_per_joint = 0.0;  // standing wave of the trunk
  wave.trunk_amplitude = 0.2;
  wave.limb_amplitude = 0.1;
  const RunResult ode = run(Backend::Ode, body, ground, wave, 10.0);
  const RunResult ref = run(Backend::Reference, body, ground, wave, 10.0);
  const double rel = std::abs(ode.speed_m_s - ref.speed_m_s) / ref.speed_m_s;
  const double rms = rms_diff(ode, ref);
  std::cout << "walking-like: speed ode " << ode.speed_m_s << " m/s, reference " << ref.speed_m_s << " m/s, rel diff "
            << rel << ", joint-angle RMS diff " << rms << " rad, " << ref.pin_events << " touch-downs\n";
  EXPECT_EQ(ode.pin_events, ref.pin_events);
  EXPECT_GE(ref.pin_events, 36);  // 4 limbs × ~10 cycles
  EXPECT_GT(ref.speed_m_s, 0.005);
  EXPECT_LT(rel, 0.05);
  EXPECT_LT(rms, 0.02);
}

// The implicit muscle spring-damper (the same discretisation on both backends) keeps the
// agreement of the explicit runs above, swimming and walking with pinned feet.
TEST(EngineCompare, ImplicitMusclesOdeMatchesReference) {
  MechanicsOptions implicit;
  implicit.muscles = MuscleScheme::Implicit;
  {
    const Body body = build_body(lamprey_body_params());
    const RunResult ode = run(Backend::Ode, body, water_medium(), TravellingWave{}, 10.0, implicit);
    const RunResult ref = run(Backend::Reference, body, water_medium(), TravellingWave{}, 10.0, implicit);
    const double rel = std::abs(ode.speed_m_s - ref.speed_m_s) / ref.speed_m_s;
    std::cout << "lamprey swim, implicit: speed ode " << ode.speed_m_s << " m/s, reference " << ref.speed_m_s
              << " m/s, rel diff " << rel << ", joint-angle RMS diff " << rms_diff(ode, ref) << " rad\n";
    EXPECT_GT(ref.speed_m_s, 0.05);
    EXPECT_LT(rel, 0.02);
    EXPECT_LT(rms_diff(ode, ref), 0.02);
  }
  {
    const Body body = build_body(salamander_body_params());
    Medium ground = ground_medium();
    ground.ground.mu = 0.1;
    TravellingWave wave;
    wave.frequency_hz = 1.0;
    wave.lag_cycles_per_joint = 0.0;
    wave.trunk_amplitude = 0.2;
    wave.limb_amplitude = 0.1;
    const RunResult ode = run(Backend::Ode, body, ground, wave, 10.0, implicit);
    const RunResult ref = run(Backend::Reference, body, ground, wave, 10.0, implicit);
    const double rel = std::abs(ode.speed_m_s - ref.speed_m_s) / ref.speed_m_s;
    std::cout << "walking-like, implicit: speed ode " << ode.speed_m_s << " m/s, reference " << ref.speed_m_s
              << " m/s, rel diff " << rel << ", joint-angle RMS diff " << rms_diff(ode, ref) << " rad\n";
    EXPECT_EQ(ode.pin_events, ref.pin_events);
    EXPECT_GE(ref.pin_events, 36);
    EXPECT_GT(ref.speed_m_s, 0.005);
    EXPECT_LT(rel, 0.05);
    EXPECT_LT(rms_diff(ode, ref), 0.02);
  }
}

// The prescribed head-to-tail wave drives the lamprey head first (+x).
TEST(EngineCompare, TravellingWaveSwimsHeadFirst) {
  const Body body = build_body(lamprey_body_params());
  for (Backend b : {Backend::Ode, Backend::Reference}) {
    auto m = make_mechanics(b, body, water_medium());
    std::vector<double> l, r;
    Actuation a;
    while (m->time_s() < 3.0) {
      travelling_wave_outputs(body, TravellingWave{}, m->time_s(), l, r);
      muscle_actuation(body, l, r, *m, a);
      ASSERT_TRUE(m->step(a, kDt));
    }
    EXPECT_GT(m->centre_of_mass_velocity().x, 0.05) << to_string(b);
    EXPECT_GT(m->link_pose(0).x_m, 0.2) << to_string(b);
  }
}

// The three ODE planar schemes are the same mechanics: each agrees with the reference.
TEST(EngineCompare, EveryOdePlanarSchemeMatchesTheReference) {
  const Body body = build_body(lamprey_body_params());
  auto ref = make_mechanics(Backend::Reference, body, water_medium());
  std::vector<std::unique_ptr<Mechanics>> odes;
  for (OdePlanarScheme s :
       {OdePlanarScheme::BallProjected, OdePlanarScheme::HingeRootPlane2D, OdePlanarScheme::HingePlane2DEach}) {
    MechanicsOptions opt;
    opt.ode_scheme = s;
    odes.push_back(make_mechanics(Backend::Ode, body, water_medium(), {}, opt));
  }
  std::vector<double> l, r;
  Actuation a;
  for (int i = 0; i < 4000; ++i) {
    travelling_wave_outputs(body, TravellingWave{}, ref->time_s(), l, r);
    muscle_actuation(body, l, r, *ref, a);
    ASSERT_TRUE(ref->step(a, kDt));
    for (auto& m : odes) {
      muscle_actuation(body, l, r, *m, a);
      ASSERT_TRUE(m->step(a, kDt));
    }
  }
  for (std::size_t s = 0; s < odes.size(); ++s) {
    for (int j = 0; j < body.joint_count(); ++j)
      EXPECT_NEAR(odes[s]->joint_angle(j), ref->joint_angle(j), 1e-6) << "scheme " << s << " joint " << j;
    EXPECT_NEAR(odes[s]->link_pose(0).x_m, ref->link_pose(0).x_m, 1e-6) << "scheme " << s;
  }
}
