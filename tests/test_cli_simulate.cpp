// `animat simulate` end to end: exit statuses, messages naming the key, trace.csv and
// metrics.json contents, outputs never clobbered by a failed run, determinism.
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "animat/scenes/trace.hpp"
#include "cli.hpp"
#include "paths.hpp"

using namespace animat;
namespace fs = std::filesystem;

namespace {

int simulate(const std::string& args, std::string* out = nullptr) { return test::run_animat("simulate " + args, out); }

nlohmann::json metrics(const fs::path& dir) { return nlohmann::json::parse(test::read_file(dir / "metrics.json")); }

}  // namespace

// Every kind of bad input: exit 1 and a message naming the file (or --set) and the key.
struct CliBad {
  const char* name;
  const char* scene_text;  // nullptr: use the shipped segment scene
  const char* args;
  std::vector<std::string> expected;  // substrings of the output; "@" stands for the scene path
};

class CliSimulateErrors : public ::testing::TestWithParam<CliBad> {};

TEST_P(CliSimulateErrors, ExitOneAndNameTheKey) {
  const auto& c = GetParam();
  auto dir = test::scratch_dir(std::string("cli-bad-") + c.name);
  fs::path scene = c.scene_text ? dir / "x.toml" : test::shipped_scene("ekeberg_segment.toml");
  if (c.scene_text) test::write_file(scene, c.scene_text);
  std::string out;
  int rc =
      simulate("--scene " + test::shell_quote(scene) + " " + c.args + " --out " + test::shell_quote(dir / "out"), &out);
  EXPECT_EQ(rc, 1) << out;
  for (std::string e : c.expected) {
    if (auto at = e.find('@'); at != std::string::npos) e.replace(at, 1, scene.string());
    EXPECT_NE(out.find(e), std::string::npos) << "expected \"" << e << "\" in: " << out;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "trace.csv"));
  EXPECT_FALSE(fs::exists(dir / "out" / "metrics.json"));
}

INSTANTIATE_TEST_SUITE_P(
    Table, CliSimulateErrors,
    ::testing::Values(
        CliBad{"unknown_key", "[drive]\nglobl = 0.4\n", "", {"@: drive.globl: unknown key"}},
        CliBad{"wrong_type", "[drive]\nglobal = true\n", "", {"@: drive.global = true: must be a number in [0, 10]"}},
        CliBad{"out_of_range", "[drive]\nglobal = 12\n", "", {"@: drive.global = 12: must be a number in [0, 10]"}},
        CliBad{"nan", "[drive]\nglobal = nan\n", "", {"@: drive.global = nan: must be a number in [0, 10]"}},
        CliBad{"negative_dt",
               "[simulation]\ndt_s = -0.0005\n",
               "",
               {"@: simulation.dt_s = -0.0005: must be a number in (0, 0.01]"}},
        CliBad{"syntax_error", "[simulation\ndt_s = 0.001\n", "", {"@:1:", "TOML syntax error"}},
        CliBad{"unknown_type", "[neural.units.FOO]\ngain = 1\n", "", {"@: neural.units.FOO: unknown key", "EIN, CIN"}},
        CliBad{
            "extent_beyond_chain",
            "neural.segments = 1\n[[neural.connections]]\nfrom = \"EIN\"\nto = \"MN\"\nweight = 1\nrostral_extent = 2\n"
            "[drive]\nextra_segments = 0\n",
            "",
            {"@: neural.connections[0].rostral_extent = 2: must be in [0, 0]"}},
        CliBad{"set_bad_key", nullptr, "--set drive.globl=0.5", {"--set: drive.globl: unknown key"}},
        CliBad{"set_bad_value",
               nullptr,
               "--set drive.global=lots",
               {"--set: drive.global = lots: must be a number in [0, 10]"}},
        CliBad{"set_negative",
               nullptr,
               "--set simulation.dt_s=-1",
               {"--set: simulation.dt_s = -1: must be a number in (0, 0.01]"}},
        CliBad{"negative_duration",
               nullptr,
               "--duration -2",
               {"--duration: simulation.duration_s = -2: must be a number in (0, 100000]"}},
        CliBad{"nothing_to_measure",
               nullptr,
               "--duration 0.005",
               {"--duration: simulation.duration_s = 0.005: must be at least two samples long"}}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(CliSimulate, MissingSceneFile) {
  auto dir = test::scratch_dir("cli-missing");
  std::string out;
  EXPECT_EQ(
      simulate("--scene " + test::shell_quote(dir / "nope.toml") + " --out " + test::shell_quote(dir / "out"), &out),
      1);
  EXPECT_NE(out.find((dir / "nope.toml").string() + ": no such scene file"), std::string::npos) << out;
}

TEST(CliSimulate, UsageErrorsExitTwo) {
  auto dir = test::scratch_dir("cli-usage");
  std::string out;
  EXPECT_EQ(simulate("--out " + test::shell_quote(dir), &out), 2) << out;
  EXPECT_NE(out.find("--scene"), std::string::npos) << out;
  EXPECT_EQ(simulate("--scene " + test::shell_quote(test::shipped_scene("ekeberg_segment.toml")) + " --bogus --out " +
                         test::shell_quote(dir),
                     &out),
            2)
      << out;
  EXPECT_EQ(simulate("--scene " + test::shell_quote(test::shipped_scene("ekeberg_segment.toml")) +
                         " --duration abc --out " + test::shell_quote(dir),
                     &out),
            2)
      << out;
}

TEST(CliSimulate, HelpListsOptionsAndDefaults) {
  std::string out;
  ASSERT_EQ(simulate("--help", &out), 0);
  for (const char* s : {"--scene", "--set", "--duration", "--out", "--list-keys", "drive.global = 0.4 ", "in [0, 10]",
                        "simulation.dt_s = 0.0005 s", "simulation.duration_s = 10 s", "Exit status"})
    EXPECT_NE(out.find(s), std::string::npos) << s << " missing from:\n" << out;
  ASSERT_EQ(simulate("--list-keys", &out), 0);
  EXPECT_NE(out.find("neural.units.EIN.tau_a_s"), std::string::npos);
  EXPECT_NE(out.find("[R+S] Ekeberg 1993"), std::string::npos);
}

TEST(CliSimulate, SegmentSceneWritesTraceAndMetrics) {
  auto dir = test::scratch_dir("cli-segment");
  std::string out;
  ASSERT_EQ(simulate("--scene " + test::shell_quote(test::shipped_scene("ekeberg_segment.toml")) + " --out " +
                         test::shell_quote(dir),
                     &out),
            0)
      << out;
  EXPECT_NE(out.find("frequency_hz"), std::string::npos) << out;

  std::ifstream in(dir / "trace.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, scenes::trace_columns::kMagic);
  std::getline(in, line);
  EXPECT_EQ(line, "# sample_interval_s=0.005");
  std::getline(in, line);
  EXPECT_EQ(line, "# scene=" + test::shipped_scene("ekeberg_segment.toml").string());
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,mn_left_000,mn_right_000");
  // 6 s every 5 ms, plus the row at t = 0.
  long rows = 0;
  double last_t = -1, max_left = 0;
  while (std::getline(in, line)) {
    double t = 0, l = 0, r = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &t, &l, &r), 3) << line;
    EXPECT_NEAR(t, 0.005 * static_cast<double>(rows), 1e-9);
    EXPECT_GE(l, 0.0);
    EXPECT_LE(l, 1.0);
    max_left = std::max(max_left, l);
    last_t = t;
    ++rows;
  }
  EXPECT_EQ(rows, 1201);
  EXPECT_NEAR(last_t, 6.0, 1e-9);
  EXPECT_GT(max_left, 0.1);

  auto m = metrics(dir);
  for (const char* k : {"frequency_hz", "lr_phase", "phase_lag_per_segment", "lag_by_segment", "oscillating", "units",
                        "duration_s", "dt_s", "drive"})
    EXPECT_TRUE(m.contains(k)) << k;
  EXPECT_EQ(m["units"], 8);
  EXPECT_EQ(m["segments"], 1);
  EXPECT_DOUBLE_EQ(m["duration_s"].get<double>(), 6.0);
  EXPECT_DOUBLE_EQ(m["dt_s"].get<double>(), 0.0005);
  EXPECT_DOUBLE_EQ(m["drive"]["global"].get<double>(), 0.4);
  EXPECT_TRUE(m["oscillating"].get<bool>()) << m.dump();
  EXPECT_FALSE(m.contains("reason"));
  // Ekeberg 1993's check: 3.2 Hz at drive 0.4, left and right in antiphase.
  EXPECT_GT(m["frequency_hz"].get<double>(), 2.5);
  EXPECT_LT(m["frequency_hz"].get<double>(), 4.0);
  EXPECT_NEAR(m["lr_phase"].get<double>(), 0.5, 0.05);
  EXPECT_TRUE(test::temporaries_in(dir).empty());
}

TEST(CliSimulate, SetReachesTheNetwork) {
  auto dir = test::scratch_dir("cli-set");
  auto run = [&](const std::string& set, const char* sub) {
    std::string out;
    EXPECT_EQ(simulate("--scene " + test::shell_quote(test::shipped_scene("ekeberg_segment.toml")) + " " + set +
                           " --out " + test::shell_quote(dir / sub),
                       &out),
              0)
        << out;
    return metrics(dir / sub);
  };
  auto low = run("--set drive.global=0.3", "low");
  auto high = run("--set drive.global=0.8", "high");
  auto off = run("--set drive.global=0.05", "off");
  EXPECT_DOUBLE_EQ(low["drive"]["global"].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(high["drive"]["global"].get<double>(), 0.8);
  ASSERT_TRUE(low["oscillating"].get<bool>());
  ASSERT_TRUE(high["oscillating"].get<bool>());
  EXPECT_GT(high["frequency_hz"].get<double>(), low["frequency_hz"].get<double>() + 0.5);
  // Below threshold drive there is no oscillation: a result (exit 0) with a reason.
  EXPECT_FALSE(off["oscillating"].get<bool>());
  EXPECT_FALSE(off["reason"].get<std::string>().empty());
  // --duration overrides the scene's duration and comes after --set.
  auto shorter = run("--set simulation.duration_s=9 --duration 3", "short");
  EXPECT_DOUBLE_EQ(shorter["duration_s"].get<double>(), 3.0);
}

TEST(CliSimulate, ChainSceneHasEveryMnColumnAndAHeadToTailWave) {
  auto dir = test::scratch_dir("cli-chain");
  std::string out;
  ASSERT_EQ(simulate("--scene " + test::shell_quote(test::shipped_scene("ekeberg_chain.toml")) +
                         " --duration 6 --out " + test::shell_quote(dir),
                     &out),
            0)
      << out;
  std::ifstream in(dir / "trace.csv");
  std::string line;
  do std::getline(in, line);
  while (line.rfind("#", 0) == 0);
  std::string expected = "t_s";
  for (int s = 0; s < 100; ++s) {
    (expected += ',') += scenes::trace_columns::mn_left(s);
    (expected += ',') += scenes::trace_columns::mn_right(s);
  }
  EXPECT_EQ(line, expected);
  auto m = metrics(dir);
  EXPECT_EQ(m["units"], 800);
  EXPECT_EQ(m["lag_by_segment"].size(), 99u);
  EXPECT_TRUE(m["oscillating"].get<bool>()) << m.dump();
  EXPECT_GT(m["phase_lag_per_segment"].get<double>(), 0.0);
}

TEST(CliSimulate, SetExtraDriveReachesTheChain) {
  auto dir = test::scratch_dir("cli-extra");
  auto run = [&](const char* extra, const char* sub) {
    std::string out;
    EXPECT_EQ(simulate("--scene " + test::shell_quote(test::shipped_scene("ekeberg_chain.toml")) +
                           " --set drive.extra=" + extra + " --duration 6 --out " + test::shell_quote(dir / sub),
                       &out),
              0)
        << out;
    return metrics(dir / sub);
  };
  auto small = run("0.1", "small"), large = run("0.6", "large");
  EXPECT_DOUBLE_EQ(small["drive"]["extra"].get<double>(), 0.1);
  ASSERT_TRUE(small["oscillating"].get<bool>()) << small.dump();
  ASSERT_TRUE(large["oscillating"].get<bool>()) << large.dump();
  // More extra rostral drive, a larger lag (paper §2).
  EXPECT_GT(large["phase_lag_per_segment"].get<double>(), small["phase_lag_per_segment"].get<double>() + 0.002);
}

TEST(CliSimulate, FailedRunLeavesEarlierOutputsIntact) {
  auto dir = test::scratch_dir("cli-keep");
  const std::string scene = "--scene " + test::shell_quote(test::shipped_scene("ekeberg_segment.toml"));
  ASSERT_EQ(simulate(scene + " --duration 3 --out " + test::shell_quote(dir)), 0);
  const std::string trace = test::read_file(dir / "trace.csv"), json = test::read_file(dir / "metrics.json");
  ASSERT_FALSE(trace.empty());

  // Bad input.
  EXPECT_EQ(simulate(scene + " --set drive.global=-1 --out " + test::shell_quote(dir)), 1);
  EXPECT_EQ(test::read_file(dir / "trace.csv"), trace);
  EXPECT_EQ(test::read_file(dir / "metrics.json"), json);
  // The trace cannot be written (its path is taken by a directory, found before the run):
  // metrics.json stays as it was.
  fs::rename(dir / "trace.csv", dir / "trace.saved");
  fs::create_directories(dir / "trace.csv" / "inside");
  std::string out;
  EXPECT_EQ(simulate(scene + " --duration 4 --out " + test::shell_quote(dir), &out), 1);
  EXPECT_NE(out.find("trace.csv': it is a directory"), std::string::npos) << out;
  EXPECT_EQ(test::read_file(dir / "metrics.json"), json);
  EXPECT_TRUE(test::temporaries_in(dir).empty());
  fs::remove_all(dir / "trace.csv");
  fs::rename(dir / "trace.saved", dir / "trace.csv");
  // metrics.json cannot be written (found before the run, and checked again before the first
  // rename): the new trace must not replace the old one either.
  fs::rename(dir / "metrics.json", dir / "metrics.saved");
  fs::create_directories(dir / "metrics.json" / "inside");
  EXPECT_EQ(simulate(scene + " --duration 4 --out " + test::shell_quote(dir), &out), 1);
  EXPECT_NE(out.find("metrics.json': it is a directory"), std::string::npos) << out;
  EXPECT_EQ(test::read_file(dir / "trace.csv"), trace);
  EXPECT_TRUE(test::temporaries_in(dir).empty());
  fs::remove_all(dir / "metrics.json");
  fs::rename(dir / "metrics.saved", dir / "metrics.json");
  EXPECT_EQ(test::read_file(dir / "metrics.json"), json);
  // --out names a file.
  test::write_file(dir / "plain", "x");
  EXPECT_EQ(simulate(scene + " --out " + test::shell_quote(dir / "plain"), &out), 1);
  EXPECT_NE(out.find("not a directory"), std::string::npos) << out;
}

TEST(CliSimulate, SameSceneTwiceGivesByteIdenticalTrace) {
  auto dir = test::scratch_dir("cli-determinism");
  const std::string args =
      "--scene " + test::shell_quote(test::shipped_scene("ekeberg_chain.toml")) + " --duration 4 --out ";
  ASSERT_EQ(simulate(args + test::shell_quote(dir / "a")), 0);
  ASSERT_EQ(simulate(args + test::shell_quote(dir / "b")), 0);
  std::string a = test::read_file(dir / "a" / "trace.csv"), b = test::read_file(dir / "b" / "trace.csv");
  EXPECT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b) << "trace.csv differs between two runs of the same scene";
  EXPECT_EQ(test::read_file(dir / "a" / "metrics.json"), test::read_file(dir / "b" / "metrics.json"));
}

TEST(CliSimulate, AbsurdMuscleGainDivergesWithAReasonAndANonZeroExit) {
  const auto dir = test::scratch_dir("diverge");
  std::string out;
  const std::string cmd = test::animat_binary().string() + " simulate --scene " +
                          (test::source_dir() / "scenes" / "lamprey_swim.toml").string() +
                          " --set muscle.trunk.alpha=1e6 --out " + dir.string();
  const int status = test::run_command(cmd, &out);
  EXPECT_EQ(status, 3) << out;
  EXPECT_NE(out.find("DIVERGED"), std::string::npos) << out;
  std::ifstream in(dir / "metrics.json");
  ASSERT_TRUE(in) << "metrics.json is written for a diverged run";
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j.at("diverged").get<bool>());
  EXPECT_FALSE(j.at("divergence_reason").get<std::string>().empty());
  EXPECT_TRUE(j.at("speed_m_s").is_null() || std::isfinite(j.at("speed_m_s").get<double>()));
  EXPECT_LT(j.at("steps").get<long long>(), 20000) << "the run stopped at the divergence";
}

// A run shorter than analysis.settle_s still writes its outputs and metrics, analysed over the
// second half of the run, with one warning naming analysis.settle_s.
TEST(CliSimulate, ShortRunGivesMetricsWithAWarning) {
  auto dir = test::scratch_dir("cli-short");
  std::string out;
  ASSERT_EQ(simulate("--scene " + test::shell_quote(test::shipped_scene("ekeberg_segment.toml")) +
                         " --duration 1.5 --out " + test::shell_quote(dir),
                     &out),
            0)
      << out;
  EXPECT_NE(out.find("warning: analysis.settle_s = 2 is not less than simulation.duration_s = 1.5"), std::string::npos)
      << out;
  const auto m = metrics(dir);
  EXPECT_DOUBLE_EQ(m["analysis"]["settle_s"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(m["duration_s"].get<double>(), 1.5);
  EXPECT_TRUE(m.contains("frequency_hz"));
}

// --save-scene writes a stage genome's controller as a scene file that simulate then runs: the
// shipped evolved swimmer's scene is what its best.json gives. Given with --out or --scene it is
// refused and writes nothing.
TEST(CliSimulate, SaveSceneWritesTheGenomesControllerAsAScene) {
  auto dir = test::scratch_dir("cli-save-scene");
  const auto genome = test::shell_quote(test::shipped_scene("genomes/swimming_coupling.best.json"));
  const fs::path scene = dir / "swimmer.toml";
  ASSERT_EQ(simulate("--genome " + genome + " --save-scene " + test::shell_quote(scene)), 0);
  // Only the comment names the file; the rest is the shipped scene.
  auto body = [](const std::string& t) { return t.substr(t.find("\nbase = ")); };
  EXPECT_EQ(body(test::read_file(scene)), body(test::read_file(test::shipped_scene("genomes/swimming_coupling.toml"))));
  std::string out;
  EXPECT_EQ(simulate("--genome " + genome + " --save-scene " + test::shell_quote(dir / "b.toml") + " --out " +
                         test::shell_quote(dir / "run"),
                     &out),
            1)
      << out;
  EXPECT_NE(out.find("--save-scene"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "b.toml"));
  EXPECT_FALSE(fs::exists(dir / "run"));
}

// A best.json copied elsewhere replays from another working directory, with every shipped scene
// replaced by text that is no scene, to the same trace and metrics: it holds its whole scene.
TEST(CliSimulate, AGenomeReplaysAnywhereWhateverTheSceneFilesHoldNow) {
  const fs::path dir = test::scratch_dir("simulate_genome_anywhere");
  const fs::path genome = test::source_dir() / "scenes" / "genomes" / "swimming_coupling.best.json";
  std::string out;
  ASSERT_EQ(simulate("--genome " + test::shell_quote(genome) + " --duration 2 --out " + test::shell_quote(dir / "here"),
                     &out),
            0)
      << out;
  fs::create_directories(dir / "elsewhere");
  fs::copy_file(genome, dir / "elsewhere" / "moved.best.json");
  fs::copy(test::source_dir() / "scenes", dir / "edited_scenes", fs::copy_options::recursive);
  for (const auto& e : fs::recursive_directory_iterator(dir / "edited_scenes"))
    if (e.path().extension() == ".toml") test::write_file(e.path(), "not = [a scene\n");
  const std::string replay = "cd " + test::shell_quote(dir / "elsewhere") +
                             " && ANIMAT_SCENES_DIR=" + test::shell_quote(dir / "edited_scenes") + " " +
                             test::shell_quote(test::animat_binary()) +
                             " simulate --genome moved.best.json --duration 2 --out ../there";
  ASSERT_EQ(test::run_command(replay, &out), 0) << out;
  EXPECT_EQ(test::read_file(dir / "there" / "metrics.json"), test::read_file(dir / "here" / "metrics.json"));
  EXPECT_EQ(test::read_file(dir / "there" / "trace.csv"), test::read_file(dir / "here" / "trace.csv"));
}
