// The lamprey stages' evaluations (scenes/problem.hpp) as an evolution pays for them: a batch of
// 8 genomes through ga::ThreadPoolEvaluator on 1 and 2 threads (evals_per_s; the 2/1 ratio of the
// same run is the parallel efficiency × 2). Two batches per stage: `ekeberg`, 8 copies of the
// stage's genome nearest Ekeberg's controller (every run goes to the end: the cost of a good
// member), and `random`, 8 random genomes of a fixed seed (an early generation, where many
// evaluations stop early). BM_StageSplit times the loop stages of one run of the stage's scene
// (scene_for_genome of the Ekeberg genome) with a StageObserver: where an evaluation's time goes.
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "animat/ga/evaluator.hpp"
#include "animat/ga/random.hpp"
#include "animat/neural/cpg.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/loop.hpp"
#include "stage_clock.hpp"
#include "animat/scenes/problem.hpp"

namespace {
using namespace animat;
using Clock = std::chrono::steady_clock;
using neural::UnitType;

constexpr std::size_t kBatch = 8;

// The genome of `stage` nearest Ekeberg's controller (gene = (value − min) / (max − min)).
ga::Genome ekeberg_genome(const std::string& stage, const std::vector<scenes::GeneSpec>& genes) {
  const auto conns = neural::CpgParams::ekeberg_connections();
  const neural::CpgParams defaults;
  const auto unit = [&](std::size_t k, double v) { return (v - genes[k].min) / (genes[k].max - genes[k].min); };
  ga::Genome g(genes.size(), 0.0);
  std::size_t k = 0;
  if (stage == "oscillator") {
    for (UnitType from : {UnitType::EIN, UnitType::CIN, UnitType::LIN})
      for (UnitType to : {UnitType::EIN, UnitType::CIN, UnitType::LIN, UnitType::MN})
        for (bool contra : {false, true}) {
          for (const auto& c : conns)
            if (c.from == from && c.to == to && c.contralateral == contra) g[k] = unit(k, std::abs(c.weight));
          ++k;
        }
    g[k++] = 1.0;  // EIN excitatory, CIN and LIN inhibitory
    g[k++] = 0.0;
    g[k++] = 0.0;
    for (std::size_t t = 0; t < 4; ++t, ++k) g[k] = unit(k, defaults.drive_weight[t]);
  } else if (stage == "oscillator_bio") {
    for (const auto& c : conns) g[k] = unit(k, std::abs(c.weight)), ++k;
    for (std::size_t t = 0; t < 4; ++t, ++k) g[k] = unit(k, defaults.drive_weight[t]);
  } else if (stage == "coupling") {
    for (const auto& c : conns) {
      g[k] = unit(k, c.rostral_extent), ++k;
      g[k] = unit(k, c.caudal_extent), ++k;
    }
  } else if (stage == "coupling_bio") {
    for (UnitType from : {UnitType::EIN, UnitType::CIN, UnitType::LIN})
      for (const auto& c : conns)
        if (c.from == from) {
          g[k] = unit(k, c.rostral_extent), ++k;
          g[k] = unit(k, c.caudal_extent), ++k;
          break;
        }
  } else if (stage == "feedback") {
    // The scene's hand-picked weights: EC → EIN ipsi +1, CIN contra −1, MN ipsi +1; others 0.
    for (std::size_t i = 0; i < g.size(); ++i) g[i] = unit(i, 0.0);
    g[0] = unit(0, 1.0);
    g[3] = unit(3, -1.0);
    g[6] = unit(6, 1.0);
  }
  return g;
}

struct StageSetup {
  std::unique_ptr<ga::Problem> problem;
  std::vector<ga::Genome> ekeberg, random;
  scenes::GenomeFile file;  // the Ekeberg genome's, for BM_StageSplit
};

const StageSetup& setup(const std::string& stage) {
  static std::array<std::unique_ptr<StageSetup>, 5> cache;
  const auto names = scenes::stage_names();
  std::size_t i = 0;
  while (names[i] != stage) ++i;
  if (!cache[i]) {
    auto s = std::make_unique<StageSetup>();
    const scenes::StageSpec spec{stage, "", "", {}, ""};
    s->problem = scenes::make_stage_problem(spec);
    s->file.stage = stage;
    s->file.spec = spec;
    s->file.genes = scenes::stage_genes(spec);
    s->file.genome = ekeberg_genome(stage, s->file.genes);
    s->ekeberg.assign(kBatch, s->file.genome);
    ga::Random rng(12345);
    for (std::size_t b = 0; b < kBatch; ++b) {
      ga::Genome g(s->problem->dimension());
      for (double& x : g) x = rng.uniform();
      s->random.push_back(std::move(g));
    }
    cache[i] = std::move(s);
  }
  return *cache[i];
}

// Arguments: threads. Items: evaluations.
void BM_StageEvaluations(benchmark::State& state, const char* stage, bool random) {
  const StageSetup& s = setup(stage);
  const auto& batch = random ? s.random : s.ekeberg;
  ga::ThreadPoolEvaluator ev(static_cast<std::size_t>(state.range(0)));
  double wall_s = 0.0, fitness = 0.0;
  std::size_t failed = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const auto results = ev.evaluate(*s.problem, batch);
    wall_s += std::chrono::duration<double>(Clock::now() - t0).count();
    fitness = 0.0;
    failed = 0;
    for (const auto& r : results) fitness += r.fitness, failed += r.failed ? 1 : 0;
    benchmark::DoNotOptimize(fitness);
  }
  const double evals = static_cast<double>(state.iterations() * kBatch);
  state.counters["evals_per_s"] = evals / wall_s;
  state.counters["ms_per_eval"] = 1e3 * wall_s / evals;
  state.counters["mean_fitness"] = fitness / static_cast<double>(kBatch);
  state.counters["failed"] = static_cast<double>(failed);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kBatch));
}

using bench::StageClock;

constexpr std::array<const char*, scenes::kStageCount> kStageNames = {"sense_pct", "neural_pct", "actuate_pct",
                                                                      "mechanics_pct", "record_pct"};

// One run of the stage's reference scene, its loop stages timed; counters in % of the loop's time
// and the run's wall time.
void BM_StageSplit(benchmark::State& state, const char* stage) {
  const scenes::Scene scene = scenes::scene_for_genome(setup(stage).file);
  StageClock clock;
  double wall_s = 0.0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    scenes::Experiment e(scene);
    e.start();
    clock.restart();
    while (e.advance(nullptr, &clock)) {
    }
    benchmark::DoNotOptimize(e.result());
    wall_s += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  double total = 0.0;
  for (double x : clock.stage_s) total += x;
  for (std::size_t i = 0; i < kStageNames.size(); ++i) state.counters[kStageNames[i]] = 100.0 * clock.stage_s[i] / total;
  state.counters["ms_per_run"] = 1e3 * wall_s / static_cast<double>(state.iterations());
}

}  // namespace

#define ANIMAT_STAGE_BENCH(stage)                                                                          \
  BENCHMARK_CAPTURE(BM_StageEvaluations, stage##_ekeberg, #stage, false)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond); \
  BENCHMARK_CAPTURE(BM_StageEvaluations, stage##_random, #stage, true)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);  \
  BENCHMARK_CAPTURE(BM_StageSplit, stage, #stage)->Unit(benchmark::kMillisecond)

ANIMAT_STAGE_BENCH(oscillator);
ANIMAT_STAGE_BENCH(oscillator_bio);
ANIMAT_STAGE_BENCH(coupling);
ANIMAT_STAGE_BENCH(coupling_bio);
ANIMAT_STAGE_BENCH(feedback);
