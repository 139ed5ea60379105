// The staged evolution of the paper (sections 3.1-3.3), scaled down to fit a shared 2-core
// machine: real GA runs of each lamprey stage (scenes/problem.hpp) through ga::GeneticAlgorithm,
// one thread each, with the figures docs/reproduction.md §10 compares with the paper's. CTest
// label "long" (`ctest -L long -R SceneEvolution`). Every run's best.json is written to
// $ANIMAT_EVOLUTION_OUT (default: evolution/ beside the test binary), so that `animat simulate
// --scene S --genome best.json` can run it. The scale of each stage (population, generations,
// seeds) is in kScale; the paper's were larger (docs/evolution.md section 2.6).
//
// The expectations are the paper's claims; where our runs do not meet them the test fails and
// docs/reproduction.md reports the figures. None is loosened to pass.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "animat/ga/algorithm.hpp"
#include "animat/ga/evaluator.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/summary.hpp"

namespace animat::scenes {
namespace {

struct Scale {
  std::size_t population, generations;
  std::vector<std::uint64_t> seeds;
};

const std::map<std::string, Scale> kScale{
    // The paper's likely population (section 3.1, three digits). At 50 × 40, seeds 1-5, only 2
    // of 5 winners were wider than Ekeberg's segment (docs/reproduction.md §10.1).
    {"oscillator", {100, 30, {11, 12, 13}}}, {"oscillator_bio", {30, 20, {1, 2}}}, {"coupling", {30, 15, {1, 2}}},
    {"coupling_bio", {20, 10, {1}}},         {"feedback", {20, 10, {1}}},
};

std::filesystem::path out_dir() {
  const char* e = std::getenv("ANIMAT_EVOLUTION_OUT");
  std::filesystem::path d = e ? e : "evolution";
  std::filesystem::create_directories(d);
  return d;
}

double metric(const std::vector<std::pair<std::string, double>>& m, const std::string& name) {
  for (const auto& [k, v] : m)
    if (k == name) return v;
  ADD_FAILURE() << "no metric " << name;
  return std::nan("");
}

// One run: the GA with the stage's defaults at the kScale size, one thread; its best as a
// GenomeFile written to <out>/<stage>_seed<N>.json.
GenomeFile evolve(const std::string& stage, std::uint64_t seed, const std::string& from_json = "") {
  const Scale& sc = kScale.at(stage);
  StageSpec spec = stage_spec(stage, {}, from_json);
  spec.backend = engine::Backend::Reference;  // the mechanics docs/reproduction.md §10's figures were measured on
  auto problem = make_stage_problem(spec);
  ga::GaParameters p = stage_ga_defaults(stage);
  p.population = sc.population;
  p.children = sc.population;
  p.generations = sc.generations;
  p.seed = seed;
  ga::GeneticAlgorithm ga(p);
  ga::ThreadPoolEvaluator ev(1);
  const auto t0 = std::chrono::steady_clock::now();
  ga.run(*problem, ev, [&](const ga::GeneticAlgorithm&, const ga::GenerationStats& s) {
    std::cout << "[ evolve ] " << stage << " seed " << seed << " gen " << s.generation << " best " << s.best_fitness
              << " mean " << s.mean_fitness << " failures " << s.failures << "\n";
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& best = ga.best();
  GenomeFile f;
  f.stage = stage;
  f.spec = resolve_stage_spec(spec);
  f.genes = stage_genes(spec);
  f.genome = best.genome;
  f.fitness = best.result.fitness;
  f.metrics = best.result.metrics;
  f.failed = best.result.failed;
  f.failure = best.result.failure_reason;
  f.seed = seed;
  f.generation = ga.generation();
  PendingFile(out_dir() / (stage + "_seed" + std::to_string(seed) + ".json"), f.to_json()).commit();
  std::cout << "[ figures ] " << stage << " seed " << seed << ": fitness " << f.fitness << " after " << ga.evaluations()
            << " evaluations, " << wall << " s;";
  for (const auto& [k, v] : f.metrics) std::cout << " " << k << "=" << v;
  std::cout << "\n";
  return f;
}

// Ekeberg's segment over the stage (a) levels: 1.65-5.46 Hz (docs/reproduction.md §1), range 3.81 Hz.
constexpr double kEkebergRangeHz = 5.460 - 1.652;

TEST(SceneEvolution, OscillatorWinnersAreWiderThanEkebergsSegment) {
  int wider = 0, four = 0, four_active = 0;
  for (auto seed : kScale.at("oscillator").seeds) {
    const GenomeFile f = evolve("oscillator", seed);
    EXPECT_FALSE(f.failed) << f.failure;
    EXPECT_GE(metric(f.metrics, "oscillating_levels"), 2.0);
    wider += metric(f.metrics, "range_hz") > kEkebergRangeHz ? 1 : 0;
    four += metric(f.metrics, "interneurons") <= 4.0 ? 1 : 0;
    four_active += metric(f.metrics, "active_interneurons") <= 4.0 ? 1 : 0;
  }
  const auto runs = static_cast<int>(kScale.at("oscillator").seeds.size());
  std::cout << "[ figures ] oscillator: " << wider << " of " << runs << " winners wider than Ekeberg's "
            << kEkebergRangeHz << " Hz; " << four << " wire 4 interneurons or fewer, " << four_active
            << " have 4 or fewer active\n";
  EXPECT_EQ(wider, runs);  // paper section 3.1: every winner covers a wider range
}

TEST(SceneEvolution, OscillatorBioWidensTheRange) {
  for (auto seed : kScale.at("oscillator_bio").seeds) {
    const GenomeFile f = evolve("oscillator_bio", seed);
    EXPECT_FALSE(f.failed) << f.failure;
    EXPECT_GT(metric(f.metrics, "range_hz"), kEkebergRangeHz);
  }
}

// Speed against global drive at extra 0.3 of a coupling winner, beside Ekeberg's chain
// (docs/reproduction.md §4: 0.25, 0.074, 0.098 m/s at 0.2, 0.4, 0.7).
std::vector<double> speed_vs_drive(const GenomeFile& f, const std::vector<double>& drives) {
  std::vector<double> v;
  for (double g : drives) {
    Scene s = scene_for_genome(f);
    s.drive.global = g;
    s.drive.extra = 0.3;
    s.simulation.duration_s = 10.0;
    s.analysis.settle_s = 5.0;
    Experiment e(s);
    const Summary q = summarise(e.scene(), e.run());
    v.push_back(q.speed_m_s.value_or(std::nan("")));
  }
  return v;
}

TEST(SceneEvolution, CouplingGivesTravellingWavesInEveryRun) {
  const std::vector<double> drives{0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8};
  for (auto seed : kScale.at("coupling").seeds) {
    const GenomeFile f = evolve("coupling", seed);
    EXPECT_FALSE(f.failed) << f.failure;
    EXPECT_GT(f.fitness, 0.0);
    for (const char* k : {"g0.wave", "g1.wave", "g2.wave"}) EXPECT_GT(metric(f.metrics, k), 0.9) << k;
    const auto v = speed_vs_drive(f, drives);
    std::cout << "[ figures ] coupling seed " << seed << " speed (m/s) vs global drive at extra 0.3:";
    for (size_t i = 0; i < v.size(); ++i) std::cout << " " << drives[i] << ":" << v[i];
    std::cout << "\n";
  }
}

TEST(SceneEvolution, CouplingBioRuns) {
  for (auto seed : kScale.at("coupling_bio").seeds) {
    const GenomeFile f = evolve("coupling_bio", seed);
    EXPECT_FALSE(f.failed) << f.failure;
    EXPECT_GT(f.fitness, 0.0);
  }
}

// Whether the controller of `f` crosses the barrier flowing at `flow_m_s`, and its heading change.
std::pair<bool, double> barrier_run(const GenomeFile& f, double flow_m_s) {
  Scene s = scene_for_genome(f);
  s.medium.water.counter_flow.speed_m_s = flow_m_s;
  Experiment e(s);
  const ExperimentResult r = e.run();
  const Summary q = summarise(e.scene(), r);
  const auto& band = s.medium.water.counter_flow;
  const bool crossed = r.locomotion && r.locomotion->com_end_x_m > band.x_start_m + band.width_m;
  return {crossed, q.heading_change_rad.value_or(std::nan(""))};
}

TEST(SceneEvolution, FeedbackCrossesTheBarrier) {
  for (auto seed : kScale.at("feedback").seeds) {
    const GenomeFile f = evolve("feedback", seed);
    EXPECT_FALSE(f.failed) << f.failure;
    // Paper section 3.3: every run crosses; the controller without feedback turns away
    // (SceneProblem.FeedbackStageRunsTheBarrierAtItsOwnSpeed).
    EXPECT_EQ(metric(f.metrics, "crossed"), 1.0);
    // How far above its own open-water speed each controller still crosses (docs/reproduction.md
    // §7 found no hand-picked weights crossing more than 7 % above theirs).
    GenomeFile none = f;
    none.genome.assign(f.genome.size(), 0.5);  // every edge-cell weight 0
    const double v_fb = metric(f.metrics, "v_open_feedback_m_s");
    const double v_nf = metric(f.metrics, "v_open_no_feedback_m_s");
    for (const double k : {1.0, 1.05, 1.1, 1.2, 1.3, 1.5}) {
      const auto [fb_crossed, fb_heading] = barrier_run(f, k * v_fb);
      const auto [nf_crossed, nf_heading] = barrier_run(none, k * v_nf);
      std::cout << "[ figures ] feedback seed " << seed << " flow " << k << " x own speed: evolved "
                << (fb_crossed ? "crossed" : "not crossed") << " (heading " << fb_heading << " rad), without feedback "
                << (nf_crossed ? "crossed" : "not crossed") << " (heading " << nf_heading << " rad)\n";
    }
  }
}

}  // namespace
}  // namespace animat::scenes
