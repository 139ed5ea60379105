// One mechanics step of the lamprey (water) on each backend and ODE planar scheme, and of the
// salamander (ground, feet pinned). The muscle stage runs inside the loop (a few flops per
// joint) from a precomputed period of travelling-wave MN outputs, so the body keeps swimming.
#include <benchmark/benchmark.h>

#include <vector>

#include "animat/engine/body.hpp"
#include "animat/engine/drivers.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/engine/muscle.hpp"

namespace {
using namespace animat::engine;

constexpr double kDt = 5e-4;  // s

struct Pattern {
  std::vector<std::vector<double>> left, right;
};

Pattern one_period(const Body& body, const TravellingWave& wave) {
  Pattern p;
  const int n = static_cast<int>(1.0 / (wave.frequency_hz * kDt));
  std::vector<double> l, r;
  for (int i = 0; i < n; ++i) {
    travelling_wave_outputs(body, wave, i * kDt, l, r);
    p.left.push_back(l);
    p.right.push_back(r);
  }
  return p;
}

void run_steps(benchmark::State& state, const Body& body, const Medium& medium, Backend backend,
               const MechanicsOptions& options, int pinned_limbs, const TravellingWave& wave) {
  auto m = make_mechanics(backend, body, medium, {}, options);
  const Pattern p = one_period(body, wave);
  Actuation a;
  std::size_t i = 0;
  for (auto _ : state) {
    muscle_actuation(body, p.left[i], p.right[i], *m, a);
    for (int k = 0; k < pinned_limbs; ++k) a.stance[static_cast<std::size_t>(k)] = 1;
    for (int k = pinned_limbs; k < body.limb_count(); ++k) a.stance[static_cast<std::size_t>(k)] = 0;
    if (!m->step(a, kDt)) state.SkipWithError(m->status().reason.c_str());
    if (++i == p.left.size()) i = 0;
  }
  state.counters["sim_s_per_s"] = benchmark::Counter(kDt, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_EngineLampreyStep(benchmark::State& state, Backend backend, OdePlanarScheme scheme) {
  const Body body = build_body(lamprey_body_params());
  MechanicsOptions opt;
  opt.ode_scheme = scheme;
  run_steps(state, body, water_medium(), backend, opt, 0, TravellingWave{});
}

void BM_EngineSalamanderStepPinned(benchmark::State& state, Backend backend, int pinned) {
  const Body body = build_body(salamander_body_params());
  Medium ground = ground_medium();
  TravellingWave wave;
  wave.limb_amplitude = 0.1;
  run_steps(state, body, ground, backend, MechanicsOptions{}, pinned, wave);
}
}  // namespace

BENCHMARK_CAPTURE(BM_EngineLampreyStep, ode_ball_projected, Backend::Ode, OdePlanarScheme::BallProjected);
BENCHMARK_CAPTURE(BM_EngineLampreyStep, ode_hinge_root_plane2d, Backend::Ode, OdePlanarScheme::HingeRootPlane2D);
BENCHMARK_CAPTURE(BM_EngineLampreyStep, ode_hinge_plane2d_each, Backend::Ode, OdePlanarScheme::HingePlane2DEach);
BENCHMARK_CAPTURE(BM_EngineLampreyStep, reference, Backend::Reference, OdePlanarScheme::BallProjected);
BENCHMARK_CAPTURE(BM_EngineSalamanderStepPinned, ode_2_feet, Backend::Ode, 2);
BENCHMARK_CAPTURE(BM_EngineSalamanderStepPinned, ode_4_feet, Backend::Ode, 4);
BENCHMARK_CAPTURE(BM_EngineSalamanderStepPinned, reference_2_feet, Backend::Reference, 2);
BENCHMARK_CAPTURE(BM_EngineSalamanderStepPinned, reference_4_feet, Backend::Reference, 4);
