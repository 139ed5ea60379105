#pragma once
// One evaluation of a scene: builds the model once, owns the per-evaluation state, and runs the
// fixed-step loop of DESIGN.md. Each step is a short list of named stages; a neural-only scene
// uses two of them, the closed loop fills in the others (sensors, actuation, mechanics):
//   1. sense    : joint angles → edge-cell stretch      (neural only: no body, stretch stays 0)
//   2. drive    : brainstem drive plan → unit inputs
//   3. neural   : Network::step(dt)
//   4. actuate  : MN outputs → muscle torques, feet     (neural only: nothing)
//   5. mechanics: Mechanics::step                        (neural only: nothing)
//   6. record   : every step into the BurstAnalyzer, every sample_interval into the trace
#include <memory>
#include <string>
#include <vector>

#include "animat/neural/analysis.hpp"
#include "animat/neural/cpg.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/trace_writer.hpp"

namespace animat::scenes {

struct ExperimentResult {
  neural::OscillationMetrics oscillation;  // from the MN outputs of every step after analysis.settle_s
  long long steps = 0;                     // steps taken
  long long samples = 0;                   // trace rows written (0 without a trace)
  double simulated_s = 0.0;                // s
};

class Experiment {
 public:
  // Builds the network; throws SceneError (naming the scene) if the parameters cannot be built.
  explicit Experiment(Scene scene);

  const Scene& scene() const { return scene_; }
  const neural::Cpg& cpg() const { return cpg_; }
  const neural::NetworkState& neural_state() const { return state_; }

  long long total_steps() const { return total_steps_; }          // round(duration_s / dt_s)
  long long steps_per_sample() const { return steps_per_sample_; } // round(sample_interval_s / dt_s)
  long long step_index() const { return step_; }
  double time_s() const;                                            // step_index · dt_s

  // The trace.csv layout of this experiment: t_s, then mn_left_SSS, mn_right_SSS per segment.
  std::vector<std::string> trace_columns() const;
  TraceHeader trace_header() const;
  // Fills `row` (resized to trace_columns().size()) with the current sample.
  void sample(std::vector<double>& row) const;

  // Advances one dt through the stages above (not the record stage).
  void step();

  // From the current state to total_steps(): steps, feeds the analyzer every step and writes a
  // trace row at t = 0 and every steps_per_sample() steps into `trace` (if given; the caller
  // commits it). Returns the analysis.
  ExperimentResult run(TraceWriter* trace = nullptr);

 private:
  void analyse();
  Scene scene_;
  neural::Cpg cpg_;
  neural::NetworkState state_;
  neural::BurstAnalyzer analyzer_;
  std::vector<int> mn_units_;        // [2*segment + side] → unit index
  std::vector<double> mn_values_;    // scratch: MN outputs in the analyzer's channel order
  long long total_steps_ = 0;
  long long steps_per_sample_ = 1;
  long long step_ = 0;
};

}  // namespace animat::scenes
