// The lamprey stages' evaluations (scenes/problem.hpp) as an evolution pays for them: a batch of
// 8 genomes through ga::ThreadPoolEvaluator on 1 and 2 threads (evals_per_s; the 2/1 ratio of the
// same run is the parallel efficiency × 2). Two batches per stage: `ekeberg`, 8 copies of the
// stage's genome nearest Ekeberg's controller (scenes::ekeberg_genome) (every run goes to the end: the cost of a good
// member), and `random`, 8 random genomes of a fixed seed (an early generation, where many
// evaluations stop early). BM_StageSplit times the loop stages of one run of the stage's scene
// (scene_for_genome of the Ekeberg genome) with a StageObserver: where an evaluation's time goes.
// BM_StageEfficiency alternates 1- and 2-thread batches for a speed-up that a drift of the
// machine's speed does not bias; BM_StagePairing measures, independently of other load on the
// machine, how much a stage's loop step slows down while the other core steps the same scene;
// BM_StageCapacity sets the 2-thread speed against both cores' 1-thread speeds of the same
// iteration, for a VM whose two vCPUs are not equally fast (docs/performance.md).
#include <benchmark/benchmark.h>
#ifdef __linux__
#include <pthread.h>
#include <sched.h>
#endif

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "animat/ga/evaluator.hpp"
#include "animat/ga/random.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/loop.hpp"
#include "stage_clock.hpp"
#include "stage_results.hpp"
#include "animat/scenes/evolution_stage.hpp"
#include "animat/scenes/problem.hpp"

namespace {
using namespace animat;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kBatch = 8;

constexpr std::size_t kWideBatch = 32;  // BM_StageLanes: room for 16 lanes twice

struct StageSetup {
  std::unique_ptr<ga::Problem> problem;
  std::vector<ga::Genome> ekeberg, random;
  std::vector<ga::Genome> ekeberg_wide, random_wide;  // kWideBatch genomes; random_wide starts with `random`
  scenes::GenomeFile file;                            // the Ekeberg genome's, for BM_StageSplit
};

// docs/performance.md's stage figures are of the reference mechanics, unless a benchmark says otherwise.
const StageSetup& setup(const std::string& stage, engine::Backend backend = engine::Backend::Reference) {
  static std::vector<std::unique_ptr<StageSetup>> cache(2 * scenes::stage_names().size());  // per backend
  const auto names = scenes::stage_names();
  std::size_t i = 0;
  while (names[i] != stage) ++i;
  i = 2 * i + (backend == engine::Backend::Ode ? 1 : 0);
  if (!cache[i]) {
    auto s = std::make_unique<StageSetup>();
    scenes::StageSpec spec = scenes::stage_spec(stage);
    spec.backend = backend;
    spec = scenes::resolve_stage_spec(spec);
    s->problem = scenes::make_stage_problem(spec);
    s->file.stage = stage;
    s->file.spec = spec;
    s->file.genes = scenes::stage_genes(spec);
    s->file.genome = scenes::ekeberg_genome(spec);
    s->ekeberg.assign(kBatch, s->file.genome);
    ga::Random rng(12345);
    for (std::size_t b = 0; b < kWideBatch; ++b) {
      ga::Genome g(s->problem->dimension());
      for (double& x : g) x = rng.uniform();
      s->random_wide.push_back(std::move(g));
    }
    s->random.assign(s->random_wide.begin(), s->random_wide.begin() + kBatch);
    s->ekeberg_wide.assign(kWideBatch, s->file.genome);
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

// The 2-thread speed-up of the Ekeberg batch with the 1-thread baseline measured next to it: each
// iteration evaluates the batch on 1 and on 2 threads, in alternating order, and the counters are
// medians of the per-iteration ratios. A drift of the machine's speed (seen on the shared VM: 30-50 %
// within twenty minutes, from outside the guest) then cancels unless it is faster than an
// iteration, where separate 1- and 2-thread benchmarks run seconds apart would include it. It does not remove other
// processes' load: run it on an otherwise idle machine.
void BM_StageEfficiency(benchmark::State& state, const char* stage) {
  const StageSetup& s = setup(stage);
  ga::ThreadPoolEvaluator one(1), two(2);
  std::vector<double> speedup;
  bool two_first = false;
  for (auto _ : state) {
    double t[2] = {0.0, 0.0};
    for (int k = 0; k < 2; ++k) {
      const bool use_two = (k == 0) == two_first;
      const auto t0 = Clock::now();
      const auto results = (use_two ? two : one).evaluate(*s.problem, s.ekeberg);
      t[use_two ? 1 : 0] = std::chrono::duration<double>(Clock::now() - t0).count();
      benchmark::DoNotOptimize(results);
    }
    speedup.push_back(t[0] / t[1]);
    two_first = !two_first;
  }
  std::nth_element(speedup.begin(), speedup.begin() + static_cast<std::ptrdiff_t>(speedup.size() / 2), speedup.end());
  const double median = speedup[speedup.size() / 2];
  state.counters["speedup_2_threads"] = median;
  state.counters["efficiency_pct"] = 50.0 * median;
}

using bench::StageClock;
using bench::thread_cpu_s;

// Evaluations per second per core with `lanes` genomes evaluated together (the argument; the
// command line's --lanes) against one at a time, in the same run: each iteration evaluates a
// batch of kWideBatch genomes on one thread (the benchmark's own: ThreadPoolEvaluator runs a
// 1-thread batch inline) with lanes 1 and with `lanes`, in alternating order, each timed in the
// thread's CPU time, so other jobs on the machine do not count. Counters: evals_per_cpu_s (with
// `lanes`), evals_per_cpu_s_lanes1, lanes_ratio = their ratio, the median of the iterations'
// ratios. The two must give the same results bit for bit (an error otherwise).
void BM_StageLanes(benchmark::State& state, const char* stage, bool random,
                   engine::Backend backend = engine::Backend::Reference) {
  const StageSetup& s = setup(stage, backend);
  const auto& batch = random ? s.random_wide : s.ekeberg_wide;
  const auto lanes = static_cast<std::size_t>(state.range(0));
  ga::ThreadPoolEvaluator one(1), together(1, lanes);
  std::vector<double> ratio;
  double cpu_s[2] = {0.0, 0.0};
  bool together_first = false;
  for (auto _ : state) {
    double t[2] = {0.0, 0.0};
    std::vector<ga::EvaluationResult> results[2];
    for (int k = 0; k < 2; ++k) {
      const int which = (k == 0) == together_first ? 1 : 0;
      const double t0 = thread_cpu_s();
      results[which] = (which == 1 ? together : one).evaluate(*s.problem, batch);
      t[which] = thread_cpu_s() - t0;
    }
    if (results[0] != results[1]) {
      state.SkipWithError("lanes changed a result");
      return;
    }
    cpu_s[0] += t[0];
    cpu_s[1] += t[1];
    ratio.push_back(t[0] / t[1]);
    together_first = !together_first;
  }
  std::nth_element(ratio.begin(), ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2), ratio.end());
  const double evals = static_cast<double>(state.iterations() * kWideBatch);
  state.counters["lanes"] = static_cast<double>(lanes);
  state.counters["evals_per_cpu_s"] = evals / cpu_s[1];
  state.counters["evals_per_cpu_s_lanes1"] = evals / cpu_s[0];
  state.counters["lanes_ratio"] = ratio[ratio.size() / 2];
  const std::string mechanics = scenes::stage_named(stage).has_body() ? engine::to_string(backend) : "none (no body)";
  state.SetLabel(std::string(stage) + (random ? " random" : " ekeberg") + ", backend " + mechanics);
  bench::stage_rates()[{stage, random ? "random" : "ekeberg", mechanics, static_cast<int>(lanes)}] = {
      evals / cpu_s[1], evals / cpu_s[0], ratio[ratio.size() / 2], static_cast<long long>(evals)};
}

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
  for (std::size_t i = 0; i < kStageNames.size(); ++i)
    state.counters[kStageNames[i]] = 100.0 * clock.stage_s[i] / total;
  state.counters["ms_per_run"] = 1e3 * wall_s / static_cast<double>(state.iterations());
}

#ifdef __linux__
// Cross-core slowdown of a stage's loop step. Thread A (CPU 0, the benchmark thread) steps the
// stage's reference scene in chunks of about 100 µs. Thread B (CPU 1) alternates a phase (the
// argument, ms: 10, and 250 for effects that build up slowly, such as a clock lowered for power)
// of stepping its own copy of the scene and one of spinning on the clock (so that it keeps its CPU:
// the idle phase is not handed to another process), and records each chunk with its phase. A
// chunk of A counts as `paired` when B's records cover all of it in the stepping phase, `alone`
// when they cover it in the spinning phase; chunks during which B was descheduled (a gap in its
// records) or A's run ended count as neither. Both kinds are measured in the same second under
// the same outside load, so slowdown = median paired / median alone is what two evaluations cost
// each other through the resources their cores share (caches, memory, power), whatever else the
// machine runs. Other processes only thin out the chunks.
using Tick = std::chrono::steady_clock::time_point;
struct Chunk {
  Tick start, end;
  bool stepping;
};

bool pin_to_cpu(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

// Steps `e` (restarted when its run ends) `steps` times; false if the chunk is not steps alone:
// the run ended inside it, or it began by building the next run.
bool step_chunk(const scenes::Scene& scene, std::unique_ptr<scenes::Experiment>& e, long long steps) {
  const bool fresh = !e;
  if (fresh) {
    e = std::make_unique<scenes::Experiment>(scene);
    e->start();
  }
  for (long long i = 0; i < steps; ++i)
    if (!e->advance()) {
      e.reset();
      return false;
    }
  return !fresh;
}

void BM_StagePairing(benchmark::State& state, const char* stage) {
  const scenes::Scene scene = scenes::scene_for_genome(setup(stage).file);
  cpu_set_t saved;
  pthread_getaffinity_np(pthread_self(), sizeof saved, &saved);
  if (std::thread::hardware_concurrency() < 2 || !pin_to_cpu(0)) {
    state.SkipWithError("needs CPUs 0 and 1");
    return;
  }
  // Steps per chunk: about 100 µs of this scene's steps.
  std::unique_ptr<scenes::Experiment> ea;
  const auto c0 = Clock::now();
  constexpr long long kCalibrationSteps = 500;
  step_chunk(scene, ea, kCalibrationSteps);
  const double step_s = std::chrono::duration<double>(Clock::now() - c0).count() / kCalibrationSteps;
  const long long steps = std::max(1LL, std::llround(100e-6 / step_s));
  constexpr double kWindowS = 1.0;
  const auto phase = std::chrono::milliseconds(state.range(0));
  std::vector<double> paired, alone;
  for (auto _ : state) {
    std::vector<Chunk> a, b;
    a.reserve(1 << 16);
    b.reserve(1 << 16);
    std::atomic<bool> go{false};
    const Tick end =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kWindowS));
    std::thread partner([&] {
      if (!pin_to_cpu(1)) return;
      std::unique_ptr<scenes::Experiment> eb;
      while (!go.load()) {
      }
      for (bool stepping = true; Clock::now() < end; stepping = !stepping) {
        const Tick p0 = Clock::now();
        while (Clock::now() - p0 < phase && Clock::now() < end) {
          const Tick t0 = Clock::now();
          bool whole = true;
          if (stepping) {
            whole = step_chunk(scene, eb, steps);
          } else {
            while (Clock::now() - t0 < std::chrono::microseconds(50)) {
            }
          }
          if (whole) b.push_back({t0, Clock::now(), stepping});
        }
      }
    });
    go = true;
    while (Clock::now() < end) {
      const Tick t0 = Clock::now();
      if (step_chunk(scene, ea, steps)) a.push_back({t0, Clock::now(), true});
    }
    partner.join();
    // A chunk of A is covered by B's records of one phase with no gap longer than 5 µs.
    std::size_t j = 0;
    for (const Chunk& r : a) {
      while (j < b.size() && b[j].end < r.start) ++j;
      if (j >= b.size() || b[j].start > r.start) continue;
      const bool stepping = b[j].stepping;
      Tick reach = b[j].end;
      bool covered = true;
      for (std::size_t q = j + 1; covered && reach < r.end && q < b.size(); ++q) {
        covered = b[q].stepping == stepping && b[q].start - reach < std::chrono::microseconds(5);
        reach = b[q].end;
      }
      if (!covered || reach < r.end) continue;
      (stepping ? paired : alone).push_back(std::chrono::duration<double>(r.end - r.start).count());
    }
  }
  pthread_setaffinity_np(pthread_self(), sizeof saved, &saved);
  const auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double mp = median(paired), ma = median(alone);
  state.counters["steps_per_chunk"] = static_cast<double>(steps);
  state.counters["chunks_paired"] = static_cast<double>(paired.size());
  state.counters["chunks_alone"] = static_cast<double>(alone.size());
  state.counters["us_per_step_paired"] = 1e6 * mp / static_cast<double>(steps);
  state.counters["us_per_step_alone"] = 1e6 * ma / static_cast<double>(steps);
  state.counters["slowdown"] = ma > 0.0 ? mp / ma : 0.0;
}

// The 2-thread speed-up against what the two cores offer at the moment: each iteration times the
// Ekeberg batch on 1 thread pinned to CPU 0, on 1 thread pinned to CPU 1, and on 2 threads. On this
// shared VM one vCPU can run a single thread 40 % slower than the other (both measured alone, minutes
// apart), so 2 / 1 alone caps below 2 whatever the program does. capacity_pct = the 2-thread
// throughput ÷ the sum of the two cores' 1-thread throughputs (medians of per-iteration ratios): the
// share of the cores' combined speed the threaded evaluator turns into evaluations (8 equal ones
// over 2 cores: a split of 4/4 only if the cores are equally fast).
void BM_StageCapacity(benchmark::State& state, const char* stage) {
  const StageSetup& s = setup(stage);
  cpu_set_t saved;
  pthread_getaffinity_np(pthread_self(), sizeof saved, &saved);
  if (std::thread::hardware_concurrency() < 2 || !pin_to_cpu(0)) {
    state.SkipWithError("needs CPUs 0 and 1");
    return;
  }
  ga::ThreadPoolEvaluator one(1), two(2);
  const auto batch_s = [&](ga::ThreadPoolEvaluator& ev) {
    const auto t0 = Clock::now();
    const auto results = ev.evaluate(*s.problem, s.ekeberg);
    benchmark::DoNotOptimize(results);
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  std::vector<double> cpu0, cpu1, both, capacity, speedup;
  for (auto _ : state) {
    pin_to_cpu(0);
    const double a = batch_s(one);
    pin_to_cpu(1);
    const double b = batch_s(one);
    pthread_setaffinity_np(pthread_self(), sizeof saved, &saved);  // the pool's threads inherit it
    const double t = batch_s(two);
    cpu0.push_back(a), cpu1.push_back(b), both.push_back(t);
    capacity.push_back((1.0 / t) / (1.0 / a + 1.0 / b));
    speedup.push_back(std::min(a, b) / t);
  }
  pthread_setaffinity_np(pthread_self(), sizeof saved, &saved);
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  state.counters["ms_cpu0"] = 1e3 * median(cpu0);
  state.counters["ms_cpu1"] = 1e3 * median(cpu1);
  state.counters["ms_2_threads"] = 1e3 * median(both);
  state.counters["efficiency_pct"] = 50.0 * median(speedup);  // against the faster core alone
  state.counters["capacity_pct"] = 100.0 * median(capacity);
}
#endif

}  // namespace

#ifdef __linux__
#define ANIMAT_STAGE_PAIRING(stage)                 \
  BENCHMARK_CAPTURE(BM_StagePairing, stage, #stage) \
      ->Arg(10)                                     \
      ->Arg(250)                                    \
      ->Iterations(3)                               \
      ->UseRealTime()                               \
      ->Unit(benchmark::kMillisecond);              \
  BENCHMARK_CAPTURE(BM_StageCapacity, stage, #stage)->MinTime(3)->UseRealTime()->Unit(benchmark::kMillisecond)
#else
#define ANIMAT_STAGE_PAIRING(stage) static_assert(true)
#endif

#define ANIMAT_STAGE_BENCH(stage)                                                                                 \
  BENCHMARK_CAPTURE(BM_StageEvaluations, stage##_ekeberg, #stage, false)                                          \
      ->Arg(1)                                                                                                    \
      ->Arg(2)                                                                                                    \
      ->UseRealTime()                                                                                             \
      ->Unit(benchmark::kMillisecond);                                                                            \
  BENCHMARK_CAPTURE(BM_StageEvaluations, stage##_random, #stage, true)                                            \
      ->Arg(1)                                                                                                    \
      ->Arg(2)                                                                                                    \
      ->UseRealTime()                                                                                             \
      ->Unit(benchmark::kMillisecond);                                                                            \
  BENCHMARK_CAPTURE(BM_StageSplit, stage, #stage)->Unit(benchmark::kMillisecond);                                 \
  BENCHMARK_CAPTURE(BM_StageEfficiency, stage, #stage)->MinTime(3)->UseRealTime()->Unit(benchmark::kMillisecond); \
  ANIMAT_STAGE_PAIRING(stage)

// BM_StageLanes: the oscillator stages at 2 to 16 lanes; a body stage (no lanes path of its own:
// the same one-at-a-time evaluations) at 8, twice (once in each order), on each backend.
void oscillator_lanes(benchmark::internal::Benchmark* b) { b->Arg(2)->Arg(4)->Arg(8)->Arg(16)->MinTime(2); }
void body_lanes(benchmark::internal::Benchmark* b) { b->Arg(8)->Iterations(2); }
#define ANIMAT_STAGE_LANES(stage, widths)                                          \
  BENCHMARK_CAPTURE(BM_StageLanes, stage##_ekeberg, #stage, false)->Apply(widths); \
  BENCHMARK_CAPTURE(BM_StageLanes, stage##_random, #stage, true)->Apply(widths)

ANIMAT_STAGE_BENCH(oscillator);
ANIMAT_STAGE_BENCH(oscillator_bio);
ANIMAT_STAGE_BENCH(coupling);
ANIMAT_STAGE_BENCH(coupling_bio);
ANIMAT_STAGE_BENCH(feedback);

ANIMAT_STAGE_LANES(oscillator, oscillator_lanes);
ANIMAT_STAGE_LANES(oscillator_bio, oscillator_lanes);
ANIMAT_STAGE_LANES(coupling, body_lanes);
BENCHMARK_CAPTURE(BM_StageLanes, coupling_ekeberg_ode, "coupling", false, engine::Backend::Ode)->Apply(body_lanes);
BENCHMARK_CAPTURE(BM_StageLanes, coupling_random_ode, "coupling", true, engine::Backend::Ode)->Apply(body_lanes);
