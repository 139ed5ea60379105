#include "animat/scenes/salamander.hpp"

#include <stdexcept>
#include <string>

namespace animat::scenes {

using neural::WalkingCell;
using neural::WalkingSegment;

std::pair<std::vector<int>, std::vector<int>> walking_regions(const WiringParams& wiring, int trunk_joints,
                                                              int segments, int anterior_joints) {
  if (anterior_joints < 1 || anterior_joints >= trunk_joints) {
    throw std::invalid_argument("walking.anterior_joints = " + std::to_string(anterior_joints) + ": must be in [1, " +
                                std::to_string(trunk_joints - 1) + "] (both regions need a trunk joint)");
  }
  const auto seg = joint_segments(wiring, trunk_joints, segments);
  std::pair<std::vector<int>, std::vector<int>> out;
  for (int j = 0; j < trunk_joints; ++j)
    (j < anterior_joints ? out.first : out.second).push_back(seg[static_cast<std::size_t>(j)]);
  return out;
}

SalamanderController::SalamanderController(neural::SalamanderCpg cpg, const neural::SalamanderDrive& before,
                                           const neural::SalamanderDrive& after, double switch_time_s,
                                           double swim_kick_left, double walk_kick_left)
    : cpg_(std::move(cpg)), state_(cpg_.network().initial_state()), after_(after), switch_time_s_(switch_time_s) {
  const int n = cpg_.swimming().segments();
  for (int s = 0; s < n; ++s) {
    mn_units_.push_back(cpg_.swimming().mn(s, neural::Side::Left));
    mn_units_.push_back(cpg_.swimming().mn(s, neural::Side::Right));
  }
  // Body::limbs order: fore-left, fore-right, hind-left, hind-right.
  for (WalkingSegment g : neural::kWalkingSegments) {
    for (neural::Side side : {neural::Side::Left, neural::Side::Right}) {
      mn_units_.push_back(cpg_.limb_mn(g, true, side));
      mn_units_.push_back(cpg_.limb_mn(g, false, side));
    }
  }
  cpg_.apply_drive(before, state_);
  if (swim_kick_left > 0.0) cpg_.swimming().kick_left(state_, swim_kick_left);
  if (walk_kick_left > 0.0) cpg_.kick_walking_left(state_, walk_kick_left);
}

void SalamanderController::attach(const engine::Body& body, const WiringParams& wiring) {
  if (body.limb_count() != 4)
    throw std::invalid_argument("controller.kind = \"salamander\" needs body.kind = \"salamander\" (four limbs)");
  // mn_units_ holds the limbs in this order (the constructor knows no body).
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& l = body.limbs[k];
    const bool fore = k < 2, left = k % 2 == 0;
    if ((l.girdle == engine::Girdle::Fore) != fore || (l.side == engine::Side::Left) != left)
      throw std::invalid_argument(
          "the salamander controller expects the limbs fore-left, fore-right, hind-left, hind-right");
  }
  wiring_ = std::make_unique<BodyWiring>(cpg_.swimming(), body, wiring);
  body_ = &body;
}

void SalamanderController::mn_outputs(std::span<double> out) const {
  interleave_mn_outputs(cpg_.swimming(), state_, out);
  const auto base = 2 * static_cast<std::size_t>(cpg_.swimming().segments());
  for (std::size_t i = base; i < mn_units_.size(); ++i) out[i] = state_.output[static_cast<std::size_t>(mn_units_[i])];
}

void SalamanderController::sense(const engine::Mechanics& mechanics) { wiring_->sense(mechanics, state_); }

void SalamanderController::step(double t_s, double dt_s) {
  if (switch_time_s_ > 0.0 && !switched_ && t_s >= switch_time_s_) {
    cpg_.apply_drive(after_, state_);
    switched_ = true;
  }
  cpg_.network().step(state_, dt_s);
}

void SalamanderController::motor_output(std::span<double> m_left, std::span<double> m_right) const {
  wiring_->motor_output(state_, m_left, m_right);
  const auto base = 2 * static_cast<std::size_t>(cpg_.swimming().segments());
  for (std::size_t k = 0; k < body_->limbs.size(); ++k) {
    const auto j = static_cast<std::size_t>(body_->limbs[k].joint);
    m_left[j] = state_.output[static_cast<std::size_t>(mn_units_[base + 2 * k])];
    m_right[j] = state_.output[static_cast<std::size_t>(mn_units_[base + 2 * k + 1])];
  }
}

}  // namespace animat::scenes
