#pragma once
// The controller seam: whatever turns the body's state into MN outputs, one per muscle. The
// Experiment, the stage benchmark and the GA's evaluator hold a Controller and call it through
// the loop stages (loop.hpp); none of them knows which controller it is. Three shapes fit:
//  - LampreyController (here): Ekeberg's swimming CPG (neural::Cpg) plus its BodyWiring.
//  - the salamander's CPG (docs/architecture.md, "The controller seam"): the swimming CPG plus two
//    walking oscillators in one neural::Network, its own drive pathway, and a wiring whose limb
//    joints read flexor/extensor MN units instead of none.
//  - a prescribed travelling wave (engine::TravellingWave): no network; step() advances its clock
//    and motor_output() evaluates the wave.
// A controller owns its per-run state (model and state apart): build one per evaluation.
#include <memory>
#include <span>

#include "animat/engine/body.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/neural/cpg.hpp"
#include "animat/neural/network.hpp"
#include "animat/scenes/wiring.hpp"

namespace animat::scenes {

struct Scene;

class Controller {
 public:
  virtual ~Controller() = default;
  Controller() = default;
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // The recorded MN channels (trace columns mn_left_SSS/mn_right_SSS, burst analysis): pairs of
  // left/right outputs, one pair per segment of a CPG.
  virtual int mn_pairs() const = 0;
  // out.size() == 2·mn_pairs(): [2·pair] left, [2·pair + 1] right, current values.
  virtual void mn_outputs(std::span<double> out) const = 0;
  // The neural network and its state, or nullptr for a controller without one.
  virtual const neural::Network* network() const { return nullptr; }
  virtual const neural::NetworkState* network_state() const { return nullptr; }
  // The same state for writing its inputs between steps (NetworkState::drive, ::external): a
  // caller's own brainstem (the Python module's Experiment). The controller's step() keeps what is
  // written, except where its own plan changes (the salamander's drive switch re-applies its plan).
  virtual neural::NetworkState* mutable_network_state() { return nullptr; }
  int unit_count() const { return network() ? network()->unit_count() : 0; }

  // Stage "sense": the body's state at the start of the step into the controller's inputs
  // (edge-cell stretch). Called only in a closed loop.
  virtual void sense(const engine::Mechanics& mechanics) = 0;
  // Stage "neural": advances the controller from t_s to t_s + dt_s. A drive plan that changes
  // during a run is applied here, from t_s.
  virtual void step(double t_s, double dt_s) = 0;
  // Stage "actuate", first half: the motor command of every Body joint (trunk joints: left/right
  // MN; limb joints: flexor/extensor MN; Body::joints order), from the current state. The muscle
  // model turns it into torques and stance (engine::muscle_actuation). Called only in a closed
  // loop, with spans of Body::joint_count().
  virtual void motor_output(std::span<double> m_left, std::span<double> m_right) const = 0;
};

// Ekeberg's lamprey CPG driving the trunk (limbs, if any, get no neural source: passive).
class LampreyController final : public Controller {
 public:
  // Takes the built network, applies the (constant) drive plan once and the initial kick
  // (kick_left > 0: InitialParams). Throws std::invalid_argument naming the drive field.
  LampreyController(neural::Cpg cpg, const neural::Drive& drive, double kick_left);
  // Closed loop: wires joint j to the MNs of its segment (BodyWiring). Required before sense()
  // and motor_output(); throws std::invalid_argument naming the wiring key.
  void attach(const engine::Body& body, const WiringParams& wiring);

  const neural::Cpg& cpg() const { return cpg_; }
  const BodyWiring* wiring() const { return wiring_.get(); }

  int mn_pairs() const override { return cpg_.segments(); }
  void mn_outputs(std::span<double> out) const override;
  const neural::Network* network() const override { return &cpg_.network(); }
  const neural::NetworkState* network_state() const override { return &state_; }
  neural::NetworkState* mutable_network_state() override { return &state_; }
  void sense(const engine::Mechanics& mechanics) override;
  void step(double t_s, double dt_s) override;
  void motor_output(std::span<double> m_left, std::span<double> m_right) const override;

 private:
  neural::Cpg cpg_;
  neural::NetworkState state_;
  std::unique_ptr<BodyWiring> wiring_;
};

// The MN outputs of a CPG's chain as mn_outputs() gives them: [2·segment] left, [2·segment + 1]
// right (out.size() ≥ 2·segments).
void interleave_mn_outputs(const neural::Cpg& cpg, const neural::NetworkState& state, std::span<double> out);

// The controller a scene asks for (controller.kind: the lamprey CPG, or the salamander's
// swimming + walking CPG, SalamanderController in salamander.hpp). `body` is null for a neural-only scene. Throws
// std::invalid_argument naming the field, after "the network cannot be built: " or "the body cannot be built: ".
std::unique_ptr<Controller> make_controller(const Scene& scene, const engine::Body* body);

}  // namespace animat::scenes
