// Pinned feet: the foot point stays put during stance while the limb turns about it and the body
// moves over it; it comes free at lift-off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <vector>

#include "animat/engine/body.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/engine/muscle.hpp"

using namespace animat::engine;

namespace {
constexpr double kDt = 5e-4;  // s

class EngineFeet : public ::testing::TestWithParam<Backend> {};
std::string backend_name(const ::testing::TestParamInfo<Backend>& info) { return to_string(info.param); }
}  // namespace

TEST_P(EngineFeet, PinnedFootStaysPutWhileTheBodyAdvancesOverIt) {
  const Body body = build_body(salamander_body_params());
  Medium ground = ground_medium();
  ground.ground.mu = 0.05;
  auto m = make_mechanics(GetParam(), body, ground);
  std::vector<double> left(body.joints.size(), 0.0), right(body.joints.size(), 0.0);
  // Fore-left limb (0) in stance with its flexor active: the propulsive stroke. Limb 3
  // (hind-right, its diagonal partner) also in stance; the other two in swing.
  for (int k : {0, 3}) left[body.limbs[k].joint] = 0.3;
  for (int k : {1, 2}) right[body.limbs[k].joint] = 0.3;
  Actuation a;
  muscle_actuation(body, left, right, *m, a);
  ASSERT_EQ(a.stance[0], 1);
  ASSERT_EQ(a.stance[1], 0);
  const Vec2 foot0 = m->foot_position(0);
  const double psi0 = m->joint_angle(body.limbs[0].joint);
  auto girdle = [&] {  // trunk point the fore limbs hang from
    const Pose2& p = m->link_pose(body.limbs[0].trunk_link);
    return Vec2{p.x_m - 0.015 * std::cos(p.theta_rad), p.y_m - 0.015 * std::sin(p.theta_rad)};
  };
  const Vec2 girdle0 = girdle();
  double max_drift = 0.0;
  for (int i = 0; i < 1000; ++i) {  // 0.5 s of stance
    muscle_actuation(body, left, right, *m, a);
    ASSERT_TRUE(m->step(a, kDt)) << m->status().reason;
    ASSERT_TRUE(m->foot_pinned(0));
    ASSERT_FALSE(m->foot_pinned(1));
    const Vec2 f = m->foot_position(0);
    max_drift = std::max(max_drift, std::hypot(f.x - foot0.x, f.y - foot0.y));
  }
  std::cout << to_string(GetParam()) << ": foot drift " << max_drift << " m, limb turned "
            << m->joint_angle(body.limbs[0].joint) - psi0 << " rad, girdle moved " << girdle().x - girdle0.x
            << " m in 0.5 s of stance\n";
  EXPECT_DOUBLE_EQ(m->foot_pin_point(0).x, foot0.x);
  EXPECT_LT(max_drift, 1e-6) << "foot drift " << max_drift << " m";
  // The limb turned about its foot (not locked) and the girdle travelled forward over it.
  EXPECT_GT(m->joint_angle(body.limbs[0].joint) - psi0, 0.1);
  EXPECT_GT(girdle().x - girdle0.x, 0.005) << "girdle moved " << girdle().x - girdle0.x << " m";
  // The pin's reaction shows in the constraint bucket of the limb.
  EXPECT_GT(
      std::hypot(m->forces().constraint[body.limbs[0].link].fx_n, m->forces().constraint[body.limbs[0].link].fy_n),
      0.0);

  // Lift-off: flexor below extensor; the foot is released and moves.
  std::swap(left[body.limbs[0].joint], right[body.limbs[0].joint]);
  for (int i = 0; i < 200; ++i) {
    muscle_actuation(body, left, right, *m, a);
    ASSERT_TRUE(m->step(a, kDt));
  }
  EXPECT_FALSE(m->foot_pinned(0));
  const Vec2 f = m->foot_position(0);
  EXPECT_GT(std::hypot(f.x - foot0.x, f.y - foot0.y), 1e-3);
}

// Stance flags mean nothing in water: no foot is ever pinned there.
TEST_P(EngineFeet, NoPinsInWater) {
  const Body body = build_body(salamander_body_params());
  auto m = make_mechanics(GetParam(), body, water_medium());
  Actuation a = Actuation::zero(body);
  a.stance.assign(4, 1);
  ASSERT_TRUE(m->step(a, kDt));
  for (int k = 0; k < 4; ++k) EXPECT_FALSE(m->foot_pinned(k));
}

TEST_P(EngineFeet, StanceMarginAndPinningSwitchFollowTheFeetParameters) {
  BodyParams p = salamander_body_params();
  auto stance_of = [&](const BodyParams& params, double flexor, double extensor) {
    const Body body = build_body(params);
    auto m = make_mechanics(GetParam(), body, ground_medium());
    std::vector<double> left(body.joints.size(), 0.0), right(body.joints.size(), 0.0);
    left[body.limbs[0].joint] = flexor;
    right[body.limbs[0].joint] = extensor;
    Actuation a;
    muscle_actuation(body, left, right, *m, a);
    EXPECT_TRUE(m->step(a, kDt));
    EXPECT_EQ(m->foot_pinned(0), a.stance[0] == 1);
    return a.stance[0] == 1;
  };
  EXPECT_TRUE(stance_of(p, 0.12, 0.10));  // the paper's rule: flexor > extensor
  p.feet.stance_margin = 0.05;
  EXPECT_FALSE(stance_of(p, 0.12, 0.10));  // within the margin: swing
  EXPECT_TRUE(stance_of(p, 0.16, 0.10));
  p.feet.pin = false;
  EXPECT_FALSE(stance_of(p, 0.16, 0.10));  // never pinned
  p.feet.stance_margin = -0.1;
  EXPECT_THROW(build_body(p), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Backends, EngineFeet, ::testing::Values(Backend::Ode, Backend::Reference), backend_name);

namespace {
// Open-loop MN activity of a trot at hz: fore-left and hind-right flexors together, the other
// diagonal half a cycle later (peak 0.4), every trunk joint's MNs alternating (peak trunk_peak) with
// a lag of 0.2 rad per joint.
void trot_activity(const Body& body, double t_s, double hz, double trunk_peak, std::vector<double>& left,
                   std::vector<double>& right) {
  const double w = 2.0 * std::numbers::pi * hz;
  left.assign(body.joints.size(), 0.0);
  right.assign(body.joints.size(), 0.0);
  for (std::size_t k = 0; k < body.limbs.size(); ++k) {
    const bool diagonal = (k == 0 || k == 3);
    const double s = std::sin(w * t_s + (diagonal ? 0.0 : std::numbers::pi) + 0.3);
    left[body.limbs[k].joint] = 0.4 * std::max(0.0, s);    // flexor
    right[body.limbs[k].joint] = 0.4 * std::max(0.0, -s);  // extensor
  }
  for (std::size_t j = 0; j < body.joints.size(); ++j) {
    if (body.joints[j].is_limb) continue;
    const double s = std::sin(w * t_s - 0.2 * static_cast<double>(j));
    left[j] = trunk_peak * std::max(0.0, s);
    right[j] = trunk_peak * std::max(0.0, -s);
  }
}

// The trunk's heading: its links' θ weighted by mass.
double trunk_heading(const Body& body, const Mechanics& m) {
  double sum = 0.0, mass = 0.0;
  for (int i = 0; i < body.trunk_link_count; ++i) {
    sum += body.links[i].mass_kg * m.link_pose(i).theta_rad;
    mass += body.links[i].mass_kg;
  }
  return sum / mass;
}
}  // namespace

// The body and the ground are mirror symmetric about the body's initial axis (x): left and right
// MNs swapped, at each girdle and along the trunk, give the mirror image of the motion (y and every
// link's θ negated, x the same).
TEST_P(EngineFeet, MirroredMuscleActivityGivesTheMirrorImageOfTheWalk) {
  const Body body = build_body(salamander_body_params());
  const Medium ground = ground_medium();
  auto a_m = make_mechanics(GetParam(), body, ground);
  auto b_m = make_mechanics(GetParam(), body, ground);
  const auto nj = body.joints.size();
  std::vector<double> left(nj), right(nj), mleft(nj), mright(nj);
  // The limb on the other side at the same girdle.
  auto partner = [&](std::size_t k) {
    for (std::size_t q = 0; q < body.limbs.size(); ++q)
      if (q != k && body.limbs[q].trunk_link == body.limbs[k].trunk_link) return q;
    return k;
  };
  Actuation a, b;
  double worst = 0.0, worst_theta = 0.0;
  for (int i = 0; i < 4000; ++i) {  // 2 s
    trot_activity(body, i * kDt, 2.5, 0.2, left, right);
    // Mirror: trunk left <-> right; a limb's flexor and extensor go to its partner's.
    for (std::size_t j = 0; j < nj; ++j) {
      if (!body.joints[j].is_limb) {
        mleft[j] = right[j];
        mright[j] = left[j];
      }
    }
    for (std::size_t k = 0; k < body.limbs.size(); ++k) {
      const auto jk = body.limbs[k].joint, jp = body.limbs[partner(k)].joint;
      mleft[jp] = left[jk];
      mright[jp] = right[jk];
    }
    muscle_actuation(body, left, right, *a_m, a);
    muscle_actuation(body, mleft, mright, *b_m, b);
    ASSERT_TRUE(a_m->step(a, kDt)) << a_m->status().reason;
    ASSERT_TRUE(b_m->step(b, kDt)) << b_m->status().reason;
    for (std::size_t l = 0; l < body.links.size(); ++l) {
      std::size_t ml = l;
      for (std::size_t k = 0; k < body.limbs.size(); ++k)
        if (static_cast<std::size_t>(body.limbs[k].link) == l) ml = body.limbs[partner(k)].link;
      const Pose2& p = a_m->link_pose(static_cast<int>(l));
      const Pose2& q = b_m->link_pose(static_cast<int>(ml));
      worst = std::max({worst, std::abs(p.x_m - q.x_m), std::abs(p.y_m + q.y_m)});
      worst_theta = std::max(worst_theta, std::abs(p.theta_rad + q.theta_rad));
    }
  }
  std::cout << to_string(GetParam()) << ": trunk heading " << trunk_heading(body, *a_m) << " and "
            << trunk_heading(body, *b_m) << " rad after 2 s; worst mirror error " << worst << " m, " << worst_theta
            << " rad\n";
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_theta, 1e-9);
}

// A trot whose activity is mirror symmetric (the mirror image is the same trot half a cycle on),
// on the shipped muscles: on ground μ 0.5 it walks on one heading from 4 s to 12 s; on μ 0.2 it
// spins on the spot. The straight walk is a state the body can leave by itself: which trots keep
// it depends on the friction, the stride frequency, the strokes' strength and the muscles
// (docs/reproduction.md §7b, tools/python/examples/open_loop_trot.py).
TEST_P(EngineFeet, AnOpenLoopTrotKeepsItsHeadingOnFrictionAndSpinsOnSlipperyGround) {
  const Body body = build_body(salamander_body_params());
  auto heading_change = [&](double mu, double* distance_m) {
    Medium ground = ground_medium();
    ground.ground.mu = mu;
    auto m = make_mechanics(GetParam(), body, ground);
    std::vector<double> left, right;
    Actuation a;
    constexpr double dt = 1e-3;  // s, the walking scenes' step
    double h4 = 0.0;
    Vec2 c4{};
    for (int i = 0; i < 12000; ++i) {
      if (i == 4000) {
        h4 = trunk_heading(body, *m);
        c4 = m->centre_of_mass();
      }
      trot_activity(body, i * dt, 2.5, 0.0, left, right);
      muscle_actuation(body, left, right, *m, a);
      EXPECT_TRUE(m->step(a, dt)) << m->status().reason;
    }
    const Vec2 c = m->centre_of_mass();
    *distance_m = std::hypot(c.x - c4.x, c.y - c4.y);
    return trunk_heading(body, *m) - h4;
  };
  double d_firm = 0.0, d_slippery = 0.0;
  const double firm = heading_change(0.5, &d_firm), slippery = heading_change(0.2, &d_slippery);
  std::cout << to_string(GetParam()) << ": heading change 4-12 s " << firm << " rad over " << d_firm << " m on μ 0.5, "
            << slippery << " rad over " << d_slippery << " m on μ 0.2\n";
  for (double mu : {0.25, 0.3, 0.35, 0.4, 0.45}) {  // between them, for docs/reproduction.md
    double d = 0.0;
    const double h = heading_change(mu, &d);
    std::cout << "  μ " << mu << ": " << h << " rad over " << d << " m\n";
  }
  EXPECT_LT(std::abs(firm), 0.05);
  EXPECT_GT(d_firm, 0.2);
  EXPECT_GT(std::abs(slippery), 3.0);
}
