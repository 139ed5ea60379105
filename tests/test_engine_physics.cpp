// One physical expectation per test, on tiny inline bodies, run on both backends.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "animat/engine/body.hpp"
#include "animat/engine/drivers.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/engine/muscle.hpp"

using namespace animat::engine;

namespace {

constexpr double kDt = 5e-4;  // s, numerics [I]

// A short trunk of `links` uniform links (30 mm × 20 mm × 30 mm).
BodyParams chain_params(int links) {
  BodyParams p;
  p.trunk.link_count = links;
  p.trunk.widths_m.assign(static_cast<std::size_t>(links), 0.020);
  p.trunk.c_perp.assign(static_cast<std::size_t>(links), 1.0);
  p.trunk.lambda_par.assign(static_cast<std::size_t>(links), 0.2);
  return p;
}

class EnginePhysics : public ::testing::TestWithParam<Backend> {};

std::string backend_name(const ::testing::TestParamInfo<Backend>& info) { return to_string(info.param); }

}  // namespace

// Internal torques only (vacuum): linear momentum is conserved to round-off (joint reactions are
// equal and opposite) and angular momentum to the integrator's O(dt²) error while the joints
// swing at up to ~40 rad/s (measured: 5.7e-9 of 1.4e-4 kg·m²/s at dt = 0.5 ms, 7e-10 at 0.25 ms).
TEST_P(EnginePhysics, MomentumConservedWithoutExternalForces) {
  const Body body = build_body(chain_params(4));
  InitialState init;
  init.velocity = {0.05, -0.02, 0.5};
  auto m = make_mechanics(GetParam(), body, vacuum_medium(), init);
  const Vec2 p0 = m->linear_momentum();
  const double l0 = m->angular_momentum_z({0.0, 0.0});
  Actuation a = Actuation::zero(body);
  double max_dp = 0.0, max_dl = 0.0, max_rate = 0.0;
  for (int i = 0; i < 4000; ++i) {
    const double t = m->time_s();
    for (int j = 0; j < body.joint_count(); ++j)
      a.torque_nm[j] = 2e-4 * std::sin(2.0 * std::numbers::pi * (3.0 * t + 0.3 * j));
    ASSERT_TRUE(m->step(a, kDt)) << m->status().reason;
    const Vec2 p = m->linear_momentum();
    max_dp = std::max(max_dp, std::hypot(p.x - p0.x, p.y - p0.y));
    max_dl = std::max(max_dl, std::abs(m->angular_momentum_z({0.0, 0.0}) - l0));
    max_rate = std::max(max_rate, std::abs(m->joint_rate(1)));
  }
  EXPECT_GT(max_rate, 1.0);                            // the joints really moved (rad/s)
  const double p_scale = body.total_mass_kg() * 0.05;  // kg·m/s
  EXPECT_LT(max_dp, 1e-12 * p_scale) << "linear momentum drift " << max_dp;
  EXPECT_LT(max_dl, 1e-4 * std::abs(l0)) << "angular momentum drift " << max_dl << " of " << l0;
}

// Water drag alone (no muscles, free joints): kinetic energy never rises and decays.
TEST_P(EnginePhysics, DragOnlyRemovesKineticEnergy) {
  const Body body = build_body(chain_params(3));
  InitialState init;
  init.velocity = {0.3, 0.1, 2.0};
  init.joint_angles_rad = {0.3, -0.2};
  auto m = make_mechanics(GetParam(), body, water_medium(), init);
  Actuation a = Actuation::zero(body);
  double e = m->kinetic_energy();
  const double e0 = e;
  for (int i = 0; i < 2000; ++i) {
    ASSERT_TRUE(m->step(a, kDt));
    const double e1 = m->kinetic_energy();
    ASSERT_LE(e1, e * (1.0 + 1e-9)) << "step " << i;
    e = e1;
  }
  EXPECT_LT(e, 0.5 * e0);
  // The water bucket does negative work on every link at the last step.
  for (int i = 0; i < body.link_count(); ++i) {
    const Wrench2& w = m->forces().water[i];
    const Twist2& v = m->link_velocity(i);
    EXPECT_LE(w.fx_n * v.vx_m_s + w.fy_n * v.vy_m_s, 0.0);
    EXPECT_EQ(m->forces().ground[i].fx_n, 0.0);
  }
}

// A single link sliding on ground decelerates at μ g and stops after v0/(μ g) s, v0²/(2 μ g) m.
TEST_P(EnginePhysics, FrictionStopsASlidingLinkInTimeV0OverMuG) {
  const Body body = build_body(chain_params(1));
  Medium ground = ground_medium();
  ground.ground.mu = 0.5;
  const double v0 = 0.5, c = std::cos(0.6), s = std::sin(0.6);
  InitialState init;
  init.velocity = {v0 * c, v0 * s, 0.0};
  auto m = make_mechanics(GetParam(), body, ground, init);
  Actuation a = Actuation::zero(body);
  const double mu_g = ground.ground.mu * ground.ground.g_m_s2;
  const double v_stop = 0.02;  // m/s: "stopped" with the smoothing band (5 mm/s) still ahead
  double t_stop = -1.0;
  const double t_end = 2.0 * v0 / mu_g;
  while (m->time_s() < t_end) {
    ASSERT_TRUE(m->step(a, kDt));
    const Twist2& v = m->link_velocity(0);
    // Friction opposes the motion: the direction never changes.
    ASSERT_GE(v.vx_m_s * c + v.vy_m_s * s, -1e-12);
    if (t_stop < 0.0 && std::hypot(v.vx_m_s, v.vy_m_s) < v_stop) t_stop = m->time_s();
  }
  const double predicted = (v0 - v_stop) / mu_g;
  EXPECT_NEAR(t_stop, predicted, 0.005 * predicted + kDt);
  const Twist2& v = m->link_velocity(0);
  EXPECT_LT(std::hypot(v.vx_m_s, v.vy_m_s), 1e-6);
  const Pose2& p = m->link_pose(0);
  const double distance = std::hypot(p.x_m, p.y_m);
  EXPECT_NEAR(distance, v0 * v0 / (2.0 * mu_g), 0.01 * v0 * v0 / (2.0 * mu_g));
}

// Limbs get no ground friction; trunk links do.
TEST_P(EnginePhysics, GroundFrictionActsOnTrunkLinksOnly) {
  const Body body = build_body(salamander_body_params());
  InitialState init;
  init.velocity = {0.1, 0.0, 0.0};
  auto m = make_mechanics(GetParam(), body, ground_medium(), init);
  ASSERT_TRUE(m->step(Actuation::zero(body), kDt));
  for (int i = 0; i < body.link_count(); ++i) {
    const double f = m->forces().ground[i].fx_n;
    if (body.links[i].kind == LinkKind::Limb) {
      EXPECT_EQ(f, 0.0) << "link " << i;
    } else {
      // Smoothed: μ g m v/√(v² + v_s²) at v = 0.1 m/s, v_s = 5 mm/s.
      const double full = 0.5 * 9.81 * body.links[i].mass_kg;
      EXPECT_NEAR(f, -full * 0.1 / std::hypot(0.1, 0.005), 1e-9 * full) << "link " << i;
    }
  }
}

// More left than right MN output bends a trunk joint to the left (φ > 0) and it settles where the
// muscle torque vanishes: φ = α (M_L − M_R) / (β (M_L + M_R + γ)).
TEST_P(EnginePhysics, MuscleBendsTrunkJointTowardsTheMoreActiveSide) {
  const Body body = build_body(chain_params(2));
  for (double sign : {1.0, -1.0}) {
    auto m = make_mechanics(GetParam(), body, vacuum_medium());
    const double ml = sign > 0 ? 0.6 : 0.1, mr = sign > 0 ? 0.1 : 0.6;
    std::vector<double> left{ml}, right{mr};
    Actuation a;
    for (int i = 0; i < 6000; ++i) {
      muscle_actuation(body, left, right, *m, a);
      ASSERT_TRUE(m->step(a, kDt));
    }
    const MuscleParams& p = body.trunk_muscle;
    const double expected = p.alpha_nm * (ml - mr) / (p.beta_nm_per_rad * (ml + mr + p.gamma));
    EXPECT_GT(sign * m->joint_angle(0), 0.1);
    EXPECT_NEAR(m->joint_angle(0), expected, 1e-3 * std::abs(expected));
    // Bent to the left: with the head still pointing +x-ish, link 1 lies to the head's right of
    // its axis rotated clockwise, i.e. the tail swings to +y relative to the head's axis.
    const Pose2& h = m->link_pose(0);
    const Pose2& t = m->link_pose(1);
    const double lateral = -std::sin(h.theta_rad) * (t.x_m - h.x_m) + std::cos(h.theta_rad) * (t.y_m - h.y_m);
    EXPECT_GT(sign * lateral, 0.0);
  }
}

// The implicit spring-damper is backward Euler: the torque the step applied (muscle bucket) is
// −k Δφ − c dΔφ/dt of the state at the END of the step, and a damping far beyond the explicit
// limit (c dt / I ≈ 21 here) neither diverges nor overshoots: the bend creeps back to 0.
TEST_P(EnginePhysics, ImplicitSpringDamperIsBackwardEulerAndStableWhenStiff) {
  const Body body = build_body(chain_params(2));
  InitialState init;
  init.joint_angles_rad = {0.4};
  auto m = make_mechanics(GetParam(), body, vacuum_medium(), init);
  Actuation a = Actuation::zero(body);
  const double k = 0.2, c = 6e-2;  // N·m/rad, N·m·s/rad
  a.stiffness_nm_per_rad = {k};
  a.damping_nms_per_rad = {c};
  const double inertia = body.links[1].inertia_kg_m2;
  ASSERT_GT(c * kDt / inertia, 20.0);  // the explicit step would blow up
  double previous = m->joint_angle(0);
  for (int i = 0; i < 400; ++i) {
    ASSERT_TRUE(m->step(a, kDt)) << m->status().reason;
    const double angle = m->joint_angle(0), rate = m->joint_rate(0);
    const Joint& jt = body.joints[0];
    const double torque = jt.sign * m->forces().muscle[static_cast<std::size_t>(jt.link_a)].torque_nm;
    EXPECT_NEAR(torque, -k * angle - c * rate, 1e-6 * k * 0.4) << "step " << i;
    EXPECT_NEAR(m->forces().muscle[static_cast<std::size_t>(jt.link_b)].torque_nm,
                -m->forces().muscle[static_cast<std::size_t>(jt.link_a)].torque_nm, 1e-15);
    EXPECT_GE(angle, 0.0);
    EXPECT_LE(angle, previous + 1e-12);
    previous = angle;
  }
  EXPECT_LT(previous, 0.4 * 0.95);  // it did relax
  // The wrong sizes are a programming error.
  a.damping_nms_per_rad.clear();
  EXPECT_THROW(m->step(a, kDt), std::invalid_argument);
}

// Flexor > extensor swings a limb backwards (foot towards the tail) on both sides.
TEST_P(EnginePhysics, FlexorSwingsEitherLimbBackwards) {
  const Body body = build_body(salamander_body_params());
  auto m = make_mechanics(GetParam(), body, vacuum_medium());
  std::vector<double> left(body.joints.size(), 0.0), right(body.joints.size(), 0.0);
  for (const Limb& limb : body.limbs) {
    left[limb.joint] = 0.02;  // flexor
    right[limb.joint] = 0.0;  // extensor
  }
  Actuation a;
  for (int i = 0; i < 2000; ++i) {
    muscle_actuation(body, left, right, *m, a);
    ASSERT_TRUE(m->step(a, kDt));
  }
  const Pose2& head = m->link_pose(0);
  for (int k = 0; k < body.limb_count(); ++k) {
    const Limb& limb = body.limbs[k];
    EXPECT_GT(m->joint_angle(limb.joint), 0.05) << "limb " << k;
    const Pose2& girdle_link = m->link_pose(limb.trunk_link);
    const Vec2 foot = m->foot_position(k);
    // Foot behind the girdle point along the head's heading.
    const double gx = girdle_link.x_m - 0.015 * std::cos(girdle_link.theta_rad);
    const double gy = girdle_link.y_m - 0.015 * std::sin(girdle_link.theta_rad);
    EXPECT_LT(std::cos(head.theta_rad) * (foot.x - gx) + std::sin(head.theta_rad) * (foot.y - gy), 0.0) << "limb " << k;
  }
}

// Joint angles given at the start come back unchanged, and mean the same placement, on both
// backends (φ_j = θ_j − θ_{j+1}, > 0 bent to the left).
TEST_P(EnginePhysics, JointAngleConventionRoundTrips) {
  const Body body = build_body(salamander_body_params());
  InitialState init;
  init.head = {0.1, -0.05, 0.4};
  init.joint_angles_rad = {0.3, -0.2, 0.1, 0.0, 0.25, -0.1, 0.05, 0.2, -0.3, 0.4, -0.4, 0.2, 0.1};
  auto m = make_mechanics(GetParam(), body, vacuum_medium(), init);
  for (int j = 0; j < body.joint_count(); ++j)
    EXPECT_NEAR(m->joint_angle(j), init.joint_angles_rad[j], 1e-12) << "joint " << j;
  EXPECT_NEAR(m->link_pose(0).theta_rad - m->link_pose(1).theta_rad, 0.3, 1e-12);
  EXPECT_NEAR(m->link_pose(0).x_m, 0.1, 1e-15);
  // Left forelimb (limb 0): θ_limb = θ_link0 + π/2 + ψ.
  EXPECT_NEAR(m->link_pose(10).theta_rad - m->link_pose(0).theta_rad, std::numbers::pi / 2 + 0.4, 1e-12);
  // Right forelimb: θ_limb = θ_link0 − π/2 − ψ.
  EXPECT_NEAR(m->link_pose(11).theta_rad - m->link_pose(0).theta_rad, -std::numbers::pi / 2 + 0.4, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Backends, EnginePhysics, ::testing::Values(Backend::Ode, Backend::Reference), backend_name);

// Both backends report the same joint angles for the same initial placement and torques.
TEST(EngineConvention, JointAngleSignIdenticalOnBothBackends) {
  const Body body = build_body(chain_params(3));
  auto ode = make_mechanics(Backend::Ode, body, vacuum_medium());
  auto ref = make_mechanics(Backend::Reference, body, vacuum_medium());
  Actuation a = Actuation::zero(body);
  a.torque_nm = {1e-4, -1e-4};
  for (int i = 0; i < 200; ++i) {
    ASSERT_TRUE(ode->step(a, kDt));
    ASSERT_TRUE(ref->step(a, kDt));
  }
  EXPECT_GT(ode->joint_angle(0), 0.01);
  EXPECT_LT(ode->joint_angle(1), -0.01);
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(ode->joint_angle(j), ref->joint_angle(j), 1e-9);
    EXPECT_NEAR(ode->joint_rate(j), ref->joint_rate(j), 1e-7);
  }
}

// 60 s of swimming: ODE's bodies never leave the z = 0 plane (checked before any projection).
TEST(EnginePlanar, OdeStaysInThePlaneOver60s) {
  const Body body = build_body(lamprey_body_params());
  for (OdePlanarScheme scheme : {OdePlanarScheme::BallProjected, OdePlanarScheme::HingeRootPlane2D}) {
    MechanicsOptions opt;
    opt.ode_scheme = scheme;
    auto m = make_mechanics(Backend::Ode, body, water_medium(), {}, opt);
    TravellingWave wave;
    std::vector<double> l, r;
    Actuation a;
    while (m->time_s() < 60.0) {
      travelling_wave_outputs(body, wave, m->time_s(), l, r);
      muscle_actuation(body, l, r, *m, a);
      ASSERT_TRUE(m->step(a, kDt)) << m->status().reason;
    }
    EXPECT_GT(m->centre_of_mass().x, 5.0);  // it swam metres
    EXPECT_LT(m->out_of_plane_drift(), 1e-9) << "scheme " << static_cast<int>(scheme);
  }
}

// The counter-flow band (speed barrier): water moves towards −x inside it and is still outside;
// a link at rest inside is dragged downstream with F∥ = −λ∥ v_rel|v_rel|.
TEST(EngineMedium, CounterFlowBandDragsDownstreamOnlyInside) {
  Medium water = water_medium();
  water.water.counter_flow = {true, 0.30, 0.15, 0.2};
  EXPECT_EQ(water_velocity(water, 0.29, 0.0).x, 0.0);
  EXPECT_EQ(water_velocity(water, 0.30, 5.0).x, -0.2);
  EXPECT_EQ(water_velocity(water, 0.449, -1.0).x, -0.2);
  EXPECT_EQ(water_velocity(water, 0.45, 0.0).x, 0.0);
  EXPECT_EQ(water_velocity(ground_medium(), 0.35, 0.0).x, 0.0);
  const Body body = build_body(chain_params(1));  // λ∥ = 0.2, λ⊥ = 0.45
  for (double x : {0.2, 0.35}) {
    for (double theta : {0.0, std::numbers::pi / 2.0}) {
      InitialState init;
      init.head = {x, 0.0, theta};
      auto m = make_mechanics(Backend::Reference, body, water, init);
      ASSERT_TRUE(m->step(Actuation::zero(body), kDt));
      const Wrench2& w = m->forces().water[0];
      const bool inside = x > 0.3;
      const double lambda = theta == 0.0 ? 0.2 : 0.45;  // flow along the link or across it
      EXPECT_NEAR(w.fx_n, inside ? -lambda * 0.2 * 0.2 : 0.0, 1e-15) << x << " " << theta;
      EXPECT_NEAR(w.fy_n, 0.0, 1e-15);
    }
  }
  Medium bad = water;
  bad.water.counter_flow.speed_m_s = -1.0;
  EXPECT_THROW(validate(bad), std::invalid_argument);
}
