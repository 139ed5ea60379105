// The campaign's presets and settings checks (scenes/reproduce.hpp): the paper preset is the
// paper's runs at docs/evolution.md's GA sizes (sections 2.5, 4.3, 5.1); bad settings are refused
// naming the flag. The campaign itself runs in tests/test_cli_reproduce.cpp.
#include <gtest/gtest.h>

#include "animat/scenes/evolution_stage.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/reproduce.hpp"

using namespace animat::scenes;
using reproduce::NodeSettings;

TEST(SceneReproduce, ThePaperPresetIsThePapersRunsAtTheDocumentedSizes) {
  const reproduce::Settings s = reproduce::preset("paper");
  EXPECT_EQ(s.seed, 1u);
  EXPECT_FALSE(s.custom);
  EXPECT_FALSE(s.backend.has_value());
  EXPECT_EQ(reproduce::node_names(), (std::vector<std::string>{"oscillator", "coupling", "coupling_bio", "feedback",
                                                               "walking", "oscillator_bio"}));
  const std::map<std::string, NodeSettings> expected{
      {"oscillator", {10, 100, 100, 100, {}, {}}},
      {"coupling", {10, 30, 30, 30, {}, {}}},
      {"coupling_bio", {5, 30, 30, 30, {}, {}}},
      {"feedback", {5, 20, 20, 20, {}, {}}},
      {"walking",
       {10,
        30,
        30,
        150,
        {"simulation.duration_s=4", "analysis.settle_s=1.5", "muscle.trunk.alpha=0.0099", "muscle.trunk.gamma=50",
         "medium.ground.mu=0.2"},
        {0.3, 0.6, 0.9}}},
      {"oscillator_bio", {10, 100, 100, 100, {}, {}}},
  };
  EXPECT_EQ(s.nodes, expected);
  for (const auto& [name, n] : s.nodes) {
    if (name == "walking") continue;
    const auto g = stage_ga_defaults(name);
    EXPECT_EQ(n.population, g.population) << name;
    EXPECT_EQ(n.generations, g.generations) << name;
  }
  EXPECT_NO_THROW(reproduce::check_settings(s));
  EXPECT_NO_THROW(reproduce::check_settings(reproduce::preset("quick")));
}

TEST(SceneReproduce, BadSettingsAreRefusedNamingTheFlag) {
  EXPECT_THROW(reproduce::preset("huge"), reproduce::CampaignError);
  reproduce::Settings s = reproduce::preset("quick");
  s.nodes["coupling"].runs = 3;  // coupling run 3 would need oscillator run 3
  try {
    reproduce::check_settings(s);
    FAIL() << "accepted";
  } catch (const reproduce::CampaignError& e) {
    EXPECT_NE(std::string(e.what()).find("--runs coupling=3"), std::string::npos) << e.what();
  }
  s = reproduce::preset("quick");
  s.nodes["feedback"].population = 1;
  try {
    reproduce::check_settings(s);
    FAIL() << "accepted";
  } catch (const reproduce::CampaignError& e) {
    EXPECT_NE(std::string(e.what()).find("node feedback"), std::string::npos) << e.what();
  }
}

TEST(SceneReproduce, ASceneOverrideGoesToTheNodesWithABodyOrToTheOneNamed) {
  reproduce::Settings s = reproduce::preset("paper");
  reproduce::add_scene_override(s, "muscle.trunk.gamma=50");
  for (const auto& [name, n] : s.nodes) {
    const bool body = stage_named(name).has_body();
    EXPECT_EQ(!n.overrides.empty() && n.overrides.back() == "muscle.trunk.gamma=50", body) << name;
  }
  // After the preset's own: walking keeps its run lengths and reconstruction, and the override follows them.
  EXPECT_EQ(s.nodes.at("walking").overrides,
            (std::vector<std::string>{"simulation.duration_s=4", "analysis.settle_s=1.5", "muscle.trunk.alpha=0.0099",
                                      "muscle.trunk.gamma=50", "medium.ground.mu=0.2", "muscle.trunk.gamma=50"}));
  reproduce::add_scene_override(s, "feedback:simulation.duration_s=5");
  EXPECT_EQ(s.nodes.at("feedback").overrides.back(), "simulation.duration_s=5");
  EXPECT_EQ(s.nodes.at("coupling").overrides.back(), "muscle.trunk.gamma=50");
  EXPECT_FALSE(s.custom) << "the GA sizes are still the preset's";
  EXPECT_NO_THROW(reproduce::check_settings(s));

  for (const char* bad :
       {"muscle.trunk.gamma", "=3", "fish:muscle.trunk.gamma=3", "coupling:", "muscle.trunk.gamma="}) {
    reproduce::Settings t = reproduce::preset("quick");
    EXPECT_THROW(reproduce::add_scene_override(t, bad), reproduce::CampaignError) << bad;
  }
  // Keys and values are checked against each node's scene before anything runs.
  for (const auto& [bad, named] : std::vector<std::pair<std::string, std::string>>{
           {"muscle.trunk.nosuch=1", "muscle.trunk.nosuch"}, {"muscle.trunk.gamma=-3", "[0, 1000000000]"}}) {
    reproduce::Settings t = reproduce::preset("quick");
    reproduce::add_scene_override(t, bad);
    try {
      reproduce::check_settings(t);
      FAIL() << bad << " accepted";
    } catch (const reproduce::CampaignError& e) {
      EXPECT_NE(std::string(e.what()).find("node coupling (its overrides, --set)"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    }
  }
}
