#pragma once
// One evaluation of a scene: builds the models once (network, body), owns the per-evaluation
// state, and runs the fixed-step loop of DESIGN.md. Each step is a short list of named stages:
//   1. sense    : joint angles → edge-cell stretch      (neural only: no body, stretch stays 0)
//   2. drive    : brainstem drive plan → unit inputs
//   3. neural   : Network::step(dt)
//   4. actuate  : MN outputs → muscle torques, stance flags
//   5. mechanics: Mechanics::step(actuation, dt)
//   6. record   : every step into the BurstAnalyzer; every sample_interval into the trace and the
//                 locomotion metrics
// A diverged mechanics step ends the run early with the reason; that is a result, not an error.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "animat/engine/body.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/neural/analysis.hpp"
#include "animat/neural/cpg.hpp"
#include "animat/scenes/locomotion.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/trace.hpp"
#include "animat/scenes/wiring.hpp"

namespace animat::scenes {

struct ExperimentResult {
  neural::OscillationMetrics oscillation;         // from the MN outputs of every step after analysis.settle_s
  std::optional<LocomotionMetrics> locomotion;    // closed loop only, and only if it got past settle_s
  bool diverged = false;                          // the mechanics blew up (NaN or runaway speed)
  std::string divergence_reason;                  // the engine's reason, with the time
  long long steps = 0;                            // steps taken
  long long samples = 0;                          // trace rows written (0 without a trace)
  double simulated_s = 0.0;                       // s
};

class Experiment {
 public:
  // Builds the network (and the body and mechanics of a closed-loop scene); throws SceneError
  // (naming the scene) if the parameters cannot be built.
  explicit Experiment(Scene scene);
  // The wiring refers to the network and body it was built with, so an Experiment stays put.
  Experiment(const Experiment&) = delete;
  Experiment& operator=(const Experiment&) = delete;
  ~Experiment();

  const Scene& scene() const { return scene_; }
  const neural::Cpg& cpg() const { return cpg_; }
  const neural::NetworkState& neural_state() const { return state_; }
  bool closed_loop() const { return mechanics_ != nullptr; }
  const engine::Mechanics* mechanics() const { return mechanics_.get(); }
  const BodyWiring* wiring() const { return wiring_.get(); }

  long long total_steps() const { return total_steps_; }          // round(duration_s / dt_s)
  long long steps_per_sample() const { return steps_per_sample_; } // round(sample_interval_s / dt_s)
  long long step_index() const { return step_; }
  double time_s() const;                                            // step_index · dt_s

  // The trace.csv layout: t_s, mn_left_SSS/mn_right_SSS per segment, and for a closed loop the
  // link poses, trunk joint angles and limb stance flags (docs/trace-format.md).
  std::vector<std::string> trace_columns() const;
  TraceHeader trace_header() const;
  // Fills `row` (resized to trace_columns().size()) with the current sample.
  void sample(std::vector<double>& row) const;

  // Advances one dt through stages 1-5 (not the record stage). Returns false if the mechanics
  // diverged in this step (the state is then that of the failing step).
  bool step();

  // The run loop in pieces, so that two experiments can be stepped in lockstep (animat compare):
  // start() records t = 0; advance() steps once and records; it returns false when the run is
  // over (duration reached or diverged) and does nothing then. result() is the analysis so far.
  void start(TraceWriter* trace = nullptr);
  bool advance(TraceWriter* trace = nullptr);
  ExperimentResult result() const;

  // start, advance to the end, result.
  ExperimentResult run(TraceWriter* trace = nullptr);

 private:
  void record(TraceWriter* trace);
  Scene scene_;
  neural::Cpg cpg_;
  neural::NetworkState state_;
  neural::BurstAnalyzer analyzer_;
  std::unique_ptr<engine::Body> body_;
  std::unique_ptr<engine::Mechanics> mechanics_;
  std::unique_ptr<BodyWiring> wiring_;
  engine::Actuation actuation_;
  LocomotionTracker locomotion_;
  std::vector<int> mn_units_;        // [2*segment + side] → unit index
  std::vector<double> mn_values_;    // scratch: MN outputs in the analyzer's channel order
  std::vector<double> row_;          // scratch: one trace row
  size_t column_count_ = 0;
  long long total_steps_ = 0;
  long long steps_per_sample_ = 1;
  long long step_ = 0;
  long long steps_taken_ = 0;
  long long samples_ = 0;
  bool started_ = false;
  bool diverged_ = false;
};

}  // namespace animat::scenes
