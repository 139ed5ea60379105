// The whole closed-loop evaluation: scenes/lamprey_swim.toml (Ekeberg's 100-segment CPG driving
// the 10-link lamprey in water, 10 s at the scene's dt = 1 ms = 10 000 steps), no trace, through
// scenes::Experiment exactly as `animat simulate` runs it, on ODE and on the reference backend;
// the *_dt_0_5ms variants run it at the neural scenes' 0.5 ms (20 000 steps) for comparison.
// Counters: rtf_cpu / rtf_wall = simulated seconds per CPU / wall second (the target: ≥ 100 with
// ODE), us_per_step. BM_LoopStages runs the same Experiment with a clock read after each stage to
// give the per-stage split (the clock reads add ~0.1 µs per step, so its total is a little above
// BM_LoopEvaluation's); it checks it reproduces the Experiment's result bit for bit.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "animat/engine/mechanics.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/loop.hpp"
#include "stage_clock.hpp"
#include "animat/scenes/scene.hpp"

namespace {
using namespace animat;
using Clock = std::chrono::steady_clock;

// The bench binary is not told the source tree, so the scene is found from this file's path
// (CMake compiles it by absolute path); ANIMAT_LOOP_SCENE overrides.
std::filesystem::path scene_file(const char* name = "lamprey_swim.toml") {
  if (const char* s = std::getenv("ANIMAT_LOOP_SCENE")) return s;
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "scenes" / name;
}

// dt_s = 0: the scene's own step. `name`: a shipped scene (the salamander's for the walking stage).
scenes::Scene lamprey_scene(engine::Backend backend, double dt_s = 0.0, const char* name = "lamprey_swim.toml") {
  std::vector<std::string> overrides;
  if (dt_s > 0.0) overrides.push_back("simulation.dt_s=" + std::to_string(dt_s));
  scenes::Scene s = scenes::load_scene(scene_file(name), overrides);
  s.backend = backend;
  return s;
}

void set_rates(benchmark::State& state, double simulated_s, long long steps, double wall_s) {
  const auto iters = static_cast<double>(state.iterations());
  // kIsIterationInvariantRate divides by the CPU time of the whole run: simulated s per CPU s.
  state.counters["rtf_cpu"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["rtf_wall"] = iters * simulated_s / wall_s;
  state.counters["us_per_step_wall"] = 1e6 * wall_s / (iters * static_cast<double>(steps));
}

// One evaluation per iteration: Experiment built from the already parsed scene (network, body,
// mechanics, wiring), run to the end, analysis finished.
void BM_LoopEvaluation(benchmark::State& state, engine::Backend backend, double dt_s) {
  const scenes::Scene scene = lamprey_scene(backend, dt_s);
  double wall_s = 0.0, sim_s = 0.0, speed = 0.0;
  long long steps = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    scenes::Experiment exp(scene);
    const scenes::ExperimentResult r = exp.run(nullptr);
    wall_s += std::chrono::duration<double>(Clock::now() - t0).count();
    if (r.diverged || !r.locomotion) state.SkipWithError("the lamprey swim diverged or did not settle");
    sim_s = r.simulated_s;
    steps = r.steps;
    speed = r.locomotion ? r.locomotion->speed_m_s : 0.0;
    benchmark::DoNotOptimize(speed);
  }
  set_rates(state, sim_s, steps, wall_s);
  state.counters["speed_mm_s"] = 1e3 * speed;
}

// Building the Experiment alone (part of every evaluation above).
void BM_LoopSetup(benchmark::State& state, engine::Backend backend) {
  const scenes::Scene scene = lamprey_scene(backend);
  for (auto _ : state) {
    scenes::Experiment exp(scene);
    benchmark::DoNotOptimize(exp.total_steps());
  }
}

// The Experiment's own loop, timed stage by stage: a StageObserver reads the clock after each of
// the loop stages (scenes/loop.hpp: sense, neural, actuate, mechanics) and the record stage
// (BurstAnalyzer every step, locomotion every sample). The drive plan is applied once, when the
// controller is built, as in every evaluation.
constexpr std::array<const char*, scenes::kStageCount> kStageNames = {"sense_us", "neural_us", "actuate_us",
                                                                      "mechanics_us", "record_us"};

using bench::StageClock;

constexpr std::array<const char*, engine::kStepPartCount> kPartNames = {"mech_pins_us", "mech_forces_us",
                                                                        "mech_solve_us", "mech_read_us"};

// The mechanics stage split into the parts of an ODE step, and the pins' reaction rows' share of
// the solve: a line through the mean solve time against the number of pinned feet (weighted by
// steps), its slope times the mean number pinned (`mech_pin_rows_us`); `solve_us_Nfeet` gives the
// points, so whether a line fits is visible.
void set_part_counters(benchmark::State& state, const StageClock& clock, long long steps_total) {
  const auto steps = static_cast<double>(steps_total);
  for (std::size_t p = 0; p < kPartNames.size(); ++p) state.counters[kPartNames[p]] = 1e6 * clock.part_s[p] / steps;
  double n = 0.0, sx = 0.0, sy = 0.0;
  for (std::size_t k = 0; k < clock.steps_by_feet.size(); ++k) {
    const auto w = static_cast<double>(clock.steps_by_feet[k]);
    if (w == 0.0) continue;
    const double y = 1e6 * clock.solve_s_by_feet[k] / w;
    state.counters["solve_us_" + std::to_string(k) + "feet"] = y;
    state.counters["steps_frac_" + std::to_string(k) + "feet"] = w / steps;
    n += w;
    sx += w * static_cast<double>(k);
    sy += w * y;
  }
  if (n == 0.0) return;  // the reference backend does not report its parts
  const double mx = sx / n, my = sy / n;
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t k = 0; k < clock.steps_by_feet.size(); ++k) {
    const auto w = static_cast<double>(clock.steps_by_feet[k]);
    if (w == 0.0) continue;
    const double dx = static_cast<double>(k) - mx;
    sxy += w * dx * (1e6 * clock.solve_s_by_feet[k] / w - my);
    sxx += w * dx * dx;
  }
  state.counters["pinned_feet_mean"] = mx;
  state.counters["mech_pin_rows_us"] = sxx > 0.0 ? mx * sxy / sxx : 0.0;
}

void BM_LoopStages(benchmark::State& state, engine::Backend backend, const char* name) {
  const scenes::Scene scene = lamprey_scene(backend, 0.0, name);
  // The reference result to reproduce.
  double expected_speed = 0.0;
  {
    scenes::Experiment exp(scene);
    expected_speed = exp.run(nullptr).locomotion.value().speed_m_s;
  }
  StageClock clock;
  long long steps_total = 0;
  double sim_s = 0.0, wall_s = 0.0;
  for (auto _ : state) {
    const auto w0 = Clock::now();
    scenes::Experiment exp(scene);
    exp.start(nullptr);
    if (engine::Mechanics* m = exp.mechanics()) m->set_step_observer(&clock);
    clock.restart();
    while (exp.advance(nullptr, &clock)) {
    }
    const scenes::ExperimentResult r = exp.result();
    wall_s += std::chrono::duration<double>(Clock::now() - w0).count();
    benchmark::DoNotOptimize(r);
    if (r.diverged || !r.locomotion || r.locomotion->speed_m_s != expected_speed) {
      state.SkipWithError("the stage-timed loop does not reproduce the Experiment's speed");
      return;
    }
    steps_total += r.steps;
    sim_s = r.simulated_s;
  }
  for (std::size_t s = 0; s < kStageNames.size(); ++s)
    state.counters[kStageNames[s]] = 1e6 * clock.stage_s[s] / static_cast<double>(steps_total);
  set_part_counters(state, clock, steps_total);
  set_rates(state, sim_s, steps_total / static_cast<long long>(state.iterations()), wall_s);
}

using bench::thread_cpu_s;

// The walking stage against the lamprey swim in one run: both Experiments (lamprey_swim.toml and
// the evolved walker, on ODE) are advanced in alternating chunks of kChunk steps, each with its
// own StageClock, so that both see the same machine (its speed drifts within seconds when it is
// shared), and between them a second copy of each runs the same number of steps without any
// clock (the stage clock's ten reads a step cost about 0.3 µs). Each run restarts when it ends,
// and each finished run must reproduce its untimed speed bit for bit. Counters: per stage and per
// part of the ODE step, µs per step of wall time, `swim_*` and `walk_*` (`*_total_us` their
// sum); `*_cpu_us` and `*_plain_cpu_us`, the thread's CPU time per step with and without the
// clock reads (under load the wall clock also counts time the core served other jobs);
// `ratio_neural`, `ratio_solve` = walk / swim of those stages, `ratio_step` = walk / swim of the
// plain CPU time; `*_outside_share` = the share of the plain step that is neither dWorldStep nor
// the neural step (the project's own work around ODE): 1 − (neural + solve) / total of the timed
// step, scaled by its CPU time to the plain CPU time.
struct TimedRun {
  scenes::Scene scene;
  double expected_speed = 0.0;
  StageClock clock;
  std::unique_ptr<scenes::Experiment> exp, plain;
  long long steps = 0, plain_steps = 0;
  double cpu_s = 0.0, plain_s = 0.0;  // thread CPU time, with and without the stage clock

  TimedRun(const char* name) : scene(lamprey_scene(engine::Backend::Ode, 0.0, name)) {
    scenes::Experiment e(scene);
    expected_speed = e.run(nullptr).locomotion.value().speed_m_s;
    begin();
  }
  void begin() {
    exp = std::make_unique<scenes::Experiment>(scene);
    exp->start(nullptr);
    if (engine::Mechanics* m = exp->mechanics()) m->set_step_observer(&clock);
  }
  bool finished_well(const scenes::Experiment& e) const {
    const scenes::ExperimentResult r = e.result();
    return !r.diverged && r.locomotion && r.locomotion->speed_m_s == expected_speed;
  }
  // The same steps without a clock; restarts are not timed.
  bool advance_plain(int steps_wanted) {
    if (!plain) {
      plain = std::make_unique<scenes::Experiment>(scene);
      plain->start(nullptr);
    }
    double t0 = thread_cpu_s();
    for (int k = 0; k < steps_wanted; ++k) {
      const bool more = plain->advance(nullptr);
      ++plain_steps;
      if (!more) {
        plain_s += thread_cpu_s() - t0;
        if (!finished_well(*plain)) return false;
        plain = std::make_unique<scenes::Experiment>(scene);
        plain->start(nullptr);
        t0 = thread_cpu_s();
      }
    }
    plain_s += thread_cpu_s() - t0;
    return true;
  }
  double plain_cpu_us() const { return 1e6 * plain_s / static_cast<double>(plain_steps); }
  double cpu_us() const { return 1e6 * cpu_s / static_cast<double>(steps); }
  // False if a finished run does not reproduce the untimed one.
  bool advance(int steps_wanted) {
    double t0 = thread_cpu_s();
    for (int k = 0; k < steps_wanted; ++k) {
      clock.restart();
      const bool more = exp->advance(nullptr, &clock);
      ++steps;
      if (!more) {
        cpu_s += thread_cpu_s() - t0;
        if (!finished_well(*exp)) return false;
        begin();
        t0 = thread_cpu_s();
      }
    }
    cpu_s += thread_cpu_s() - t0;
    return true;
  }
  double stage_us(scenes::Stage s) const {
    return 1e6 * clock.stage_s[static_cast<std::size_t>(s)] / static_cast<double>(steps);
  }
  double part_us(engine::StepPart p) const {
    return 1e6 * clock.part_s[static_cast<std::size_t>(p)] / static_cast<double>(steps);
  }
  double total_us() const {
    double t = 0.0;
    for (double x : clock.stage_s) t += x;
    return 1e6 * t / static_cast<double>(steps);
  }
};

void BM_LoopStagesWalkVsSwim(benchmark::State& state) {
  constexpr int kChunk = 100;
  TimedRun swim("lamprey_swim.toml"), walk("genomes/walking_table1_run08.toml");
  for (auto _ : state) {
    if (!swim.advance(kChunk) || !swim.advance_plain(kChunk) || !walk.advance(kChunk) || !walk.advance_plain(kChunk)) {
      state.SkipWithError("a stage-timed run does not reproduce its Experiment's speed");
      return;
    }
  }
  for (auto* run : {&swim, &walk}) {
    const std::string p = run == &swim ? "swim_" : "walk_";
    for (std::size_t s = 0; s < kStageNames.size(); ++s)
      state.counters[p + kStageNames[s]] = run->stage_us(static_cast<scenes::Stage>(s));
    for (std::size_t k = 0; k < kPartNames.size(); ++k)
      state.counters[p + kPartNames[k]] = run->part_us(static_cast<engine::StepPart>(k));
    state.counters[p + "total_us"] = run->total_us();
    state.counters[p + "cpu_us"] = run->cpu_us();
    state.counters[p + "plain_cpu_us"] = run->plain_cpu_us();
    const double own = (run->stage_us(scenes::Stage::Neural) + run->part_us(engine::StepPart::Solve)) / run->total_us();
    state.counters[p + "outside_share"] = 1.0 - own * run->cpu_us() / run->plain_cpu_us();
  }
  state.counters["ratio_neural"] = walk.stage_us(scenes::Stage::Neural) / swim.stage_us(scenes::Stage::Neural);
  state.counters["ratio_solve"] = walk.part_us(engine::StepPart::Solve) / swim.part_us(engine::StepPart::Solve);
  state.counters["ratio_step"] = walk.plain_cpu_us() / swim.plain_cpu_us();
}

// The neural step alone, the walker's network against the lamprey's in one run: each scene's
// network and state after 2 s of its closed-loop run (neither scene has edge cells, so the
// network runs on by itself exactly as in the loop), stepped in alternating chunks of 200 steps;
// CPU time of this thread. Each network goes back to its 2 s state after 4 s of network time (a
// run's 6 s), outside the timing: run on alone for minutes, the walker's trunk MNs fall silent and
// their ϑ decays into subnormal numbers (within 100-200 s), whose arithmetic is many times slower
// and which no evaluation reaches.
void BM_LoopNeuralWalkVsSwim(benchmark::State& state) {
  constexpr int kRestartSteps = 4000;
  struct Net {
    std::unique_ptr<scenes::Experiment> exp;
    neural::NetworkState start, s;
    double dt = 0.0, seconds = 0.0;
    int since_start = 0;
    explicit Net(const char* name)
        : exp(std::make_unique<scenes::Experiment>(lamprey_scene(engine::Backend::Ode, 0.0, name))) {
      exp->start(nullptr);
      while (exp->time_s() < 2.0) exp->advance(nullptr);
      start = *exp->controller().network_state();
      s = start;
      dt = exp->scene().simulation.dt_s;
    }
    void run(int steps) {
      if (since_start >= kRestartSteps) {
        // In place, so that the arrays keep their addresses (and their alignment to each other).
        for (auto [from, to] : {std::pair{&start.xi_exc, &s.xi_exc},
                                {&start.xi_inh, &s.xi_inh},
                                {&start.adaptation, &s.adaptation},
                                {&start.output, &s.output},
                                {&start.drive, &s.drive},
                                {&start.external, &s.external},
                                {&start.workspace, &s.workspace}})
          std::copy(from->begin(), from->end(), to->begin());
        since_start = 0;
      }
      const neural::Network& net = *exp->controller().network();
      const double t0 = thread_cpu_s();
      for (int k = 0; k < steps; ++k) net.step(s, dt);
      seconds += thread_cpu_s() - t0;
      since_start += steps;
      benchmark::DoNotOptimize(s.output.data());
    }
  };
  constexpr int kChunk = 200;
  Net swim("lamprey_swim.toml"), walk("genomes/walking_table1_run08.toml");
  long long steps = 0;
  for (auto _ : state) {
    swim.run(kChunk);
    walk.run(kChunk);
    steps += kChunk;
  }
  state.counters["swim_us"] = 1e6 * swim.seconds / static_cast<double>(steps);
  state.counters["walk_us"] = 1e6 * walk.seconds / static_cast<double>(steps);
  state.counters["ratio"] = walk.seconds / swim.seconds;
  state.counters["swim_units"] = swim.exp->controller().unit_count();
  state.counters["walk_units"] = walk.exp->controller().unit_count();
}

}  // namespace

BENCHMARK_CAPTURE(BM_LoopEvaluation, ode, engine::Backend::Ode, 0.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopEvaluation, reference, engine::Backend::Reference, 0.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopEvaluation, ode_dt_0_5ms, engine::Backend::Ode, 0.0005)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopEvaluation, reference_dt_0_5ms, engine::Backend::Reference, 0.0005)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopStages, ode, engine::Backend::Ode, "lamprey_swim.toml")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopStages, reference, engine::Backend::Reference, "lamprey_swim.toml")
    ->Unit(benchmark::kMillisecond);
// One walking-stage run (the evolved walker on ground: pinned feet, 4 limbs, 820 units).
BENCHMARK_CAPTURE(BM_LoopStages, salamander_walk_ode, engine::Backend::Ode, "genomes/walking_table1_run08.toml")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoopStagesWalkVsSwim)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoopNeuralWalkVsSwim)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopSetup, ode, engine::Backend::Ode)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopSetup, reference, engine::Backend::Reference)->Unit(benchmark::kMillisecond);
