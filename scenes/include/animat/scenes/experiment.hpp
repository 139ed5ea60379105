#pragma once
// One evaluation of a scene: builds the models once (controller, body), owns the per-evaluation
// state, and runs the fixed-step loop: each step is the stages of loop.hpp (sense, neural,
// actuate, mechanics; the body stages in a closed loop only), then record: every step into the
// BurstAnalyzer, every sample_interval into the trace and the locomotion metrics.
// A diverged mechanics step ends the run early with the reason; that is a result, not an error.
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "animat/engine/body.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/neural/analysis.hpp"
#include "animat/scenes/controller.hpp"
#include "animat/scenes/gait.hpp"
#include "animat/scenes/locomotion.hpp"
#include "animat/scenes/loop.hpp"
#include "animat/scenes/salamander.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/trace.hpp"

namespace animat::scenes {

struct ExperimentResult {
  neural::OscillationMetrics oscillation;       // from the MN outputs of every step after analysis.settle_s
  std::optional<LocomotionMetrics> locomotion;  // closed loop only, and only if it got past settle_s
  bool diverged = false;                        // the mechanics blew up (NaN or runaway speed)
  std::string divergence_reason;                // the engine's reason, with the time
  long long steps = 0;                          // steps taken
  long long samples = 0;                        // trace rows written (0 without a trace)
  double simulated_s = 0.0;                     // s
  // Salamander controller only: the gait over [settle_s, end] (stance flags at the sample interval).
  std::optional<GaitMetrics> gait;
};

class Experiment {
 public:
  // Builds the controller the scene asks for (make_controller) and, for a closed-loop scene, the
  // body and its mechanics; throws SceneError (naming the scene) if they cannot be built.
  explicit Experiment(Scene scene);
  // The same with a controller of the caller's (a GA genome's, a prescribed wave): `make` is
  // called once with the scene and the body (null for a neural-only scene).
  using ControllerFactory = std::function<std::unique_ptr<Controller>(const Scene&, const engine::Body*)>;
  Experiment(Scene scene, const ControllerFactory& make);
  // The controller's wiring refers to the body it was built with, so an Experiment stays put.
  Experiment(const Experiment&) = delete;
  Experiment& operator=(const Experiment&) = delete;
  ~Experiment();

  const Scene& scene() const { return scene_; }
  const Controller& controller() const { return *controller_; }
  // The controller's network state for writing its inputs between steps (drive, external), or
  // null for a controller without a network (Controller::mutable_network_state).
  neural::NetworkState* network_inputs() { return controller_->mutable_network_state(); }
  bool closed_loop() const { return plant_ != nullptr; }
  const engine::Mechanics* mechanics() const { return plant_ ? plant_->mechanics.get() : nullptr; }
  engine::Mechanics* mechanics() { return plant_ ? plant_->mechanics.get() : nullptr; }

  long long total_steps() const { return total_steps_; }            // round(duration_s / dt_s)
  long long steps_per_sample() const { return steps_per_sample_; }  // round(sample_interval_s / dt_s)
  long long step_index() const { return step_; }
  double time_s() const;  // step_index · dt_s

  // The trace.csv layout: t_s, mn_left_SSS/mn_right_SSS per segment, and for a closed loop the
  // link poses, trunk joint angles and limb stance flags (docs/trace-format.md).
  std::vector<std::string> trace_columns() const;
  TraceHeader trace_header() const;
  // Fills `row` (resized to trace_columns().size()) with the current sample.
  void sample(std::vector<double>& row) const;

  // Advances one dt through the loop stages (not the record stage). Returns false if the
  // mechanics diverged in this step (the state is then that of the failing step). `observer`
  // (may be null) is told after each stage.
  bool step(StageObserver* observer = nullptr);

  // A motor command of the caller's (MN output per Body joint, left and right; limb joints:
  // flexor, extensor) that replaces the controller's in the actuate stage of every step from now
  // on, until cleared: the body is driven, the network still runs and is recorded. Closed loop
  // only. Throws std::invalid_argument for a neural-only scene, a wrong size or a value outside
  // [0, 1] (an MN output).
  void override_motor(std::span<const double> m_left, std::span<const double> m_right);
  void clear_motor_override() { motor_override_ = false; }
  bool motor_overridden() const { return motor_override_; }
  // The motor command and actuation of the last step (closed loop only).
  const Plant* plant() const { return plant_.get(); }

  // The run loop in pieces, so that two experiments can be stepped in lockstep (animat compare):
  // start() records t = 0; advance() steps once and records; it returns false when the run is
  // over (duration reached or diverged) and does nothing then. result() is the analysis so far.
  void start(TraceWriter* trace = nullptr);
  bool advance(TraceWriter* trace = nullptr, StageObserver* observer = nullptr);
  ExperimentResult result() const;

  // start, advance to the end, result.
  ExperimentResult run(TraceWriter* trace = nullptr);

 private:
  void record(TraceWriter* trace);
  void record_gait();
  Scene scene_;
  std::unique_ptr<Plant> plant_;  // closed loop only; built before the controller, which wires to it
  std::unique_ptr<Controller> controller_;
  neural::BurstAnalyzer analyzer_;
  LocomotionTracker locomotion_;
  std::vector<double> mn_values_;                     // scratch: MN outputs in the analyzer's channel order
  std::vector<double> row_;                           // scratch: one trace row
  const SalamanderController* salamander_ = nullptr;  // the controller, when it is the salamander's
  GaitSamples gait_;                                  // salamander only: samples after settle_s
  size_t column_count_ = 0;
  long long total_steps_ = 0;
  long long steps_per_sample_ = 1;
  long long step_ = 0;
  long long steps_taken_ = 0;
  long long samples_ = 0;
  bool started_ = false;
  bool diverged_ = false;
  bool motor_override_ = false;
  std::vector<double> override_left_, override_right_;
};

}  // namespace animat::scenes
