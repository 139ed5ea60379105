#pragma once
// The salamander's controller (docs/architecture.md, "The controller seam"): the swimming CPG and
// the walking CPG in one neural network (neural::SalamanderCpg), wired to the salamander body:
// trunk joint j reads the MNs of its chain segment (BodyWiring, as the lamprey), each limb joint
// its flexor and extensor MN. The stance rule (engine::limb_stance: flexor > extensor) then
// decides, from those two MNs, when the foot is pinned.
#include <memory>
#include <span>
#include <vector>

#include "animat/engine/body.hpp"
#include "animat/neural/walking.hpp"
#include "animat/scenes/controller.hpp"
#include "animat/scenes/wiring.hpp"

namespace animat::scenes {

// The walking CPG as a scene gives it (keys walking.*).
struct WalkingSceneParams {
  // Trunk joints 0 .. anterior_joints − 1 (0-based) are the anterior (girdle) region the anterior
  // oscillator drives; the rest, to the tail, the posterior region. The paper does not say where
  // the split lies; 4 (joints 0-3, from the forelimb joint to the hindlimb joint) is our choice.
  int anterior_joints = 4;
  // ξ+ given at t = 0 to the left EIN, CIN and LIN of the anterior oscillator (the paper's
  // asymmetric initial state for walking), dimensionless; 0 = none.
  double kick_left = 1.0;
  // The evolved connections; by default the hand-picked controller below.
  std::vector<neural::WalkingConnection> connections = hand_picked_walking_connections();

  // A walking controller chosen by hand (not evolved) so that the salamander scenes step before
  // any evolution (docs/model-neural.md, "The walking CPG"): each oscillator's EIN excites its
  // girdle's ipsilateral flexor and contralateral extensor (so a foot is on the ground while the
  // EINs of its side fire, and left and right alternate) and the ipsilateral trunk MNs of its
  // region, its CIN inhibits the contralateral trunk MNs; the brainstem gives the flexors a tonic
  // bias; the anterior and posterior EINs excite each other's contralateral EIN, so fore and hind
  // oscillate in antiphase (a trot).
  static std::vector<neural::WalkingConnection> hand_picked_walking_connections();
};

// The brainstem plan of a salamander scene: the two pathways, the limb hold, and an optional
// switch to a second plan during the run (walk, then swim).
struct SalamanderDriveParams {
  double walking = 0.0;            // drive.walking, dimensionless
  double walking_asymmetry = 0.0;  // drive.walking_asymmetry: + left, − right, dimensionless; kept after a switch
  double limb_flexor = 0.0;        // drive.limb_flexor: ξ+ input to every limb flexor MN, dimensionless
  bool walking_silent = false;  // drive.walking_silent: the walking oscillators held silent (neural::SalamanderDrive)
  double switch_time_s = 0.0;   // s; > 0: from this time the after_* levels apply; 0: no switch
  double after_global = 0.0;    // drive.after_switch.global (the swimming pathway's drive.global)
  double after_walking = 0.0;   // drive.after_switch.walking
  double after_limb_flexor = 0.0;     // drive.after_switch.limb_flexor
  bool after_walking_silent = false;  // drive.after_switch.walking_silent
};

class SalamanderController final : public Controller {
 public:
  // swim_kick_left: Cpg::kick_left on the swimming chain (initial.kick_left), 0 = none.
  SalamanderController(neural::SalamanderCpg cpg, const neural::SalamanderDrive& before,
                       const neural::SalamanderDrive& after, double switch_time_s, double swim_kick_left,
                       double walk_kick_left);
  // Wires the trunk (BodyWiring) and the four limbs. Throws std::invalid_argument naming the key.
  void attach(const engine::Body& body, const WiringParams& wiring);

  const neural::SalamanderCpg& cpg() const { return cpg_; }
  // The chain's MN pairs, then one pair per limb in Body::limbs order: (flexor, extensor).
  int mn_pairs() const override { return cpg_.swimming().segments() + 4; }
  void mn_outputs(std::span<double> out) const override;
  const neural::Network* network() const override { return &cpg_.network(); }
  const neural::NetworkState* network_state() const override { return &state_; }
  neural::NetworkState* mutable_network_state() override { return &state_; }
  void sense(const engine::Mechanics& mechanics) override;
  void step(double t_s, double dt_s) override;
  void motor_output(std::span<double> m_left, std::span<double> m_right) const override;

 private:
  neural::SalamanderCpg cpg_;
  neural::NetworkState state_;
  neural::SalamanderDrive after_;
  double switch_time_s_ = 0.0;
  bool switched_ = false;
  std::unique_ptr<BodyWiring> wiring_;
  const engine::Body* body_ = nullptr;
  std::vector<int> mn_units_;  // [2·pair + 0/1] → unit index
};

// The trunk MN segments of the anterior and posterior regions (joints split at anterior_joints).
// Throws std::invalid_argument naming walking.anterior_joints.
std::pair<std::vector<int>, std::vector<int>> walking_regions(const WiringParams& wiring, int trunk_joints,
                                                              int segments, int anterior_joints);

}  // namespace animat::scenes
