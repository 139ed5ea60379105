// The whole closed-loop evaluation: scenes/lamprey_swim.toml (Ekeberg's 100-segment CPG driving
// the 10-link lamprey in water, 10 s at the scene's dt = 1 ms = 10 000 steps), no trace, through
// scenes::Experiment exactly as `animat simulate` runs it, on ODE and on the reference backend;
// the *_dt_0_5ms variants run it at model.md's 0.5 ms (20 000 steps) for comparison.
// Counters: rtf_cpu / rtf_wall = simulated seconds per CPU / wall second (issue 3: ≥ 100 with
// ODE), us_per_step. BM_LoopStages runs the same loop stage by stage with a clock read between
// stages to give the per-stage split (the clock reads add ~0.1 µs per step, so its total is a
// little above BM_LoopEvaluation's); it checks it reproduces the Experiment's result bit for bit.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "animat/engine/body.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/neural/analysis.hpp"
#include "animat/neural/cpg.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/locomotion.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/wiring.hpp"

namespace {
using namespace animat;
using Clock = std::chrono::steady_clock;

// The bench binary is not told the source tree, so the scene is found from this file's path
// (CMake compiles it by absolute path); ANIMAT_LOOP_SCENE overrides.
std::filesystem::path scene_file() {
  if (const char* s = std::getenv("ANIMAT_LOOP_SCENE")) return s;
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "scenes" /
         "lamprey_swim.toml";
}

// dt_s = 0: the scene's own step.
scenes::Scene lamprey_scene(engine::Backend backend, double dt_s = 0.0) {
  std::vector<std::string> overrides;
  if (dt_s > 0.0) overrides.push_back("simulation.dt_s=" + std::to_string(dt_s));
  scenes::Scene s = scenes::load_scene(scene_file(), overrides);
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

// The stages of Experiment::step/record, one by one, on components built as the Experiment
// builds them for this scene (no edge cells, no kick variations): sense, neural, actuate,
// mechanics, record (BurstAnalyzer every step, locomotion every sample). The drive plan is
// constant, so, as in the Experiment, it is applied once before the loop.
enum Stage { kSense, kNeural, kActuate, kMechanics, kRecord, kStages };
constexpr std::array<const char*, kStages> kStageNames = {"sense_us", "neural_us", "actuate_us",
                                                          "mechanics_us", "record_us"};

void BM_LoopStages(benchmark::State& state, engine::Backend backend) {
  const scenes::Scene scene = lamprey_scene(backend);
  if (scene.wiring.edge_cells_at_joints) {
    state.SkipWithError("BM_LoopStages replicates the Experiment for scenes without edge cells only");
    return;
  }
  // The reference result to reproduce.
  double expected_speed = 0.0;
  {
    scenes::Experiment exp(scene);
    expected_speed = exp.run(nullptr).locomotion.value().speed_m_s;
  }
  std::array<double, kStages> stage_s{};
  long long steps_total = 0;
  double sim_s = 0.0, wall_s = 0.0;
  const double dt = scene.simulation.dt_s;
  for (auto _ : state) {
    const auto w0 = Clock::now();
    const neural::Cpg cpg = neural::build_cpg(scene.cpg);
    neural::NetworkState ns = cpg.network().initial_state();
    neural::BurstAnalyzer analyzer(cpg.segments(), scene.analysis);
    scenes::LocomotionTracker locomotion(scene.analysis.settle_s);
    const engine::Body body = engine::build_body(scene.body);
    auto mech = engine::make_mechanics(scene.backend, body, scene.medium, {}, scene.mechanics);
    scenes::BodyWiring wiring(cpg, body, scene.wiring);
    engine::Actuation act = engine::Actuation::zero(body);
    const int n = cpg.segments();
    std::vector<int> mn_units(2 * static_cast<std::size_t>(n));
    for (int s = 0; s < n; ++s) {
      mn_units[2 * static_cast<std::size_t>(s)] = cpg.mn(s, neural::Side::Left);
      mn_units[2 * static_cast<std::size_t>(s) + 1] = cpg.mn(s, neural::Side::Right);
    }
    std::vector<double> mn_values(mn_units.size());
    cpg.apply_drive(scene.drive, ns);
    if (scene.initial.kick_left > 0.0) cpg.kick_left(ns, scene.initial.kick_left);
    const long long total = std::llround(scene.simulation.duration_s / dt);
    const long long per_sample = std::max(1LL, std::llround(scene.simulation.sample_interval_s / dt));
    auto record = [&](long long step) {
      const double t = static_cast<double>(step) * dt;
      for (std::size_t i = 0; i < mn_units.size(); ++i) mn_values[i] = ns.output[static_cast<std::size_t>(mn_units[i])];
      analyzer.add_sample(t, mn_values.data());
      if (step % per_sample == 0) locomotion.add_sample(t, *mech);
    };
    record(0);
    long long step = 0;
    bool ok = true;
    Clock::time_point t = Clock::now();
    auto lap = [&](Stage s) {
      const Clock::time_point now = Clock::now();
      stage_s[s] += std::chrono::duration<double>(now - t).count();
      t = now;
    };
    while (ok && step < total) {
      wiring.sense(*mech, ns);
      lap(kSense);
      cpg.network().step(ns, dt);
      ++step;
      lap(kNeural);
      wiring.actuate(ns, *mech, act);
      lap(kActuate);
      ok = mech->step(act, dt);
      lap(kMechanics);
      if (ok) record(step);
      lap(kRecord);
    }
    const auto m = analyzer.finish();
    const auto loc = locomotion.finish();
    wall_s += std::chrono::duration<double>(Clock::now() - w0).count();
    benchmark::DoNotOptimize(m);
    if (!ok || !loc || loc->speed_m_s != expected_speed) {
      state.SkipWithError("the stage-by-stage loop does not reproduce the Experiment's speed");
      return;
    }
    steps_total += step;
    sim_s = static_cast<double>(step) * dt;
  }
  for (int s = 0; s < kStages; ++s)
    state.counters[kStageNames[static_cast<std::size_t>(s)]] = 1e6 * stage_s[static_cast<std::size_t>(s)] / static_cast<double>(steps_total);
  set_rates(state, sim_s, steps_total / static_cast<long long>(state.iterations()), wall_s);
}

}  // namespace

BENCHMARK_CAPTURE(BM_LoopEvaluation, ode, engine::Backend::Ode, 0.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopEvaluation, reference, engine::Backend::Reference, 0.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopEvaluation, ode_dt_0_5ms, engine::Backend::Ode, 0.0005)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopEvaluation, reference_dt_0_5ms, engine::Backend::Reference, 0.0005)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopStages, ode, engine::Backend::Ode)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopStages, reference, engine::Backend::Reference)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopSetup, ode, engine::Backend::Ode)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoopSetup, reference, engine::Backend::Reference)->Unit(benchmark::kMillisecond);
