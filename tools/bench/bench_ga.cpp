// The GA's own cost per generation (selection, crossover, mutation, the batch hand-over,
// truncation) on a problem that costs nothing, evaluated inline: what every generation of an
// evolution pays on top of its evaluations.
#include <benchmark/benchmark.h>

#include <span>

#include "animat/ga/algorithm.hpp"
#include "sum_problem.hpp"

namespace {

using namespace animat::ga;

using animat::bench::SumProblem;

// Arguments: population (= children per generation), genes.
void BM_GaGeneration(benchmark::State& state) {
  GaParameters p;
  p.population = static_cast<std::size_t>(state.range(0));
  p.children = p.population;
  p.generations = 1000000;
  const SumProblem problem(static_cast<std::size_t>(state.range(1)));
  ThreadPoolEvaluator ev(1);
  GeneticAlgorithm ga(p);
  ga.init(problem, ev);
  for (auto _ : state) {
    const GenerationStats s = ga.step_generation(problem, ev);
    benchmark::DoNotOptimize(s.best_fitness);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(p.children));
}
BENCHMARK(BM_GaGeneration)->Args({100, 20})->Args({100, 100})->Args({1000, 20})->Unit(benchmark::kMicrosecond);

// A checkpoint written and read back, for a population of 100 × 50 genes.
void BM_GaCheckpointRoundTrip(benchmark::State& state) {
  GaParameters p;
  const SumProblem problem(50);
  ThreadPoolEvaluator ev(1);
  GeneticAlgorithm ga(p);
  ga.init(problem, ev);
  for (auto _ : state) {
    const std::string text = ga.checkpoint();
    benchmark::DoNotOptimize(GeneticAlgorithm::from_checkpoint(text).generation());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(ga.checkpoint().size()));
}
BENCHMARK(BM_GaCheckpointRoundTrip)->Unit(benchmark::kMicrosecond);

}  // namespace
