// `animat table1`: a job of the batch runner. Its run directories take the runner's layout
// (run_<seed>/ with log.jsonl, best.json, checkpoint), `animat evolve --resume` continues them,
// `simulate --genome` replays their best.json, `table1 --runs DIR` alone rereads them; a second
// batch on a directory in use is refused, a batch of another spec changes nothing, a refused
// batch leaves no directory, stale temporaries of dead processes go at the next batch. Signals:
// test_cli_signals.cpp. Tiny batches (population 3, 1 s runs at one drive level) keep it short.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli.hpp"

using namespace animat;
namespace fs = std::filesystem;

namespace {

struct Batch {
  std::string population = "3", generations = "1", seed = "7", levels = "0.5";
};

std::string batch(const fs::path& dir, const Batch& b = {}) {
  return "table1 --runs " + test::shell_quote(dir) + " --evolve --population " + b.population + " --generations " +
         b.generations + " --seed " + b.seed + " --ekeberg-runs 2 --evolved-runs 0 --levels " + b.levels +
         " --set simulation.duration_s=1 --set analysis.settle_s=0.5";
}

std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = test::read_file(e.path());
  return files;
}

}  // namespace

TEST(CliTable1, RunDirectoriesAreTheRunnersAndEvolveResumesThem) {
  const fs::path dir = test::scratch_dir("table1_layout");
  std::string out;
  ASSERT_EQ(test::run_animat(batch(dir / "b"), &out), 0) << out;
  for (const char* run : {"run_7", "run_8"})
    for (const char* f : {"log.jsonl", "best.json", "checkpoint", "walking.toml"})
      EXPECT_TRUE(fs::exists(dir / "b" / run / f)) << run << '/' << f << '\n' << out;
  EXPECT_TRUE(fs::exists(dir / "b/table1.md"));
  EXPECT_NE(test::read_file(dir / "b/table1.csv").find("\n2,Ekeberg,1,"), std::string::npos);
  const auto best = nlohmann::json::parse(test::read_file(dir / "b/run_8/best.json"));
  EXPECT_EQ(best.at("stage"), "walking");
  EXPECT_EQ(best.at("spec").at("settings").at("levels"), nlohmann::json::array({0.5}))
      << "the run's levels travel with its genome";

  // `animat evolve --resume` continues the batch's runs (stage and spec from their checkpoints);
  // the result is the batch made with two generations from the start.
  ASSERT_EQ(test::run_animat("evolve --resume --generations 2 --no-render --out " + test::shell_quote(dir / "b"), &out),
            0)
      << out;
  EXPECT_NE(out.find("2 runs of stage walking"), std::string::npos) << out;
  ASSERT_EQ(test::run_animat(batch(dir / "whole", {.generations = "2"}), &out), 0) << out;
  for (const char* run : {"run_7", "run_8"}) {
    EXPECT_EQ(test::read_file(dir / "b" / run / "best.json"), test::read_file(dir / "whole" / run / "best.json"))
        << run;
    EXPECT_EQ(test::evolve_fitness_columns(dir / "b" / run / "log.jsonl"),
              test::evolve_fitness_columns(dir / "whole" / run / "log.jsonl"))
        << run;
  }
  // The table alone rereads the run directories, now at generation 2.
  ASSERT_EQ(test::run_animat("table1 --runs " + test::shell_quote(dir / "b"), &out), 0) << out;
  EXPECT_NE(test::read_file(dir / "b/table1.csv").find("\n2,Ekeberg,2,"), std::string::npos);
  // And a run's best.json is a genome file `simulate --genome` replays.
  ASSERT_EQ(test::run_animat("simulate --genome " + test::shell_quote(dir / "b/run_7/best.json") +
                                 " --duration 0.5 --out " + test::shell_quote(dir / "sim"),
                             &out),
            0)
      << out;
  EXPECT_TRUE(fs::exists(dir / "sim/metrics.json"));
}

TEST(CliTable1, ABatchOfAnotherSpecOrPopulationChangesNothing) {
  const fs::path dir = test::scratch_dir("table1_other");
  std::string out;
  ASSERT_EQ(test::run_animat(batch(dir), &out), 0) << out;
  const auto before = tree(dir);
  EXPECT_EQ(test::run_animat(batch(dir, {.levels = "0.6"}), &out), 1) << out;
  EXPECT_NE(out.find((dir / "run_7/checkpoint").string() + ": resumed with a stage spec (--swimming-scene, --set, "
                                                           "--setting, --levels"),
            std::string::npos)
      << out;
  // A stage setting is part of the spec: another one is another batch.
  EXPECT_EQ(test::run_animat(batch(dir) + " --setting range_over_every_level=0", &out), 1) << out;
  EXPECT_NE(out.find("resumed with a stage spec"), std::string::npos) << out;
  EXPECT_EQ(test::run_animat(batch(dir, {.population = "4"}), &out), 1) << out;
  EXPECT_NE(out.find("--population 4 but the run was made with 3"), std::string::npos) << out;
  EXPECT_EQ(test::run_animat(batch(dir, {.seed = "18446744073709551615"}), &out), 1) << out;
  EXPECT_NE(out.find("--seed 18446744073709551615"), std::string::npos) << out;
  EXPECT_EQ(tree(dir), before);
}

TEST(CliTable1, AStageSettingIsRecordedInEveryRunsSpecAndCheckedFirst) {
  const fs::path dir = test::scratch_dir("table1_setting");
  std::string out;
  ASSERT_EQ(test::run_animat(batch(dir / "b") + " --setting range_over_every_level=0", &out), 0) << out;
  for (const char* run : {"run_7", "run_8"}) {
    const auto best = nlohmann::json::parse(test::read_file(dir / "b" / run / "best.json"));
    EXPECT_EQ(best.at("spec").at("settings").at("stage").at("range_over_every_level"), 0.0) << run;
  }
  ASSERT_EQ(test::run_animat(batch(dir / "default"), &out), 0) << out;
  EXPECT_EQ(nlohmann::json::parse(test::read_file(dir / "default/run_7/best.json"))
                .at("spec")
                .at("settings")
                .at("stage")
                .at("range_over_every_level"),
            1.0)
      << "the default, recorded";
  for (const auto& [flag, says] : std::map<std::string, std::string>{
           {"range_over_every_level=0.5", "range_over_every_level = 0.5: allowed 0 or 1"},
           {"range_over_every_level=3", "range_over_every_level = 3: allowed 0 to 1"},
           {"range_full_hz=20", "setting range_full_hz: unknown; allowed: range_over_every_level"},
           {"range_over_every_level", "expected NAME=NUMBER"}}) {
    EXPECT_EQ(test::run_animat(batch(dir / "bad") + " --setting " + flag, &out), 1) << flag << '\n' << out;
    EXPECT_NE(out.find(says), std::string::npos) << flag << '\n' << out;
    EXPECT_FALSE(fs::exists(dir / "bad")) << flag;
  }
}

// A run's walking.toml is the scene it evolved on: its --set overrides are keys of the file, so
// simulating it at the fastest level gives the run's max speed to the bit.
TEST(CliTable1, ARunsWalkingSceneCarriesItsOverrides) {
  const fs::path dir = test::scratch_dir("table1_overrides");
  std::string out;
  ASSERT_EQ(test::run_animat(batch(dir) + " --set muscle.trunk.alpha=0.0099 --set walking.kick_left=0.5 --set "
                                          "drive.limb_flexor=0.1 --set mechanics.backend=reference",
                             &out),
            0)
      << out;
  const std::string scene = test::read_file(dir / "run_7/walking.toml");
  for (const char* key :
       {"muscle.trunk.alpha = 0.0099\n", "drive.limb_flexor = 0.1\n", "mechanics.backend = \"reference\"\n",
        "\n[walking]\nkick_left = 0.5\n", "simulation.duration_s = 1\n"})
    EXPECT_NE(scene.find(key), std::string::npos) << key << '\n' << scene;
  ASSERT_EQ(test::run_animat("simulate --scene " + test::shell_quote(dir / "run_7/walking.toml") + " --out " +
                                 test::shell_quote(dir / "sim"),
                             &out),
            0)
      << out << '\n'
      << scene;
  const auto best = nlohmann::json::parse(test::read_file(dir / "run_7/best.json"));
  const auto metrics = nlohmann::json::parse(test::read_file(dir / "sim/metrics.json"));
  double max_speed = std::nan("");
  for (const auto& m : best.at("metrics"))
    if (m.at("name") == "max_speed_m_s") max_speed = m.at("value").get<double>();
  EXPECT_EQ(metrics.at("speed_m_s").get<double>(), max_speed) << metrics.dump(1);
}

TEST(CliTable1, ASecondBatchOnTheSameDirectoryIsRefused) {
  const fs::path dir = test::scratch_dir("table1_lock");
  const pid_t pid = test::spawn_animat({"table1",
                                        "--runs",
                                        (dir / "b").string(),
                                        "--evolve",
                                        "--population",
                                        "3",
                                        "--generations",
                                        "400",
                                        "--seed",
                                        "7",
                                        "--ekeberg-runs",
                                        "1",
                                        "--evolved-runs",
                                        "0",
                                        "--levels",
                                        "0.5",
                                        "--set",
                                        "simulation.duration_s=1",
                                        "--set",
                                        "analysis.settle_s=0.5"},
                                       dir / "b.txt");
  ASSERT_TRUE(test::wait_until(pid, [&] { return test::line_count(dir / "b/run_7/log.jsonl") >= 1; }))
      << test::read_file(dir / "b.txt");
  std::string out;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(test::run_animat(batch(dir / "b"), &out), 1) << out;
  EXPECT_NE(out.find("output directory '" + (dir / "b").string() + "' is in use by another animat run (process " +
                     std::to_string(pid) + ","),
            std::string::npos)
      << out;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  EXPECT_EQ(test::wait_exit(pid), 143) << test::read_file(dir / "b.txt");
}

// A refused batch leaves no directory behind: neither --runs nor the parents it made; the
// message names the key or the option.
TEST(CliTable1, ARefusedBatchLeavesNoEmptyDirectory) {
  const fs::path dir = test::scratch_dir("table1_refused");
  std::string out;
  struct Case {
    std::string extra, says;
    int code;
  };
  for (const auto& [extra, says, code] : std::vector<Case>{
           {" --set nokey=1", "--set: nokey: unknown key", 1},
           {" --set simulation.duration_s=100000", "simulation.duration_s = 100000", 1},
           {" --swimming-scene " + test::shell_quote(dir), "--swimming-scene: File is actually a directory", 2}}) {
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(test::run_animat(batch(dir / "new/b") + extra, &out), code) << extra << out;
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
    EXPECT_NE(out.find(says), std::string::npos) << out;
    EXPECT_FALSE(fs::exists(dir / "new")) << extra;
  }
}

// Temporaries of a killed batch (a dead process's pid in their name) go at the next batch, and
// at the next table alone; those of live processes stay.
TEST(CliTable1, StaleTemporariesOfDeadProcessesAreRemoved) {
  const fs::path dir = test::scratch_dir("table1_stale");
  std::string out;
  ASSERT_EQ(test::run_animat(batch(dir), &out), 0) << out;
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ASSERT_EQ(test::wait_exit(dead), 0);
  const std::string d = std::to_string(dead), live = std::to_string(::getpid());
  const auto plant = [&] {
    for (const fs::path& p :
         {dir / ("table1.md.tmp." + d + ".0"), dir / "run_7" / ("checkpoint.tmp." + d + ".2"),
          dir / "run_8" / ("walking.toml.tmp." + d + ".1"), dir / ("table1.csv.tmp." + live + ".1")})
      test::write_file(p, "left by a killed batch");
  };
  plant();
  ASSERT_EQ(test::run_animat(batch(dir, {.generations = "2"}), &out), 0) << out;
  EXPECT_EQ(test::temporaries_in(dir), std::vector<std::string>{"table1.csv.tmp." + live + ".1"}) << out;
  EXPECT_EQ(test::temporaries_in(dir / "run_7"), std::vector<std::string>{});
  EXPECT_EQ(test::temporaries_in(dir / "run_8"), std::vector<std::string>{});
  plant();
  ASSERT_EQ(test::run_animat("table1 --runs " + test::shell_quote(dir), &out), 0) << out;
  EXPECT_EQ(test::temporaries_in(dir), std::vector<std::string>{"table1.csv.tmp." + live + ".1"}) << out;
}

// The table alone needs a batch: a missing directory or a file as --runs is named as such, and
// nothing is made.
TEST(CliTable1, TheTableAloneOfNoBatchNamesTheDirectory) {
  const fs::path dir = test::scratch_dir("table1_nobatch");
  std::string out;
  EXPECT_EQ(test::run_animat("table1 --runs " + test::shell_quote(dir / "none"), &out), 1) << out;
  EXPECT_NE(out.find("--runs " + (dir / "none").string() + ": no such directory"), std::string::npos) << out;
  EXPECT_NE(out.find("--evolve makes one"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "none"));
  test::write_file(dir / "file", "x\n");
  EXPECT_EQ(test::run_animat("table1 --runs " + test::shell_quote(dir / "file"), &out), 1) << out;
  EXPECT_NE(out.find("--runs " + (dir / "file").string() + ": not a directory"), std::string::npos) << out;
  EXPECT_EQ(test::read_file(dir / "file"), "x\n");
  fs::create_directories(dir / "empty");
  EXPECT_EQ(test::run_animat("table1 --runs " + test::shell_quote(dir / "empty"), &out), 1) << out;
  EXPECT_NE(out.find("no run directory (run_<seed>/) with a best.json"), std::string::npos) << out;
}
