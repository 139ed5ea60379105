// `animat compare` end to end: the ODE and reference backends on one scene, compare.json.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli.hpp"

namespace animat {
namespace {

TEST(CliCompare, CompareCommandWritesTheFigures) {
  const auto dir = test::scratch_dir("compare");
  std::string out;
  const std::string cmd = test::animat_binary().string() + " compare --scene " +
                          (test::source_dir() / "scenes" / "lamprey_swim.toml").string() +
                          " --duration 3 --set analysis.settle_s=2 --out " + dir.string();
  ASSERT_EQ(test::run_command(cmd, &out), 0) << out;
  std::ifstream in(dir / "compare.json");
  ASSERT_TRUE(in);
  const auto j = nlohmann::json::parse(in);
  for (const char* key : {"speed_rel_diff", "head_path_max_dev_mm", "joint_angle_rms_diff_rad"})
    EXPECT_TRUE(j.at(key).is_number()) << key;
  EXPECT_TRUE(j.at("ode").at("speed_m_s").is_number());
  EXPECT_TRUE(j.at("reference").at("speed_m_s").is_number());
}

}  // namespace
}  // namespace animat
