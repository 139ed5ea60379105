// build_body against paper Table 2 (Table 2 reconstructed) and 4.3, and its input checks.
#include <gtest/gtest.h>

#include "animat/engine/parameter_error.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "animat/engine/body.hpp"

using namespace animat::engine;

namespace {
// paper Table 2: link, m (g), I (g·mm²); links 6-9 are "≈" in the table.
struct Row {
  double m_g, i_g_mm2;
  bool exact;
};
const Row kTable[10] = {{14.1, 1414, true}, {14.1, 1414, true}, {14.1, 1414, true}, {14.1, 1414, true},
                        {12.2, 1137, true}, {10.0, 871, false}, {7.8, 644, false},  {5.6, 441, false},
                        {3.4, 259, false},  {1.2, 90, true}};

// The field a bad BodyParams is reported under, relative to BodyParams (scenes maps it to a key).
std::string message_of(const BodyParams& p) {
  try {
    build_body(p);
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.owner, "body");
    return e.field + " " + e.problem;
  }
  return "";
}
}  // namespace

TEST(EngineBody, LampreyReproducesModelTable42) {
  const Body b = build_body(lamprey_body_params());
  ASSERT_EQ(b.link_count(), 10);
  ASSERT_EQ(b.joint_count(), 9);
  EXPECT_EQ(b.limb_count(), 0);
  for (int i = 0; i < 10; ++i) {
    const Link& l = b.links[i];
    const double m_g = l.mass_kg * 1e3;
    const double i_g_mm2 = l.inertia_kg_m2 * 1e9;
    // The table prints m to 0.1 g and I to 1 g·mm²; "≈" rows are good to about 1 %.
    if (kTable[i].exact) {
      EXPECT_NEAR(m_g, kTable[i].m_g, 0.05) << "link " << i;
      EXPECT_NEAR(i_g_mm2, kTable[i].i_g_mm2, 0.5) << "link " << i;
    } else {
      EXPECT_NEAR(m_g, kTable[i].m_g, 0.01 * kTable[i].m_g + 0.05) << "link " << i;
      EXPECT_NEAR(i_g_mm2, kTable[i].i_g_mm2, 0.01 * kTable[i].i_g_mm2) << "link " << i;
    }
    EXPECT_NEAR(l.lambda_perp, 0.45, 1e-12) << "link " << i;
    EXPECT_DOUBLE_EQ(l.lambda_par, i < 2 ? 0.2 : 0.0) << "link " << i;
    EXPECT_EQ(l.kind, LinkKind::Trunk);
  }
  EXPECT_NEAR(b.total_mass_kg() * 1e3, 4 * 14.137 + 12.16 + 9.97 + 7.78 + 5.58 + 3.39 + 1.20, 0.1);
}

TEST(EngineBody, SalamanderLimbsMatchModel43AndAttachAtJoints1And4) {
  const Body b = build_body(salamander_body_params());
  ASSERT_EQ(b.link_count(), 14);
  ASSERT_EQ(b.joint_count(), 13);
  ASSERT_EQ(b.limb_count(), 4);
  const Side sides[4] = {Side::Left, Side::Right, Side::Left, Side::Right};
  const Girdle girdles[4] = {Girdle::Fore, Girdle::Fore, Girdle::Hind, Girdle::Hind};
  for (int k = 0; k < 4; ++k) {
    const Limb& limb = b.limbs[k];
    const Link& l = b.links[limb.link];
    EXPECT_EQ(limb.link, 10 + k);
    EXPECT_EQ(limb.joint, 9 + k);
    EXPECT_EQ(limb.side, sides[k]);
    EXPECT_EQ(limb.girdle, girdles[k]);
    EXPECT_EQ(limb.trunk_joint, k < 2 ? 0 : 3);  // paper §4.1: 1st and 4th joints (1-based)
    EXPECT_EQ(l.kind, LinkKind::Limb);
    EXPECT_NEAR(l.mass_kg * 1e3, 3.1, 0.05);       // 3.1 g
    EXPECT_NEAR(l.inertia_kg_m2 * 1e9, 439, 0.5);  // 439 g·mm²
    EXPECT_NEAR(l.lambda_perp, 0.20, 1e-12);       // 0.20 N s²/m²
    const Joint& j = b.joints[limb.joint];
    EXPECT_TRUE(j.is_limb);
    EXPECT_EQ(j.link_a, limb.link);
    EXPECT_EQ(j.link_b, limb.trunk_link);
    EXPECT_DOUBLE_EQ(j.sign, sides[k] == Side::Left ? 1.0 : -1.0);
    EXPECT_DOUBLE_EQ(j.rest_angle_rad, std::numbers::pi / 2.0);
    EXPECT_EQ(&b.muscle(limb.joint), &b.limb_muscle);
  }
  EXPECT_EQ(&b.muscle(0), &b.trunk_muscle);
  EXPECT_DOUBLE_EQ(b.trunk_muscle.alpha_nm, 3.0e-3);
  EXPECT_DOUBLE_EQ(b.limb_muscle.delta_nms_per_rad, 300.0e-6);
}

TEST(EngineBody, TrunkJointsJoinTailOfOneLinkToHeadOfTheNext) {
  const Body b = build_body(lamprey_body_params());
  for (int j = 0; j < 9; ++j) {
    EXPECT_EQ(b.joints[j].link_a, j);
    EXPECT_EQ(b.joints[j].link_b, j + 1);
    EXPECT_DOUBLE_EQ(b.joints[j].anchor_a_m.x, -0.015);
    EXPECT_DOUBLE_EQ(b.joints[j].anchor_b_m.x, 0.015);
  }
}

TEST(EngineBody, BadValuesNameTheirField) {
  BodyParams p = lamprey_body_params();
  p.trunk.widths_m[3] = -0.01;
  EXPECT_NE(message_of(p).find("trunk.widths_m[3]"), std::string::npos) << message_of(p);
  p = lamprey_body_params();
  p.trunk.c_perp.pop_back();
  EXPECT_NE(message_of(p).find("trunk.c_perp"), std::string::npos) << message_of(p);
  p = lamprey_body_params();
  p.trunk.link_length_m = std::nan("");
  EXPECT_NE(message_of(p).find("trunk.link_length_m"), std::string::npos);
  p = salamander_body_params();
  p.limbs.hind_joint = 9;
  EXPECT_NE(message_of(p).find("limbs.hind_joint"), std::string::npos);
  EXPECT_NE(message_of(p).find("0..8"), std::string::npos) << message_of(p);
  p = salamander_body_params();
  p.limb_muscle.delta_nms_per_rad = -1.0;
  EXPECT_NE(message_of(p).find("limb_muscle.delta_nms_per_rad"), std::string::npos);
  p = lamprey_body_params();
  p.trunk_muscle.alpha_nm = -1.0;
  EXPECT_NE(message_of(p).find("trunk_muscle.alpha_nm"), std::string::npos);
  p = lamprey_body_params();
  p.trunk.link_count = 0;
  EXPECT_NE(message_of(p).find("trunk.link_count"), std::string::npos);
}
