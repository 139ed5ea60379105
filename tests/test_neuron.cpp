// The Ekeberg unit (Ekeberg 1993, 1.2): parameter table, transfer function, the network's exp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <limits>

#include "animat/neural/network.hpp"
#include "animat/neural/neuron.hpp"

using namespace animat::neural;

TEST(Neuron, EkebergTableInSiUnits) {
  const UnitTable t = UnitTable::ekeberg();
  EXPECT_DOUBLE_EQ(t[UnitType::EIN].threshold, -0.2);
  EXPECT_DOUBLE_EQ(t[UnitType::EIN].gain, 1.8);
  EXPECT_DOUBLE_EQ(t[UnitType::EIN].tau_d_s, 0.030);
  EXPECT_DOUBLE_EQ(t[UnitType::EIN].adaptation, 0.3);
  EXPECT_DOUBLE_EQ(t[UnitType::EIN].tau_a_s, 0.400);
  EXPECT_DOUBLE_EQ(t[UnitType::CIN].threshold, 0.5);
  EXPECT_DOUBLE_EQ(t[UnitType::CIN].tau_d_s, 0.020);
  EXPECT_DOUBLE_EQ(t[UnitType::CIN].tau_a_s, 0.200);
  EXPECT_DOUBLE_EQ(t[UnitType::LIN].threshold, 8.0);
  EXPECT_DOUBLE_EQ(t[UnitType::LIN].gain, 0.5);
  EXPECT_DOUBLE_EQ(t[UnitType::LIN].tau_d_s, 0.050);
  EXPECT_DOUBLE_EQ(t[UnitType::LIN].adaptation, 0.0);
  EXPECT_DOUBLE_EQ(t[UnitType::MN].threshold, 0.1);
  EXPECT_DOUBLE_EQ(t[UnitType::MN].gain, 0.3);
  EXPECT_DOUBLE_EQ(t[UnitType::MN].tau_d_s, 0.020);
  EXPECT_DOUBLE_EQ(t[UnitType::EC].threshold, 0.0);
  EXPECT_DOUBLE_EQ(t[UnitType::EC].gain, 1.0);
  EXPECT_DOUBLE_EQ(t[UnitType::EC].tau_d_s, 0.020);
}

TEST(Neuron, Names) {
  for (UnitType t : kAllUnitTypes) EXPECT_EQ(unit_type_from_name(name(t)), t);
  EXPECT_EQ(unit_type_from_name("ein"), UnitType::EIN);
  EXPECT_EQ(unit_type_from_name("Mn"), UnitType::MN);
  EXPECT_EQ(unit_type_from_name("ec"), UnitType::EC);
  EXPECT_FALSE(unit_type_from_name("MNX").has_value());
  EXPECT_FALSE(unit_type_from_name("").has_value());
  EXPECT_EQ(name(Side::Left), "left");
  EXPECT_EQ(name(Side::Right), "right");
  EXPECT_EQ(opposite(Side::Left), Side::Right);
}

TEST(Neuron, TransferFunction) {
  const UnitTable t = UnitTable::ekeberg();
  // EIN: 1 − exp((−0.2 − 1.0)·1.8) − 0.2 − 0.3·0.1
  EXPECT_NEAR(unit_output(t[UnitType::EIN], 1.0, 0.2, 0.1), 1.0 - std::exp(-2.16) - 0.2 - 0.03, 1e-15);
  // At threshold the exponential is 1: silent, and never negative below it.
  EXPECT_EQ(unit_output(t[UnitType::MN], 0.1, 0.0, 0.0), 0.0);
  EXPECT_EQ(unit_output(t[UnitType::MN], -3.0, 0.0, 0.0), 0.0);
  // Inhibition subtracts one for one; saturation towards 1 for a large input.
  EXPECT_EQ(unit_output(t[UnitType::CIN], 5.0, 2.0, 0.0), 0.0);
  EXPECT_NEAR(unit_output(t[UnitType::CIN], 60.0, 0.0, 0.0), 1.0, 1e-15);
}

// The polynomial exp of the vectorised update: within 2 ulp of std::exp wherever the network can
// take it (the argument is (Θ − ξ+)·Γ), and clamped rather than overflowing outside [−708, 709].
TEST(Neuron, NetworkExpAccuracy) {
  double worst_ulps = 0.0;
  auto check = [&](double x) {
    const double ref = std::exp(x);
    const double got = network_exp(x);
    const double ulp = std::nextafter(ref, std::numeric_limits<double>::infinity()) - ref;
    worst_ulps = std::max(worst_ulps, std::abs(got - ref) / ulp);
  };
  for (int i = 0; i <= 400000; ++i) check(-60.0 + 70.0 * i / 400000.0);
  for (int i = 0; i <= 20000; ++i) check(-700.0 + 1400.0 * i / 20000.0);
  for (double x : {0.0, -0.0, 1e-300, -1e-300, 0.34657359027997264, -0.34657359027997264, 708.0, -707.9}) check(x);
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", worst_ulps);
  RecordProperty("network_exp_worst_ulps", text);
  EXPECT_LE(worst_ulps, 2.0);
  EXPECT_EQ(network_exp(0.0), 1.0);
  EXPECT_TRUE(std::isfinite(network_exp(1e6)));
  EXPECT_GE(network_exp(-1e6), 0.0);
  EXPECT_LT(network_exp(-1e6), 1e-300);
}

// One unit alone: the forward-Euler recursion of Ekeberg 1993 in closed form.
TEST(Neuron, SingleUnitEulerRecursion) {
  const UnitTable t = UnitTable::ekeberg();
  NetworkBuilder b;
  b.add_block("EIN", UnitType::EIN, Side::Left, 1, t[UnitType::EIN], 2.0);
  const Network net = std::move(b).build();
  NetworkState s = net.initial_state();
  s.drive[0] = 0.4;  // ξ+ target: 2.0 × 0.4 = 0.8
  const double dt = 0.0005;
  const double k = dt / 0.030;
  double theta = 0.0, u = 0.0;
  for (int n = 1; n <= 2000; ++n) {
    net.step(s, dt);
    theta += dt / 0.400 * (u - theta);
    const double xi = 0.8 * (1.0 - std::pow(1.0 - k, n));
    u = std::max(0.0, 1.0 - std::exp((-0.2 - xi) * 1.8) - 0.3 * theta);
    ASSERT_NEAR(s.xi_exc[0], xi, 1e-13) << "step " << n;
    ASSERT_NEAR(s.adaptation[0], theta, 1e-13) << "step " << n;
    ASSERT_NEAR(s.output[0], u, 1e-13) << "step " << n;
    ASSERT_EQ(s.xi_inh[0], 0.0);
  }
}
