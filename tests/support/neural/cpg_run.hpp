#pragma once
// Runs an Ekeberg CPG on its own (no body) and analyses its MN outputs: the shared driver of the
// neural behaviour tests. Header-only, no state beyond the call.
#include <vector>

#include "animat/neural/analysis.hpp"
#include "animat/neural/cpg.hpp"

namespace animat::test {

struct CpgRun {
  double duration_s = 8.0;  // s
  double dt_s = 0.0005;     // s, numerics [I]
  int sample_every = 1;     // steps between the samples given to the analysis
  neural::Drive drive;
  neural::AnalysisParams analysis;
};

inline neural::OscillationMetrics run_cpg(const neural::Cpg& cpg, const CpgRun& run) {
  const neural::Network& net = cpg.network();
  neural::NetworkState state = net.initial_state();
  cpg.apply_drive(run.drive, state);
  cpg.kick_left(state);
  neural::BurstAnalyzer analyzer(cpg.segments(), run.analysis);
  std::vector<double> sample(static_cast<std::size_t>(2 * cpg.segments()));
  const long steps = static_cast<long>(run.duration_s / run.dt_s + 0.5);
  for (long k = 1; k <= steps; ++k) {
    net.step(state, run.dt_s);
    if (k % run.sample_every != 0) continue;
    for (int s = 0; s < cpg.segments(); ++s) {
      sample[2 * s] = state.output[cpg.mn(s, neural::Side::Left)];
      sample[2 * s + 1] = state.output[cpg.mn(s, neural::Side::Right)];
    }
    analyzer.add_sample(static_cast<double>(k) * run.dt_s, sample.data());
  }
  return analyzer.finish();
}

}  // namespace animat::test
