// One step of the 100-segment Ekeberg chain with an edge-cell pair at each of the 9 trunk joints
// (818 units), optimised Network::step against the plain reference in the same binary.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "animat/neural/cpg.hpp"
#include "reference_network.hpp"

namespace {

using namespace animat::neural;

constexpr double kDt = 0.0005;  // s, numerics [I]

// The closed loop's layout: EC sites at segments 10·j − 1 for joints j = 1..9. By default each
// site reaches every segmental type ipsi- and contralaterally (the GA's full set of 8, so the
// benchmark does not flatter the edge cells); `connections` = 4 keeps the recalled biology
// (paper §3.3: SR-E excite ipsilateral EIN and MN, SR-I inhibit contralateral CIN and LIN),
// 0 leaves the edge cells unconnected.
CpgParams bench_params(int connections) {
  CpgParams p;
  for (int j = 1; j <= 9; ++j) p.edge_cell_segments.push_back(10 * j - 1);
  const std::vector<EdgeCellConnection> all = {
      {UnitType::EIN, false, 0.5, 5, 5}, {UnitType::MN, false, 0.8, 5, 5},  {UnitType::CIN, true, -0.6, 5, 5},
      {UnitType::LIN, true, -0.4, 5, 5}, {UnitType::CIN, false, 0.3, 5, 5}, {UnitType::LIN, false, 0.3, 5, 5},
      {UnitType::EIN, true, -0.3, 5, 5}, {UnitType::MN, true, -0.3, 5, 5},
  };
  p.edge_cell_connections.assign(all.begin(), all.begin() + connections);
  return p;
}

struct Setup {
  Cpg cpg;
  NetworkState state;
  explicit Setup(int connections = 8) : cpg(build_cpg(bench_params(connections))) {
    state = cpg.network().initial_state();
    cpg.apply_drive({0.4, 0.3, 5, 0.0}, state);
    cpg.kick_left(state);
    // Settle into the travelling wave (numerics: ≥ 2 s) with the edge cells stretched half the
    // time, as a bending body would.
    for (int n = 0; n < 8000; ++n) {
      if (n % 20 == 0) stretch(n);
      cpg.network().step(state, kDt);
    }
  }
  void stretch(int n) {
    for (int site = 0; site < cpg.edge_cell_sites(); ++site) {
      const double e = 0.004 * std::sin(2.0 * M_PI * 3.8 * n * kDt - 0.3 * site);
      cpg.set_stretch(site, Side::Left, e, state);
      cpg.set_stretch(site, Side::Right, -e, state);
    }
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

Setup& setup_with(int connections) {
  static Setup s4(4), s0(0);
  return connections == 4 ? s4 : (connections == 0 ? s0 : setup());
}

void set_common_counters(benchmark::State& st) {
  st.counters["units"] = static_cast<double>(setup().cpg.network().unit_count());
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()));
}

void BM_NeuralStep_Optimised(benchmark::State& st) {
  Setup& s = setup();
  NetworkState state = s.state;
  for (auto _ : st) {
    s.cpg.network().step(state, kDt);
    benchmark::DoNotOptimize(state.output.data());
  }
  set_common_counters(st);
  st.SetLabel(std::string(update_kernel_name()));
}
BENCHMARK(BM_NeuralStep_Optimised);

void BM_NeuralStep_Reference(benchmark::State& st) {
  Setup& s = setup();
  NetworkState state = s.state;
  animat::test::ReferenceNetwork plain(s.cpg.network());
  for (auto _ : st) {
    plain.step(state, kDt);
    benchmark::DoNotOptimize(state.output.data());
  }
  set_common_counters(st);
  st.counters["synapses"] = static_cast<double>(plain.synapse_count());
}
BENCHMARK(BM_NeuralStep_Reference);

// Both in alternation, on the same trajectory; counters: ns per step of each and their ratio.
void BM_NeuralStep_Ratio(benchmark::State& st) {
  Setup& s = setup();
  NetworkState a = s.state, b = s.state;
  animat::test::ReferenceNetwork plain(s.cpg.network());
  using clock = std::chrono::steady_clock;
  double opt_s = 0.0, ref_s = 0.0;
  long opt_n = 0, ref_n = 0;
  for (auto _ : st) {
    const auto t0 = clock::now();
    for (int k = 0; k < 200; ++k) s.cpg.network().step(a, kDt);
    const auto t1 = clock::now();
    for (int k = 0; k < 20; ++k) plain.step(b, kDt);
    const auto t2 = clock::now();
    benchmark::DoNotOptimize(a.output.data());
    benchmark::DoNotOptimize(b.output.data());
    opt_s += std::chrono::duration<double>(t1 - t0).count();
    ref_s += std::chrono::duration<double>(t2 - t1).count();
    opt_n += 200;
    ref_n += 20;
  }
  const double opt_ns = 1e9 * opt_s / static_cast<double>(opt_n);
  const double ref_ns = 1e9 * ref_s / static_cast<double>(ref_n);
  st.counters["optimised_ns"] = opt_ns;
  st.counters["reference_ns"] = ref_ns;
  st.counters["ratio"] = ref_ns / opt_ns;
  st.SetLabel(std::string(update_kernel_name()));
}
BENCHMARK(BM_NeuralStep_Ratio);

// The same step with fewer edge-cell connections (argument: 4 or 0).
void BM_NeuralStep_EdgeCellConnections(benchmark::State& st) {
  Setup& s = setup_with(static_cast<int>(st.range(0)));
  NetworkState state = s.state;
  for (auto _ : st) {
    s.cpg.network().step(state, kDt);
    benchmark::DoNotOptimize(state.output.data());
  }
  st.counters["units"] = static_cast<double>(s.cpg.network().unit_count());
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()));
}
BENCHMARK(BM_NeuralStep_EdgeCellConnections)->Arg(4)->Arg(0);

// The optimised step with each update kernel the CPU offers (all give the same bits).
void BM_NeuralStep_Kernel(benchmark::State& st) {
  const auto kernels = available_update_kernels();
  const std::string_view best = update_kernel_name();
  const std::string_view kernel = kernels[static_cast<std::size_t>(st.range(0)) % kernels.size()];
  force_update_kernel(kernel);
  Setup& s = setup();
  NetworkState state = s.state;
  for (auto _ : st) {
    s.cpg.network().step(state, kDt);
    benchmark::DoNotOptimize(state.output.data());
  }
  force_update_kernel(best);
  set_common_counters(st);
  st.SetLabel(std::string(kernel));
}
BENCHMARK(BM_NeuralStep_Kernel)->DenseRange(0, 2);

}  // namespace
