// Evaluations per second of evolve's work loop on 1 and 2 threads, and so its parallel
// efficiency, on the evaluation every swimming stage is made of: one closed-loop lamprey swim
// (scenes/lamprey_swim.toml shortened to 3 s = 3 000 steps, Ekeberg's 100-segment CPG and the
// 10-link body in water) through scenes::Experiment, a batch of 8 of them through
// ga::parallel_for exactly as a GA generation or a sweep runs them.
// Counter evals_per_s: evaluations per wall second. Efficiency = rate(2) / (2 rate(1)), computed
// in docs/performance.md from the two rows of one run.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "animat/ga/parallel.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/scene.hpp"

namespace {
using namespace animat;

std::filesystem::path swim_scene() {
  if (const char* s = std::getenv("ANIMAT_LOOP_SCENE")) return s;
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "scenes" / "lamprey_swim.toml";
}

constexpr std::size_t kBatch = 8;

void BM_EvolveBatchSwim(benchmark::State& state) {
  const auto threads = static_cast<std::size_t>(state.range(0));
  const scenes::Scene scene =
      scenes::load_scene(swim_scene(), {"analysis.settle_s=1", "simulation.duration_s=3"});
  double wall_s = 0.0;
  std::vector<double> speed(kBatch);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    ga::parallel_for(kBatch, threads, [&](std::size_t i) {
      scenes::Experiment exp(scene);
      const scenes::ExperimentResult r = exp.run(nullptr);
      speed[i] = r.locomotion ? r.locomotion->speed_m_s : 0.0;
    });
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(speed.data());
  }
  state.counters["evals_per_s"] = static_cast<double>(state.iterations() * kBatch) / wall_s;
}
BENCHMARK(BM_EvolveBatchSwim)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
