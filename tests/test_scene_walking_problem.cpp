// The walking stage as a GA problem and the Table 1 batch: the spec's exact round trip, the genome
// decoded into the scene's walking connections, the fitness equal to the product of the factors
// of its own measurements, determinism, bad specs refused, and a tiny batch that resumes from its
// checkpoints and gives the same table.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "animat/ga/evaluator.hpp"
#include "animat/neural/walking.hpp"
#include "animat/scenes/jobs.hpp"
#include "animat/scenes/table1.hpp"
#include "animat/scenes/walking_problem.hpp"
#include "paths.hpp"

using namespace animat;

namespace {

// Short runs: the problem's arithmetic, not the gait, is under test.
scenes::WalkingStageSpec short_spec() {
  scenes::WalkingStageSpec s;
  s.overrides = {"simulation.duration_s=1.0", "analysis.settle_s=0.5"};
  s.levels = {0.4, 0.8};
  return s;
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace

TEST(WalkingProblem, SpecRoundTripsExactly) {
  auto s = short_spec();
  s.ranges.excitatory_max = 7.25;
  s.fitness.floor = 0.1;
  s.scene_name.assign(1, 'x');  // assign: GCC 12 warns (-Wrestrict) on the literal here
  EXPECT_EQ(scenes::WalkingStageSpec::from_bytes(s.to_bytes()), s);
  EXPECT_THROW(scenes::WalkingStageSpec::from_bytes("{}"), scenes::SceneError);
}

TEST(WalkingProblem, GenomeBecomesTheSceneConnections) {
  const scenes::WalkingProblem p(short_spec());
  EXPECT_EQ(p.dimension(), neural::walking_gene_slots().size());
  // Every gene at its zero weight (0 from an excitatory source, 1 from an inhibitory one) but one.
  const auto slots = neural::walking_gene_slots();
  const auto segment = neural::WalkingParams::from_swimming(p.base_scene().cpg).segment;
  std::vector<double> g(p.dimension(), 0.0);
  for (std::size_t k = 0; k < g.size(); ++k) g[k] = neural::is_inhibitory_source(slots[k].from, segment) ? 1.0 : 0.0;
  g[0] = 0.5;  // first slot: anterior EIN onto the forelimb flexor, ipsilateral (excitatory)
  const auto scene = p.scene_for(g, 0.8);
  ASSERT_EQ(scene.walking.connections.size(), 1u);
  EXPECT_EQ(scene.walking.connections[0].from, neural::walking_gene_slots()[0].from);
  EXPECT_DOUBLE_EQ(scene.walking.connections[0].weight, 0.5 * neural::WalkingGeneRanges{}.excitatory_max);
  EXPECT_DOUBLE_EQ(scene.salamander_drive.walking, 0.8);
}

TEST(WalkingProblem, FitnessIsTheProductOfItsFactorsAndDeterministic) {
  const scenes::WalkingProblem p(short_spec());
  std::vector<double> g(p.dimension(), 0.3);
  const auto a = p.evaluate(g), b = p.evaluate(g);
  EXPECT_EQ(a, b);
  const auto m = p.measure(g);
  ASSERT_EQ(m.speeds_m_s.size(), 2u);
  EXPECT_DOUBLE_EQ(a.fitness, m.fitness.fit_max_speed * m.fitness.fit_speed_range * m.fitness.fit_limbs);
  EXPECT_GE(a.fitness, 0.0);
  EXPECT_LE(a.fitness, 1.0);
  EXPECT_DOUBLE_EQ(m.fitness.max_speed_m_s, std::max(m.speeds_m_s[0], m.speeds_m_s[1]));
}

TEST(WalkingProblem, BadSpecsAreRefused) {
  auto s = short_spec();
  s.levels = {0.8, 0.4};
  EXPECT_THROW(scenes::WalkingProblem{s}, scenes::SceneError);
  s = short_spec();
  s.overrides.push_back("controller.kind=lamprey");
  s.overrides.push_back("drive.walking=0");
  EXPECT_THROW(scenes::WalkingProblem{s}, scenes::SceneError);
  s = short_spec();
  s.levels = {0.4, 11.0};  // beyond drive.walking's range
  EXPECT_THROW(scenes::WalkingProblem{s}, scenes::SceneError);
  // No levels: the stage's own.
  s = short_spec();
  s.levels = {};
  EXPECT_EQ(scenes::WalkingProblem{s}.spec().levels, (std::vector<double>{0.3, 0.5, 0.7, 0.9}));
}

TEST(WalkingProblem, TheRangeOverEveryLevelCountsOnlyASpeedRisingAtEveryStep) {
  auto s = short_spec();
  s.levels = {0.3, 0.6, 0.9};
  EXPECT_EQ(scenes::WalkingProblem{s}.spec().stage_settings.at("range_over_every_level"), 1.0) << "the default";
  // A spec file written before the setting existed was made with the widest rising run: it reads as 0.
  auto written = nlohmann::json::parse(scenes::WalkingProblem{s}.spec().to_bytes());
  written.at("settings").at("stage").erase("range_over_every_level");
  EXPECT_EQ(scenes::WalkingStageSpec::from_bytes(written.dump()).stage_settings.at("range_over_every_level"), 0.0);
  EXPECT_EQ(scenes::WalkingProblem{scenes::WalkingStageSpec::from_bytes(written.dump())}.spec().stage_settings.at(
                "range_over_every_level"),
            0.0);
  std::vector<double> g(scenes::WalkingProblem{s}.dimension(), 0.3);
  s.stage_settings["range_over_every_level"] = 1.0;
  const scenes::WalkingProblem every(s);
  const auto m = every.measure(g);
  ASSERT_EQ(m.speeds_m_s.size(), 3u);
  const auto& v = m.speeds_m_s;
  const bool rises = v[1] > v[0] && v[2] > v[1];
  EXPECT_DOUBLE_EQ(m.fitness.speed_range_m_s, rises ? v[2] - v[0] : 0.0);
  const auto r = every.evaluate(g);
  EXPECT_DOUBLE_EQ(r.fitness, m.fitness.fit_max_speed * m.fitness.fit_speed_range * m.fitness.fit_limbs);
  s.stage_settings["range_over_every_level"] = 0.0;
  const auto runs = scenes::WalkingProblem(s).measure(g);
  EXPECT_EQ(runs.speeds_m_s, v);
  EXPECT_GE(runs.fitness.speed_range_m_s, m.fitness.speed_range_m_s) << "the widest rising run includes every level's";
  for (double bad : {0.5, -1.0, 2.0}) {
    s.stage_settings["range_over_every_level"] = bad;
    try {
      scenes::WalkingProblem p(s);
      ADD_FAILURE() << bad << " was taken";
    } catch (const scenes::SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("range_over_every_level"), std::string::npos) << e.what();
    }
  }
}

// The Table 1 batch as a job of the runner, on two threads.
int run_batch(const scenes::Table1Batch& b) {
  ga::ThreadPoolEvaluator evaluator(2);
  return scenes::jobs::run_job(scenes::table1_job(b), evaluator, {});
}

scenes::Table1Batch tiny_batch(const std::filesystem::path& dir) {
  scenes::Table1Batch b;
  b.dir = dir;
  b.spec.overrides = short_spec().overrides;
  b.spec.levels = {0.5};
  b.ga.population = 2;
  b.ga.children = 2;
  b.ga.generations = 1;
  b.ekeberg_runs = 2;
  b.evolved_runs = 0;
  return b;
}

TEST(Table1, TinyBatchResumesToTheSameTable) {
  const auto dir = test::scratch_dir("table1_batch");
  scenes::Table1Batch b = tiny_batch(dir);
  ASSERT_EQ(run_batch(b), 0);
  const auto rows = scenes::read_table1_runs(dir);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].origin, "Ekeberg");
  EXPECT_EQ(rows[1].seed, rows[0].seed + 1);
  EXPECT_EQ(rows[0].spec.levels, std::vector<double>{0.5}) << "the run's levels, from its best.json";
  // The re-measured best genome scores what the run logged.
  EXPECT_DOUBLE_EQ(rows[0].evaluation.fitness.fitness, rows[0].fitness);
  // Asked for one more generation, each run goes on from its checkpoint and ends where a run made
  // with two generations from the start ends; asked for fewer, a run keeps its own.
  b.ga.generations = 2;
  ASSERT_EQ(run_batch(b), 0);
  b.ga.generations = 1;
  ASSERT_EQ(run_batch(b), 0);
  const auto fresh = test::scratch_dir("table1_batch_fresh");
  b.dir = fresh;
  b.ga.generations = 2;
  ASSERT_EQ(run_batch(b), 0);
  for (const char* run : {"run_1", "run_2"}) {
    // The GA's state (the envelope's log line differs: the log holds wall times).
    auto ga_state = [](const std::string& ck) {
      return ck.substr(ck.find("\nga "), ck.rfind("\nend ") - ck.find("\nga "));
    };
    EXPECT_EQ(ga_state(read(dir / run / "checkpoint")), ga_state(read(fresh / run / "checkpoint"))) << run;
    EXPECT_EQ(read(dir / run / "best.json"), read(fresh / run / "best.json")) << run;
    EXPECT_EQ(scenes::GenomeFile::read(dir / run / "best.json").generation, 2u);
  }
  // Another spec, or another population, in the same directory is refused.
  b.dir = dir;
  b.spec.levels = {0.6};
  EXPECT_THROW(run_batch(b), scenes::jobs::JobError);
  b.spec.levels = {0.5};
  b.ga.population = b.ga.children = 3;
  EXPECT_THROW(run_batch(b), scenes::jobs::JobError);
}

// The walking stage through the stage interface of problem.hpp (what `animat evolve --stage
// walking` and the MPI workers use): registered by name, described as a stage problem, its gene
// specs give exactly the decoded weights, and its best.json round-trips.
TEST(WalkingStage, IsAStageProblemWithGeneSpecsThatDecode) {
  const auto names = scenes::stage_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "walking"), names.end());
  scenes::StageSpec spec;
  spec.stage = "walking";
  spec.overrides = {"simulation.duration_s=1.0", "analysis.settle_s=0.5"};
  const auto problem = scenes::make_stage_problem(spec);
  ASSERT_EQ(problem->dimension(), neural::walking_gene_slots().size());
  const auto d = problem->describe();
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, scenes::kStageProblemKind);
  EXPECT_EQ(scenes::StageSpec::from_bytes(d->data), scenes::resolve_stage_spec(spec));
  const auto genes = scenes::stage_genes(spec);
  ASSERT_EQ(genes.size(), problem->dimension());
  std::vector<double> g(genes.size());
  for (std::size_t k = 0; k < g.size(); ++k) g[k] = static_cast<double>(k % 7 + 1) / 8.0;
  const scenes::WalkingProblem wp(spec);
  const auto decoded = wp.scene_for(g, 0.5).walking.connections;
  ASSERT_EQ(decoded.size(), genes.size());  // no gene is 0, so none is dropped
  for (std::size_t k = 0; k < genes.size(); ++k)
    EXPECT_DOUBLE_EQ(decoded[k].weight, genes[k].value(g[k])) << genes[k].name;

  scenes::GenomeFile f;
  f.stage = "walking";
  f.genes = genes;
  f.genome = g;
  f.spec = wp.spec();
  f.seed = 7;
  const auto back = scenes::GenomeFile::from_json(f.to_json(), "best.json");
  EXPECT_EQ(back, f);
  const auto scene = scenes::scene_for_genome(back);
  EXPECT_EQ(scene.walking.connections.size(), genes.size());
  EXPECT_DOUBLE_EQ(scene.salamander_drive.walking, wp.spec().levels.back());
  EXPECT_EQ(scenes::stage_ga_defaults("walking").population, 30u);
}

TEST(WalkingStage, RestsOnASwimmingGenomeOnly) {
  scenes::StageSpec spec;
  spec.stage = "walking";
  spec.scene_toml = "description = \"x\"\n";
  spec.from_genome_json = "{}";
  EXPECT_THROW(scenes::make_stage_problem(spec), scenes::SceneError);
}

// The walking oscillators on an evolved swimmer copy its segment: connections and brainstem drive
// weights (WalkingParams::from_swimming), through the scene text the batch and --from store.
TEST(WalkingStage, OnAnEvolvedSwimmerTheOscillatorsCopyItsDriveWeights) {
  scenes::Scene swimmer = scenes::load_scene(test::shipped_scene("genomes/swimming_coupling.toml"));
  ASSERT_NE(swimmer.cpg.drive_weight, neural::CpgParams{}.drive_weight);  // not Ekeberg's
  scenes::WalkingStageSpec spec = short_spec();
  spec.scene_toml = scenes::walking_scene_on_swimmer(swimmer, "a test swimmer");
  const scenes::WalkingProblem p(spec);
  EXPECT_EQ(p.base_scene().cpg.drive_weight, swimmer.cpg.drive_weight);
  const auto w = neural::WalkingParams::from_swimming(p.base_scene().cpg);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(w.drive_weight[i], swimmer.cpg.drive_weight[i]);
  ASSERT_EQ(p.base_scene().cpg.connections.size(), swimmer.cpg.connections.size());
  for (std::size_t i = 0; i < swimmer.cpg.connections.size(); ++i)
    EXPECT_EQ(p.base_scene().cpg.connections[i].weight, swimmer.cpg.connections[i].weight);
}

// A Table 1 run's best.json is a genome file of the stage interface: it reads back and gives the
// run's walking connections on its own scene, the evolved swimmer's network included.
TEST(Table1, RunGenomeFileGivesTheRunsController) {
  const auto dir = test::scratch_dir("table1_genome_file");
  scenes::Table1Batch b = tiny_batch(dir);
  b.spec.levels = {};
  b.ekeberg_runs = 1;
  b.evolved_runs = 1;
  b.evolved_swimming_scene = test::shipped_scene("genomes/swimming_coupling.toml");
  ASSERT_EQ(run_batch(b), 0);
  const auto rows = scenes::read_table1_runs(dir);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].origin, "evolved");
  for (const auto& r : rows) {
    const auto file = scenes::GenomeFile::read(dir / ("run_" + std::to_string(r.seed)) / "best.json");
    scenes::Scene s = scenes::scene_for_genome(file);
    ASSERT_EQ(s.walking.connections.size(), r.connections.size()) << r.run;
    for (std::size_t k = 0; k < s.walking.connections.size(); ++k)
      EXPECT_DOUBLE_EQ(s.walking.connections[k].weight, r.connections[k].weight) << r.run;
    // The run on the evolved swimmer carries its network, in the genome and in its scene file.
    const auto scene_file = scenes::parse_scene(scenes::walking_scene_toml(r),
                                                (test::source_dir() / "scenes" / "genomes" / "x.toml").string());
    EXPECT_EQ(scene_file.cpg.drive_weight, s.cpg.drive_weight) << r.run;
    if (r.origin == "evolved") {
      EXPECT_NE(s.cpg.drive_weight, neural::CpgParams{}.drive_weight);
    }
  }
}
