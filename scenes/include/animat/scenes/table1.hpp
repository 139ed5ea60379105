#pragma once
// The paper's Table 1 experiment (section 4.2, "Results"): ten runs of the walking stage, runs
// 1-5 on Ekeberg's swimming controller and 6-10 on an evolved one, then one row per run of
// fitness, maximum speed and the gait analysis of the run's best controller. The batch writes one
// directory per run (run01 .. run10: spec.json, log.csv, best.json, checkpoint, all committed
// together after every generation) and resumes each run from its checkpoint. docs/evolution.md,
// section 3, gives the command and the choices.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "animat/ga/algorithm.hpp"
#include "animat/scenes/walking_problem.hpp"

namespace animat::scenes {

struct Table1Batch {
  std::filesystem::path dir;
  WalkingStageSpec spec;               // shared by every run; the swimming controller differs
  ga::GaParameters ga;                 // per run: seed = ga.seed + run − 1
  int ekeberg_runs = 5;                // runs 1 .. ekeberg_runs: Ekeberg's controller
  int evolved_runs = 5;                // the next ones: the evolved swimming controller
  // A scene whose neural.connections are the evolved swimming controller (its segment is what the
  // walking CPG copies). Empty: the evolved runs are not made.
  std::filesystem::path evolved_swimming_scene;
  std::size_t threads = 1;             // runs evaluated at once (one thread each)
};

// Runs (or resumes) every run to ga.generations; a finished run asked for more generations goes on
// from its checkpoint, as if made with them from the start. A run directory whose spec.json (all
// but the generation count) differs from the batch's is refused (SceneError naming it). `log` gets one line per finished generation.
void run_table1_batch(const Table1Batch& batch, const std::function<void(const std::string&)>& log = {});

struct Table1Row {
  int run = 0;
  std::string origin;  // "Ekeberg" or "evolved"
  std::uint64_t seed = 0;
  std::size_t generation = 0;
  double fitness = 0.0;
  WalkingEvaluation evaluation;  // of the best genome, re-measured
  std::vector<neural::WalkingConnection> connections;  // the best genome decoded
  double fastest_drive = 0.0;    // drive.walking of the fastest level
  // network_toml of the swimming segment the run rests on; "" for Ekeberg's (the built-in one).
  std::string swimming_network;
  WalkingStageSpec spec;         // the run's (spec.json)
  std::vector<double> genome;    // the best genome
  std::vector<std::pair<std::string, double>> metrics;  // best.json's
};

// The rows of every run directory under `dir` that has a best.json, in run order. Re-measures
// each best genome (deterministic: the same numbers as during the run). Throws SceneError.
std::vector<Table1Row> read_table1_runs(const std::filesystem::path& dir);

std::string table1_markdown(const std::vector<Table1Row>& rows);
std::string table1_csv(const std::vector<Table1Row>& rows);

// A scene file of the run's best controller: base salamander_walk.toml, drive.walking at the
// fastest level, the decoded walking.connections and, for a run on an evolved swimming
// controller, that controller's network.
std::string walking_scene_toml(const Table1Row& row);

// The run's best genome as a best.json of the stage interface (GenomeFile, stage walking), so
// `animat simulate --genome` runs it and `--scene scenes/salamander_walk.toml --genome` puts it on
// a scene: its spec is the run's (scene, overrides, drive levels, gene ranges, fitness settings).
GenomeFile walking_genome_file(const Table1Row& row);

}  // namespace animat::scenes
