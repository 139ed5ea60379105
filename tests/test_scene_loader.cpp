// The scene loader in process: shipped scenes, defaults, partial overrides, base inheritance,
// --set typing, and one clear message per kind of bad input.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "animat/engine/parameter_error.hpp"
#include "animat/neural/parameter_error.hpp"
#include "animat/neural/walking.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/schema.hpp"
#include "paths.hpp"

using namespace animat;
using animat::scenes::SceneError;

namespace {

std::string error_of(std::string_view text, const std::vector<std::string>& sets = {}) {
  try {
    scenes::parse_scene(text, "x.toml", sets);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

void write(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace

TEST(SceneLoader, ShippedSegmentScene) {
  auto s = scenes::load_scene(test::source_dir() / "scenes/ekeberg_segment.toml");
  EXPECT_EQ(s.cpg.segments, 1);
  ASSERT_EQ(s.cpg.connections.size(), 9u);
  for (const auto& c : s.cpg.connections) {
    EXPECT_EQ(c.rostral_extent, 0);
    EXPECT_EQ(c.caudal_extent, 0);
  }
  // The listed weights are paper §2's, the same as the built-in chain's.
  auto builtin = neural::CpgParams::ekeberg_connections();
  ASSERT_EQ(builtin.size(), s.cpg.connections.size());
  for (size_t i = 0; i < builtin.size(); ++i) {
    bool found = false;
    for (const auto& c : s.cpg.connections)
      found = found || (c.from == builtin[i].from && c.to == builtin[i].to &&
                        c.contralateral == builtin[i].contralateral && c.weight == builtin[i].weight);
    EXPECT_TRUE(found) << "built-in connection " << i << " missing from ekeberg_segment.toml";
  }
  EXPECT_DOUBLE_EQ(s.drive.global, 0.4);
  EXPECT_DOUBLE_EQ(s.simulation.duration_s, 6.0);
}

TEST(SceneLoader, ShippedChainScene) {
  auto s = scenes::load_scene(test::source_dir() / "scenes/ekeberg_chain.toml");
  EXPECT_EQ(s.cpg.segments, 100);
  EXPECT_DOUBLE_EQ(s.drive.global, 0.4);
  EXPECT_DOUBLE_EQ(s.drive.extra, 0.3);
  EXPECT_EQ(s.drive.extra_segments, 5);
  EXPECT_DOUBLE_EQ(s.analysis.settle_s, 3.0);
  EXPECT_EQ(s.origin.at("drive.extra"), (test::source_dir() / "scenes/ekeberg_chain.toml").string());
}

TEST(SceneLoader, EmptySceneIsTheBuiltInDefaults) {
  auto s = scenes::parse_scene("", "empty.toml");
  neural::CpgParams p;
  EXPECT_EQ(s.cpg.segments, p.segments);
  EXPECT_EQ(s.cpg.connections.size(), p.connections.size());
  EXPECT_EQ(s.cpg.drive_weight, p.drive_weight);
  for (auto t : neural::kAllUnitTypes) {
    EXPECT_EQ(s.cpg.units[t].threshold, p.units[t].threshold);
    EXPECT_EQ(s.cpg.units[t].tau_a_s, p.units[t].tau_a_s);
  }
  // Ekeberg 1993 [R+S], in SI (τ in s)
  EXPECT_DOUBLE_EQ(s.cpg.units[neural::UnitType::EIN].threshold, -0.2);
  EXPECT_DOUBLE_EQ(s.cpg.units[neural::UnitType::EIN].tau_d_s, 0.030);
  EXPECT_DOUBLE_EQ(s.cpg.units[neural::UnitType::EIN].tau_a_s, 0.400);
  EXPECT_DOUBLE_EQ(s.simulation.dt_s, 0.0005);
  EXPECT_TRUE(s.origin.empty());
}

TEST(SceneLoader, PartialUnitTableKeepsTheOtherFields) {
  auto s = scenes::parse_scene("[neural.units.EIN]\ngain = 2.5\n", "x.toml");
  EXPECT_DOUBLE_EQ(s.cpg.units[neural::UnitType::EIN].gain, 2.5);
  EXPECT_DOUBLE_EQ(s.cpg.units[neural::UnitType::EIN].threshold, -0.2);
  EXPECT_DOUBLE_EQ(s.cpg.units[neural::UnitType::CIN].gain, 1.0);
}

TEST(SceneLoader, DottedKeysAndIntegersForNumbers) {
  auto s = scenes::parse_scene("drive.global = 1\nneural.drive_weight.MN = 4\n", "x.toml");
  EXPECT_DOUBLE_EQ(s.drive.global, 1.0);
  EXPECT_DOUBLE_EQ(s.cpg.drive_weight[3], 4.0);
}

TEST(SceneLoader, ConnectionsListReplacesTheBuiltInList) {
  auto s = scenes::parse_scene(
      "[[neural.connections]]\nfrom = \"EIN\"\nto = \"MN\"\nweight = 1.5\ncaudal_extent = 3\n"
      "[[neural.connections]]\nfrom = \"CIN\"\nto = \"EIN\"\ncontralateral = true\nweight = -2\n",
      "x.toml");
  ASSERT_EQ(s.cpg.connections.size(), 2u);
  EXPECT_EQ(s.cpg.connections[0].to, neural::UnitType::MN);
  EXPECT_EQ(s.cpg.connections[0].caudal_extent, 3);
  EXPECT_EQ(s.cpg.connections[0].rostral_extent, 0);
  EXPECT_TRUE(s.cpg.connections[1].contralateral);
  EXPECT_DOUBLE_EQ(s.cpg.connections[1].weight, -2.0);
}

TEST(SceneLoader, SetOverridesUseTheKeysType) {
  auto s =
      scenes::parse_scene("", "x.toml",
                          {"drive.global=0.7", "drive.extra_segments=8", "neural.connections[2].contralateral=true",
                           "neural.connections[2].to=MN", "description=a test", "neural.edge_cells.segments=[10, 20]",
                           "neural.units.CIN.tau_d_s=.025"});
  EXPECT_DOUBLE_EQ(s.drive.global, 0.7);
  EXPECT_EQ(s.drive.extra_segments, 8);
  EXPECT_TRUE(s.cpg.connections[2].contralateral);
  EXPECT_EQ(s.cpg.connections[2].to, neural::UnitType::MN);
  EXPECT_EQ(s.description, "a test");
  EXPECT_EQ(s.cpg.edge_cell_segments, (std::vector<int>{10, 20}));
  EXPECT_DOUBLE_EQ(s.cpg.units[neural::UnitType::CIN].tau_d_s, 0.025);
  EXPECT_EQ(s.origin.at("drive.global"), "--set");
}

TEST(SceneLoader, BaseInheritance) {
  auto dir = test::scratch_dir("scene-base");
  write(dir / "parent.toml",
        "[drive]\nglobal = 0.6\nextra = 0.2\n[neural]\nsegments = 50\n"
        "[analysis]\nlast_lag_segment = 40\n");
  write(dir / "child.toml", "base = \"parent.toml\"\n[drive]\nextra = 0.5\n");
  auto s = scenes::load_scene(dir / "child.toml");
  EXPECT_DOUBLE_EQ(s.drive.global, 0.6);
  EXPECT_DOUBLE_EQ(s.drive.extra, 0.5);
  EXPECT_EQ(s.cpg.segments, 50);
  EXPECT_EQ(s.origin.at("drive.global"), (dir / "parent.toml").string());
  EXPECT_EQ(s.origin.at("drive.extra"), (dir / "child.toml").string());

  // An error inside the base names the base file.
  write(dir / "badparent.toml", "[drive]\nglobal = 20\n");
  write(dir / "child2.toml", "base = \"badparent.toml\"\n");
  try {
    scenes::load_scene(dir / "child2.toml");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "badparent.toml").string() + ": drive.global = 20: must be a number in [0, 10]");
  }
  // A shipped scene as base, found in the scenes folder.
  write(dir / "child3.toml", "base = \"ekeberg_chain.toml\"\ndrive.extra = 0.1\n");
  auto c = scenes::load_scene(dir / "child3.toml");
  EXPECT_EQ(c.cpg.segments, 100);
  EXPECT_DOUBLE_EQ(c.analysis.settle_s, 3.0);
  EXPECT_DOUBLE_EQ(c.drive.extra, 0.1);

  write(dir / "loop.toml", "base = \"loop.toml\"\n");
  EXPECT_NE(
      std::string(error_of("base = \"nothing-here.toml\"\n")).find("base = \"nothing-here.toml\": no such scene file"),
      std::string::npos);
  try {
    scenes::load_scene(dir / "loop.toml");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("a cycle?"), std::string::npos) << e.what();
  }
}

// One row per kind of bad input: the exact message, so a vague one fails.
struct BadCase {
  const char* name;
  const char* toml;
  std::vector<std::string> sets;
  const char* message;
};

class SceneLoaderErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(SceneLoaderErrors, OneClearMessage) {
  const auto& c = GetParam();
  EXPECT_EQ(error_of(c.toml, c.sets), c.message);
}

INSTANTIATE_TEST_SUITE_P(
    Table, SceneLoaderErrors,
    ::testing::Values(
        BadCase{"unknown_key",
                "[drive]\nglobl = 0.4\n",
                {},
                "x.toml: drive.globl: unknown key ([drive] has: global, extra, extra_segments, asymmetry, walking, "
                "walking_asymmetry, limb_flexor, walking_silent, switch_time_s, after_switch)"},
        BadCase{"unknown_section",
                "[bodies]\nlength_m = 0.3\n",
                {},
                "x.toml: bodies: unknown key (the top level has: description, simulation, initial, drive, neural, "
                "analysis, body, muscle, feet, medium, mechanics, wiring, controller, walking, base)"},
        BadCase{"unknown_unit_type",
                "[neural.units.XIN]\ngain = 1\n",
                {},
                "x.toml: neural.units.XIN: unknown key ([neural.units] has: EIN, CIN, LIN, MN, EC)"},
        BadCase{"wrong_type_string",
                "drive.global = \"high\"\n",
                {},
                "x.toml: drive.global = \"high\": must be a number in [0, 10]"},
        BadCase{"wrong_type_float_for_int",
                "neural.segments = 1.5\n",
                {},
                "x.toml: neural.segments = 1.5: must be an integer in [1, 1000]"},
        BadCase{"wrong_type_table", "drive = 3\n", {}, "x.toml: drive = 3: must be a table ([drive])"},
        BadCase{"out_of_range", "[drive]\nglobal = -1\n", {}, "x.toml: drive.global = -1: must be a number in [0, 10]"},
        BadCase{"nan", "drive.global = nan\n", {}, "x.toml: drive.global = nan: must be a number in [0, 10]"},
        BadCase{
            "infinity", "drive.asymmetry = inf\n", {}, "x.toml: drive.asymmetry = inf: must be a number in [-10, 10]"},
        BadCase{"negative_dt",
                "[simulation]\ndt_s = -0.001\n",
                {},
                "x.toml: simulation.dt_s = -0.001: must be a number in (0, 0.01]"},
        BadCase{"zero_dt", "simulation.dt_s = 0\n", {}, "x.toml: simulation.dt_s = 0: must be a number in (0, 0.01]"},
        BadCase{"negative_duration",
                "simulation.duration_s = -5\n",
                {},
                "x.toml: simulation.duration_s = -5: must be a number in (0, 100000]"},
        BadCase{"segments_below_1",
                "neural.segments = 0\n",
                {},
                "x.toml: neural.segments = 0: must be an integer in [1, 1000]"},
        BadCase{"negative_extent",
                "[[neural.connections]]\nfrom = \"EIN\"\nto = \"MN\"\nweight = 1\nrostral_extent = -1\n",
                {},
                "x.toml: neural.connections[0].rostral_extent = -1: must be an integer in [0, 999]"},
        BadCase{"extent_beyond_chain",
                "neural.segments = 10\nanalysis.last_lag_segment = 8\n"
                "[[neural.connections]]\nfrom = \"EIN\"\nto = \"MN\"\nweight = 1\ncaudal_extent = 12\n",
                {},
                "x.toml: neural.connections[0].caudal_extent = 12: must be in [0, 9] (neural.segments − 1: beyond the "
                "chain)"},
        BadCase{"default_extent_beyond_chain",
                "neural.segments = 1\ndrive.extra_segments = 0\n",
                {},
                "x.toml: neural.connections[0].rostral_extent = 5 (built-in default): must be in [0, 0] "
                "(neural.segments − 1: beyond the chain)"},
        BadCase{"unknown_type_name",
                "[[neural.connections]]\nfrom = \"XIN\"\nto = \"MN\"\nweight = 1\n",
                {},
                "x.toml: neural.connections[0].from = \"XIN\": must be one of EIN|CIN|LIN|MN"},
        BadCase{"connection_missing_field",
                "[[neural.connections]]\nfrom = \"EIN\"\nweight = 1\n",
                {},
                "x.toml: neural.connections[0].to: missing (every neural.connections entry needs to)"},
        BadCase{
            "connection_unknown_field",
            "[[neural.connections]]\nfrom = \"EIN\"\nto = \"MN\"\nweight = 1\nwieght = 2\n",
            {},
            "x.toml: neural.connections[0].wieght: unknown key ([neural.connections[0]] has: from, to, contralateral, "
            "weight, rostral_extent, caudal_extent)"},
        BadCase{"connections_not_array",
                "neural.connections = 3\n",
                {},
                "x.toml: neural.connections = 3: must be an array of tables ([[neural.connections]] entries)"},
        BadCase{"sample_interval_below_dt",
                "[simulation]\ndt_s = 0.001\nsample_interval_s = 0.0005\n",
                {},
                "x.toml: simulation.sample_interval_s = 0.0005: must be at least simulation.dt_s = 0.001"},
        BadCase{"sample_interval_not_multiple",
                "simulation.sample_interval_s = 0.0012\n",
                {},
                "x.toml: simulation.sample_interval_s = 0.0012: must be a whole multiple of simulation.dt_s = 0.0005"},
        BadCase{"dt_above_time_constant",
                "neural.units.MN.tau_d_s = 0.0004\n",
                {},
                "x.toml: simulation.dt_s = 0.0005 (built-in default): must be less than every unit time constant "
                "(neural.units.MN.tau_d_s = 0.0004)"},
        BadCase{"nothing_to_measure",
                "simulation.duration_s = 0.006\n",
                {},
                "x.toml: simulation.duration_s = 0.006: must be at least two samples long (2 × "
                "simulation.sample_interval_s = 0.01): nothing could be measured"},
        BadCase{"extra_segments_beyond_chain",
                "drive.extra_segments = 101\n",
                {},
                "x.toml: drive.extra_segments = 101: must be in [0, 100] (neural.segments)"},
        BadCase{"edge_cell_site_beyond_chain",
                "neural.edge_cells.segments = [10, 100]\n",
                {},
                "x.toml: neural.edge_cells.segments = [.., 100, ..]: each must be in [0, 99] (neural.segments − 1)"},
        BadCase{"set_unknown_key",
                "",
                {"drive.globl=1"},
                "--set: drive.globl: unknown key ([drive] has: global, extra, extra_segments, asymmetry, walking, "
                "walking_asymmetry, limb_flexor, walking_silent, switch_time_s, after_switch)"},
        BadCase{"set_bad_number", "", {"drive.global=abc"}, "--set: drive.global = abc: must be a number in [0, 10]"},
        BadCase{"set_out_of_range", "", {"drive.global=11"}, "--set: drive.global = 11: must be a number in [0, 10]"},
        BadCase{"set_nan", "", {"drive.global=nan"}, "--set: drive.global = nan: must be a number in [0, 10]"},
        BadCase{"set_bad_int",
                "",
                {"neural.segments=2.5"},
                "--set: neural.segments = 2.5: must be an integer in [1, 1000]"},
        BadCase{"set_bad_bool",
                "",
                {"neural.connections[0].contralateral=yes"},
                "--set: neural.connections[0].contralateral = yes: must be a bool (true|false)"},
        BadCase{
            "set_no_equals", "", {"drive.global"}, "--set drive.global: expected KEY=VALUE (e.g. drive.global=0.5)"},
        BadCase{"set_missing_connection",
                "",
                {"neural.connections[40].weight=1"},
                "--set: neural.connections[40].weight: unknown key (neural.connections has 9 entries, indices 0-8; "
                "fields: from, to, contralateral, weight, rostral_extent, caudal_extent)"},
        BadCase{"set_section",
                "",
                {"drive=1"},
                "--set: drive: is a section, not a key (it has: global, extra, extra_segments, asymmetry, walking, "
                "walking_asymmetry, limb_flexor, walking_silent, switch_time_s, after_switch)"},
        BadCase{"set_cross_check",
                "",
                {"simulation.dt_s=0.001", "simulation.sample_interval_s=0.0015"},
                "--set: simulation.sample_interval_s = 0.0015: must be a whole multiple of simulation.dt_s = 0.001"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(SceneLoader, SyntaxErrorNamesFileAndLine) {
  std::string e = error_of("[drive\nglobal = 1\n");
  EXPECT_EQ(e.rfind("x.toml:1:", 0), 0u) << e;
  EXPECT_NE(e.find("TOML syntax error"), std::string::npos) << e;
}

TEST(SceneLoader, MissingFile) {
  try {
    scenes::load_scene("/nonexistent/dir/scene.toml");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/scene.toml: no such scene file");
  }
}

TEST(SceneLoader, KeyListCoversEveryKeyWithItsDefault) {
  auto keys = scenes::scene_keys(scenes::default_scene());
  auto find = [&](const std::string& k) -> const scenes::KeyDoc* {
    for (const auto& d : keys)
      if (d.key == k) return &d;
    return nullptr;
  };
  for (const char* k :
       {"drive.global", "drive.extra", "drive.extra_segments", "drive.asymmetry", "simulation.duration_s",
        "simulation.dt_s", "simulation.sample_interval_s", "initial.kick_left", "analysis.settle_s",
        "neural.units.EIN.threshold", "neural.units.EC.tau_d_s", "neural.drive_weight.CIN",
        "neural.connections[8].caudal_extent", "neural.edge_cells.gain_per_m"}) {
    EXPECT_NE(find(k), nullptr) << k;
  }
  EXPECT_EQ(find("drive.global")->value, "0.4");
  EXPECT_EQ(find("drive.global")->range, "[0, 10]");
  EXPECT_EQ(find("simulation.dt_s")->unit, "s");
  EXPECT_EQ(find("neural.units.EIN.tau_a_s")->value, "0.4");
  EXPECT_EQ(find("neural.units.EIN.tau_a_s")->tag, "[R+S] Ekeberg 1993");
  // Every listed key is settable with its own default value.
  scenes::Scene s = scenes::default_scene();
  for (const auto& d : keys) {
    std::string v = d.value;
    EXPECT_NO_THROW(scenes::apply_override(s, d.key + "=" + v)) << d.key << "=" << v;
  }
}

TEST(SceneLoader, ManualKeyReferenceIsCurrent) {
  std::ifstream in(test::source_dir() / "docs/manual.md");
  std::ostringstream os;
  os << in.rdbuf();
  const std::string manual = os.str();
  const std::string generated = scenes::format_keys_markdown(scenes::scene_keys(scenes::default_scene()));
  EXPECT_NE(manual.find(generated), std::string::npos)
      << "docs/manual.md's key reference is stale: regenerate it with `animat simulate --list-keys-markdown`";
}

// The engine and neural layers name a bad field relative to their own struct; the one table in
// scenes maps it to a key. Every key it maps to exists, and a bad value of each kind of struct
// (body, muscle, medium, CPG, drive, analysis) is reported under an existing key.
TEST(SceneLoader, EveryParameterErrorMapsToASchemaKey) {
  scenes::Scene scene = scenes::default_scene();
  scene.cpg.edge_cell_connections.resize(1);
  auto docs = scenes::scene_keys(scene);
  auto exists = [&](const std::string& key) {
    return std::any_of(docs.begin(), docs.end(), [&](const auto& d) { return d.key == key; });
  };
  for (const auto& key : scenes::field_table_keys()) EXPECT_TRUE(exists(key)) << key;

  std::vector<std::pair<std::string, std::string>> reported;  // owner, field
  auto record = [&](auto&& f) {
    try {
      f();
      ADD_FAILURE() << "accepted a bad parameter";
    } catch (const engine::ParameterError& e) {
      reported.emplace_back(e.owner, e.field);
    } catch (const neural::ParameterError& e) {
      reported.emplace_back(e.owner, e.field);
    }
  };
  auto body = [&](auto&& change) {
    engine::BodyParams p = engine::salamander_body_params();
    change(p);
    record([&] { (void)engine::build_body(p); });
  };
  body([](auto& p) { p.density_kg_m3 = 0; });
  body([](auto& p) { p.trunk.link_count = 0; });
  body([](auto& p) { p.trunk.widths_m.pop_back(); });
  body([](auto& p) { p.trunk.c_perp[2] = -1; });
  body([](auto& p) { p.limbs.fore_joint = 50; });
  body([](auto& p) { p.trunk_muscle.beta_nm_per_rad = -1; });
  body([](auto& p) { p.limb_muscle.gamma = -1; });
  body([](auto& p) { p.feet.stance_margin = -1; });
  auto medium = [&](auto&& change) {
    engine::Medium m = engine::water_medium();
    change(m);
    record([&] { engine::validate(m); });
  };
  medium([](auto& m) { m.water.counter_flow.width_m = -1; });
  medium([](auto& m) { m.ground.smoothing_speed_m_s = 0; });
  auto cpg = [&](auto&& change) {
    neural::CpgParams p = scene.cpg;
    change(p);
    record([&] { neural::validate(p); });
  };
  cpg([](auto& p) { p.segments = 0; });
  cpg([](auto& p) { p.connections[3].weight = NAN; });
  cpg([](auto& p) { p.drive_weight[2] = NAN; });
  cpg([](auto& p) { p.edge_cell_segments = {500}; });
  cpg([](auto& p) { p.edge_cell_connections[0].caudal_extent = -1; });
  auto analysis = [&](auto&& change) {
    neural::AnalysisParams a = scene.analysis;
    change(a);
    record([&] { neural::validate(a); });
  };
  analysis([](auto& a) { a.settle_s = -1; });
  analysis([](auto& a) { a.min_bursts = 1; });
  record([&] {
    neural::Cpg c = neural::build_cpg(scene.cpg);
    auto state = c.network().initial_state();
    c.apply_drive({0.4, NAN, 5, 0.0}, state);
  });
  auto walking = [&](auto&& change) {
    std::vector<neural::WalkingConnection> w = scene.walking.connections;
    change(w);
    record([&] { neural::check_walking_connections(w, scene.cpg.connections); });
  };
  walking([](auto& w) { w[0].weight = -1; });                                     // from an EIN: must be >= 0
  walking([](auto& w) { w[2].contralateral = true; });                            // the brainstem reaches its own side
  walking([](auto& w) { w[0].to.segment = neural::WalkingSegment::Posterior; });  // not its region
  ASSERT_EQ(reported.size(), 21u);
  for (const auto& [owner, field] : reported) {
    auto key = scenes::key_for_field(owner, field);
    ASSERT_TRUE(key.has_value()) << owner << ": " << field;
    EXPECT_TRUE(exists(*key)) << owner << ": " << field << " -> " << *key;
  }
  EXPECT_EQ(scenes::key_for_field("medium", "water.counter_flow.width_m"), "medium.counter_flow.width_m");
  EXPECT_EQ(scenes::key_for_field("cpg", "connections[3].weight"), "neural.connections[3].weight");
  EXPECT_EQ(scenes::key_for_field("body", "trunk.c_perp[2]"), "body.trunk.c_perp");
  EXPECT_EQ(scenes::key_for_field("walking", "connections[4].weight"), "walking.connections[4].weight");
}

// A scene whose value passes its key's range but fails the engine's check is reported under the
// scene key, with the file that set it.
TEST(SceneLoader, EngineErrorsCarryTheSceneKey) {
  std::string e = error_of("[body]\nkind = \"lamprey\"\n[body.trunk]\nwidths_m = [0.02, 0.02]\n");
  EXPECT_NE(e.find("x.toml: body.trunk.widths_m has 2 entries"), std::string::npos) << e;
}

TEST(SceneLoader, ShortRunAnalysesTheSecondHalf) {
  auto s = scenes::parse_scene("simulation.duration_s = 1\n", "x.toml");
  auto warning = scenes::fit_analysis_window(s);
  ASSERT_TRUE(warning.has_value());
  EXPECT_NE(warning->find("analysis.settle_s = 2 is not less than simulation.duration_s = 1"), std::string::npos);
  EXPECT_DOUBLE_EQ(s.analysis.settle_s, 0.5);
  EXPECT_FALSE(scenes::fit_analysis_window(s).has_value());
}

// body.kind = salamander is the engine's salamander preset (the scene's body.* keys start from the
// lamprey preset, which differs from it only in having limbs).
TEST(SceneLoader, SalamanderIsTheEnginePreset) {
  auto s = scenes::parse_scene("[body]\nkind = \"salamander\"\n", "x.toml");
  const engine::Body mine = engine::build_body(s.body);
  const engine::Body preset = engine::build_body(engine::salamander_body_params());
  EXPECT_EQ(mine.links.size(), preset.links.size());
  EXPECT_EQ(mine.limbs.size(), preset.limbs.size());
  EXPECT_EQ(mine.joints.size(), preset.joints.size());
  EXPECT_DOUBLE_EQ(mine.total_mass_kg(), preset.total_mass_kg());
  auto l = scenes::parse_scene("[body]\nkind = \"lamprey\"\n", "x.toml");
  EXPECT_EQ(engine::build_body(l.body).links.size(), engine::build_body(engine::lamprey_body_params()).links.size());
}
