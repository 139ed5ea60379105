#pragma once
// The wiring between the CPG and the body (paper §3.3, 2.6): which MNs drive which muscles, and
// how joint angles become edge-cell stretch. The only place that knows both neural and engine
// indexing; the LampreyController calls it twice per step (sense before the network step, the
// motor output after).
#include <span>
#include <vector>

#include "animat/engine/body.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/neural/cpg.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::scenes {

class BodyWiring {
 public:
  // `cpg` must have one edge-cell site per trunk joint when params.edge_cells_at_joints is set
  // (the Experiment builds it so). Throws std::invalid_argument on a mismatch.
  BodyWiring(const neural::Cpg& cpg, const engine::Body& body, const WiringParams& params);

  // Sensors: the elongation of each side of each trunk joint, e = (w/2)·|φ| on the convex side
  // (φ > 0 bends left, so the right side is stretched), into the edge cells (if any).
  void sense(const engine::Mechanics& mechanics, neural::NetworkState& state) const;

  // Motor command per Body joint: trunk joints from the MN outputs of their segments, limbs with
  // no neural source (the walking CPG arrives with the salamander) zero: passive spring-dampers
  // in swing. Spans of Body::joint_count().
  void motor_output(const neural::NetworkState& state, std::span<double> m_left, std::span<double> m_right) const;

  const std::vector<int>& joint_segments() const { return joint_segments_; }

 private:
  const neural::Cpg* cpg_;
  const engine::Body* body_;
  std::vector<int> joint_segments_;
  std::vector<double> half_width_m_;  // per trunk joint: half the mean width of its two links
  bool edge_cells_ = false;
  std::vector<int> mn_left_, mn_right_;  // per Body joint: unit index, −1 for no source
};

}  // namespace animat::scenes
