#pragma once
// The paper's Table 1 experiment (section 4.2, "Results"): ten runs of the walking stage, runs
// 1-5 on Ekeberg's swimming controller and 6-10 on an evolved one, then one row per run of
// fitness, maximum speed and the gait analysis of the run's best controller. The runs are a job
// of the batch runner (jobs.hpp): DIR/run_<seed>/ with log.jsonl, best.json and the checkpoint,
// which `animat evolve --resume --out DIR` continues as well. docs/evolution.md, section 4.3,
// gives the command and the choices.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "animat/ga/algorithm.hpp"
#include "animat/scenes/jobs.hpp"
#include "animat/scenes/walking_problem.hpp"

namespace animat::scenes {

struct Table1Batch {
  std::filesystem::path dir;
  StageSpec spec;        // shared by every run (overrides, levels); stage and swimmer set per run
  ga::GaParameters ga;   // per run: seed = ga.seed + run − 1
  int ekeberg_runs = 5;  // runs 1 .. ekeberg_runs: Ekeberg's controller
  int evolved_runs = 5;  // the next ones: the evolved swimming controller
  // A scene whose neural.connections are the evolved swimming controller (its segment is what the
  // walking CPG copies). Empty: the evolved runs are not made.
  std::filesystem::path evolved_swimming_scene;
  // The same held in memory (what `animat reproduce` gives: the scene of an evolved swimmer's
  // best.json, scene_for_genome), named by `evolved_swimmer_name` in the walking scene's comment.
  // Used when evolved_swimming_scene is empty.
  std::optional<Scene> evolved_swimmer;
  std::string evolved_swimmer_name;
  double max_steps = kDefaultMaxSteps;  // bound on one evaluation run's steps
};

// The batch as a job of the runner. Its runs resume from their checkpoints (the same command
// continues an interrupted batch), a finished run asked for more generations goes on as if made
// with them from the start (never fewer), and a run made with another spec or population is
// refused (JobError naming its checkpoint). Throws SceneError for a bad swimming scene.
jobs::Job table1_job(const Table1Batch& batch);

struct Table1Row {
  int run = 0;
  std::string origin;  // "Ekeberg" or "evolved"
  std::uint64_t seed = 0;
  std::size_t generation = 0;
  double fitness = 0.0;
  WalkingEvaluation evaluation;                        // of the best genome, re-measured
  std::vector<neural::WalkingConnection> connections;  // the best genome decoded
  double fastest_drive = 0.0;                          // drive.walking of the fastest level
  // network_toml of the swimming segment the run rests on; "" for Ekeberg's (the built-in one).
  std::string swimming_network;
  WalkingStageSpec spec;                                // the run's, from its best.json
  std::vector<double> genome;                           // the best genome
  std::vector<std::pair<std::string, double>> metrics;  // best.json's
};

// The rows of every run directory under `dir` (run_<seed>/, by seed: run 1 has the lowest) with a
// best.json of the walking stage. Re-measures each best genome (deterministic: the same numbers
// as during the run). Throws SceneError.
std::vector<Table1Row> read_table1_runs(const std::filesystem::path& dir);

std::string table1_markdown(const std::vector<Table1Row>& rows);
std::string table1_csv(const std::vector<Table1Row>& rows);

// A scene file of the run's best controller: base salamander_walk.toml, drive.walking at the
// fastest level, the decoded walking.connections and, for a run on an evolved swimming
// controller, that controller's network.
std::string walking_scene_toml(const Table1Row& row);

}  // namespace animat::scenes
