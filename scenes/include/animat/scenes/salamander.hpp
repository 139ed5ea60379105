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
#include "animat/scenes/scene.hpp"
#include "animat/scenes/wiring.hpp"

namespace animat::scenes {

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
