#include "animat/scenes/wiring.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace animat::scenes {

BodyWiring::BodyWiring(const neural::Cpg& cpg, const engine::Body& body, const WiringParams& params)
    : cpg_(&cpg), body_(&body), edge_cells_(params.edge_cells_at_joints) {
  const int trunk_joints = body.trunk_joint_count;
  joint_segments_ = scenes::joint_segments(params, trunk_joints, cpg.segments());
  if (edge_cells_ && cpg.edge_cell_sites() != trunk_joints) {
    throw std::invalid_argument("neural.edge_cells: " + std::to_string(cpg.edge_cell_sites()) +
                                " edge-cell sites for " + std::to_string(trunk_joints) + " trunk joints");
  }
  half_width_m_.resize(trunk_joints);
  for (int j = 0; j < trunk_joints; ++j) {
    const auto& joint = body.joints[j];
    half_width_m_[j] = 0.25 * (body.links[joint.link_a].width_m + body.links[joint.link_b].width_m);
  }
  mn_left_.assign(body.joint_count(), -1);
  mn_right_.assign(body.joint_count(), -1);
  for (int j = 0; j < trunk_joints; ++j) {
    mn_left_[j] = cpg.mn(joint_segments_[j], neural::Side::Left);
    mn_right_[j] = cpg.mn(joint_segments_[j], neural::Side::Right);
  }
}

void BodyWiring::sense(const engine::Mechanics& mechanics, neural::NetworkState& state) const {
  if (!edge_cells_) return;
  for (int j = 0; j < body_->trunk_joint_count; ++j) {
    const double stretch = half_width_m_[j] * mechanics.joint_angle(j);
    cpg_->set_stretch(j, neural::Side::Right, std::max(0.0, stretch), state);
    cpg_->set_stretch(j, neural::Side::Left, std::max(0.0, -stretch), state);
  }
}

void BodyWiring::motor_output(const neural::NetworkState& state, std::span<double> m_left,
                              std::span<double> m_right) const {
  for (int j = 0; j < body_->joint_count(); ++j) {
    m_left[j] = mn_left_[j] >= 0 ? state.output[mn_left_[j]] : 0.0;
    m_right[j] = mn_right_[j] >= 0 ? state.output[mn_right_[j]] : 0.0;
  }
}

}  // namespace animat::scenes
