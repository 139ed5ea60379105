// Evaluations per second of the stage problems on 1 and 2 threads, through the work loop
// `animat evolve` runs a generation on (ga::ThreadPoolEvaluator: ga::parallel_for over the
// batch), and so the parallel efficiency, rate(2) / (2 rate(1)), of one run's generations.
//
//   BM_StageBatch/<case>/<threads>: a batch of kBatch genomes evaluated as one generation is.
//     case 0  oscillator_bio, random genomes (the stage as the GA meets it: most oscillate)
//     case 1  coupling, random genomes (the initial population: many stop early)
//     case 2  coupling, every genome Ekeberg's extents (a chain that swims: no early stop,
//             the full cost of an evaluation, three 7 s swims of the 100-segment lamprey)
// Counters: evals_per_s, evaluations per wall second; cpu_ms_per_eval, CPU time of all threads
// per evaluation (on a machine shared with other work the wall-time rate shows the share of the
// cores this process got; the CPU time shows what threads cost: equal on 1 and 2 threads means
// the work loop adds nothing, so the efficiency on free cores is set by load balance alone);
// runs_per_eval, the simulations an evaluation made (fewer than the stage's drive levels: it
// stopped early). A full coupling run is
// population + generations x children evaluations (scenes::stage_ga_defaults): its wall time is
// estimated from these rates in docs/performance.md.
#include <benchmark/benchmark.h>

#include <time.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "animat/ga/evaluator.hpp"
#include "animat/ga/random.hpp"
#include "animat/neural/cpg.hpp"
#include "animat/scenes/problem.hpp"

namespace {
using namespace animat;

constexpr std::size_t kBatch = 4;

const ga::Problem& stage_problem(const std::string& stage) {
  static std::vector<std::pair<std::string, std::unique_ptr<ga::Problem>>> cache;
  for (const auto& [name, p] : cache)
    if (name == stage) return *p;
  cache.emplace_back(stage, scenes::make_stage_problem(scenes::StageSpec{stage, "", "", {}, ""}));
  return *cache.back().second;
}

std::vector<ga::Genome> random_genomes(std::size_t dimension) {
  ga::Random rng(2026);
  std::vector<ga::Genome> g(kBatch, ga::Genome(dimension));
  for (auto& genome : g)
    for (double& x : genome) x = rng.uniform();
  return g;
}

// The coupling genome of Ekeberg's extents: gene = extent / the gene's range (extents are rounded).
std::vector<ga::Genome> ekeberg_coupling_genomes() {
  const auto genes = scenes::stage_genes(scenes::StageSpec{"coupling", "", "", {}, ""});
  ga::Genome g;
  for (const auto& c : neural::CpgParams::ekeberg_connections()) {
    g.push_back(c.rostral_extent / (genes[g.size()].max - genes[g.size()].min));
    g.push_back(c.caudal_extent / (genes[g.size()].max - genes[g.size()].min));
  }
  return std::vector<ga::Genome>(kBatch, g);
}

// CPU time of the whole process (every thread), s.
double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void BM_StageBatch(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const auto threads = static_cast<std::size_t>(state.range(1));
  const std::string stage = which == 0 ? "oscillator_bio" : "coupling";
  const ga::Problem& problem = stage_problem(stage);
  const std::vector<ga::Genome> genomes = which == 2 ? ekeberg_coupling_genomes() : random_genomes(problem.dimension());
  ga::ThreadPoolEvaluator evaluator(threads);
  double wall_s = 0.0, cpu_s = 0.0;
  std::size_t failures = 0;
  double runs = 0.0;  // simulations an evaluation made (the stages' "runs" metric): early stops show here
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = process_cpu_s();
    const auto results = evaluator.evaluate(problem, genomes);
    cpu_s += process_cpu_s() - c0;
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& r : results) {
      failures += r.failed ? 1 : 0;
      for (const auto& [name, value] : r.metrics)
        if (name == "runs") runs += value;
    }
    benchmark::DoNotOptimize(results.data());
  }
  state.SetLabel(stage + (which == 2 ? " (Ekeberg's extents)" : " (random genomes)"));
  state.counters["evals_per_s"] = static_cast<double>(state.iterations() * kBatch) / wall_s;
  state.counters["cpu_ms_per_eval"] = 1e3 * cpu_s / static_cast<double>(state.iterations() * kBatch);
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["runs_per_eval"] = runs / static_cast<double>(state.iterations() * kBatch);
}
BENCHMARK(BM_StageBatch)
    ->ArgsProduct({{0, 1, 2}, {1, 2}})
    ->ArgNames({"case", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

}  // namespace
