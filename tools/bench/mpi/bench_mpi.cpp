// Evaluation throughput and overhead of the MPI evaluator (ga/mpi). One program for every
// configuration: run it under mpirun for N ranks, or alone for the thread-pool evaluator.
//
//   animat_bench_mpi --threads=T [benchmark flags]              one process, T threads
//   mpirun -np N animat_bench_mpi --threads=T [benchmark flags]  N ranks × T threads
//   ... --rank0-threads=0                                         rank 0 only passes messages
//
// Rank 0 runs Google Benchmark; the other ranks serve. Wall time throughout (rank 0 mostly waits).
//   BM_RoundTrip/genes: a batch of 256 genomes of a problem that costs nothing (the sum of the
//     genes): the per-evaluation cost of the evaluator itself (messages, encoding, hand-out);
//     with --rank0-threads=0 on 2 ranks every evaluation is one MPI round trip to the worker.
//   BM_Wire/genes: encoding and decoding one work message and its result (CPU only).
//   BM_Swim: a batch of 8 evaluations of the shipped lamprey swim (scenes/lamprey_swim.toml,
//     100 segments + 10-link body in water, 10 s): evaluations per second on a realistic load.
// Figures and the projection to many ranks: docs/performance.md, "MPI".
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "animat/ga/evaluator.hpp"
#include "animat/ga/mpi/evaluator.hpp"
#include "animat/ga/mpi/wire.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/scene.hpp"
#include "sum_problem.hpp"

namespace {

using namespace animat;
using namespace animat::ga;

using animat::bench::SumProblem;

// The lamprey swim scene, the genome unused (the cost of a real evaluation is what matters
// here); fitness: the swimming speed. Data: the scene file's path (every rank reads it).
class SwimProblem final : public Problem {
 public:
  explicit SwimProblem(std::string path) : path_(std::move(path)), scene_(scenes::load_scene(path_)) {}
  std::size_t dimension() const override { return 4; }
  EvaluationResult evaluate(std::span<const double>) const override {
    scenes::Experiment experiment(scene_);
    const scenes::ExperimentResult r = experiment.run(nullptr);
    if (r.diverged || !r.locomotion) return {0.0, {}, true, "the swim diverged or did not settle"};
    return {r.locomotion->speed_m_s, {{"speed_m_s", r.locomotion->speed_m_s}}, false, ""};
  }
  std::optional<ProblemDescription> describe() const override { return ProblemDescription{"bench.swim", path_}; }

 private:
  std::string path_;
  scenes::Scene scene_;
};

std::string scene_file() {
  if (const char* s = std::getenv("ANIMAT_LOOP_SCENE")) return s;
  return (std::filesystem::path(ANIMAT_SOURCE_DIR) / "scenes" / "lamprey_swim.toml").string();
}

Evaluator* g_evaluator = nullptr;

std::vector<Genome> genomes(std::size_t count, std::size_t genes) {
  std::vector<Genome> g(count, Genome(genes));
  for (std::size_t i = 0; i < count; ++i)
    for (std::size_t k = 0; k < genes; ++k) g[i][k] = static_cast<double>((i * 31 + k * 7) % 101) / 100.0;
  return g;
}

void BM_RoundTrip(benchmark::State& state) {
  const auto genes = static_cast<std::size_t>(state.range(0));
  const SumProblem problem(genes, true);
  const std::vector<Genome> batch = genomes(256, genes);
  for (auto _ : state) benchmark::DoNotOptimize(g_evaluator->evaluate(problem, batch));
  state.SetItemsProcessed(state.iterations() * static_cast<long long>(batch.size()));
  // Bytes on the wire for one genome and its result (one-genome messages).
  state.counters["work_bytes"] = static_cast<double>(mpi::encode(mpi::WorkMessage{1, 0, {batch[0]}}).size());
  state.counters["result_bytes"] =
      static_cast<double>(mpi::encode(mpi::ResultMessage{0, {problem.evaluate(batch[0])}}).size());
  state.SetLabel(g_evaluator->description());
}
BENCHMARK(BM_RoundTrip)->Arg(10)->Arg(100)->Arg(1000)->UseRealTime()->Unit(benchmark::kMicrosecond);

// Encoding and decoding one genome's work message and its result (10 named metrics): the CPU
// part of a round trip, without MPI.
void BM_Wire(benchmark::State& state) {
  const auto genes = static_cast<std::size_t>(state.range(0));
  const std::vector<Genome> one = genomes(1, genes);
  EvaluationResult result{0.5, {}, false, ""};
  for (int k = 0; k < 10; ++k) result.metrics.emplace_back("metric_" + std::to_string(k), 0.1 * k);
  for (auto _ : state) {
    const mpi::WorkMessage w = mpi::decode_work(mpi::encode(mpi::WorkMessage{1, 0, one}));
    const mpi::ResultMessage r = mpi::decode_result(mpi::encode(mpi::ResultMessage{w.first, {result}}));
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_Wire)->Arg(10)->Arg(100)->Arg(1000);

void BM_Swim(benchmark::State& state) {
  const SwimProblem problem(scene_file());
  const std::vector<Genome> batch = genomes(8, problem.dimension());
  for (auto _ : state) benchmark::DoNotOptimize(g_evaluator->evaluate(problem, batch));
  state.SetItemsProcessed(state.iterations() * static_cast<long long>(batch.size()));
  state.SetLabel(g_evaluator->description());
}
BENCHMARK(BM_Swim)->Iterations(3)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  std::size_t threads = 1;
  long rank0_threads = -1;  // -1: as every rank
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--threads=", 10) == 0)
      threads = std::stoul(argv[i] + 10);
    else if (std::strncmp(argv[i], "--rank0-threads=", 16) == 0)
      rank0_threads = std::stol(argv[i] + 16);
    else
      args.push_back(argv[i]);
  }
  int count = static_cast<int>(args.size());
  try {
    mpi::Session session;
    if (session.rank() != 0) {
      const mpi::FactoryRegistry factories{
          {"bench.sum", [](const std::string& d) { return std::make_unique<SumProblem>(std::stoul(d), true); }},
          {"bench.swim", [](const std::string& d) { return std::make_unique<SwimProblem>(d); }}};
      mpi::serve(session, factories, threads);
      return 0;
    }
    std::unique_ptr<Evaluator> evaluator;
    if (session.active())
      evaluator = std::make_unique<mpi::MpiEvaluator>(
          session, rank0_threads < 0 ? threads : static_cast<std::size_t>(rank0_threads));
    else
      evaluator = std::make_unique<ThreadPoolEvaluator>(threads);
    g_evaluator = evaluator.get();
    benchmark::Initialize(&count, args.data());
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "animat_bench_mpi: " << e.what() << "\n";
    return 1;
  }
}
