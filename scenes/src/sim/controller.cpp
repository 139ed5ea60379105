#include "animat/scenes/controller.hpp"

#include <stdexcept>
#include <string>
#include <tuple>

#include "animat/scenes/salamander.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::scenes {
namespace {

// Edge cells placed at the joints are part of the network the scene asks for: their sites are
// the joints' MN segments.
neural::CpgParams network_params(const Scene& scene) {
  neural::CpgParams p = scene.cpg;
  if (scene.closed_loop() && scene.wiring.edge_cells_at_joints) {
    const int joints = scene.body.trunk.link_count - 1;
    p.edge_cell_segments = joint_segments(scene.wiring, joints, p.segments);
  }
  return p;
}

}  // namespace

void interleave_mn_outputs(const neural::Cpg& cpg, const neural::NetworkState& state, std::span<double> out) {
  // Each side's MNs are one block, segment s at its start + s: the pairs are two contiguous
  // arrays interleaved (a copy the compiler vectorises, not a gather through a unit list).
  const double* left = state.output.data() + cpg.mn(0, neural::Side::Left);
  const double* right = state.output.data() + cpg.mn(0, neural::Side::Right);
  const auto n = static_cast<std::size_t>(cpg.segments());
  for (std::size_t s = 0; s < n; ++s) {
    out[2 * s] = left[s];
    out[2 * s + 1] = right[s];
  }
}

LampreyController::LampreyController(neural::Cpg cpg, const neural::Drive& drive, double kick_left)
    : cpg_(std::move(cpg)), state_(cpg_.network().initial_state()) {
  // The drive plan is constant over a run: applied once, here, not per step.
  cpg_.apply_drive(drive, state_);
  if (kick_left > 0.0) cpg_.kick_left(state_, kick_left);
}

void LampreyController::attach(const engine::Body& body, const WiringParams& wiring) {
  wiring_ = std::make_unique<BodyWiring>(cpg_, body, wiring);
}

void LampreyController::mn_outputs(std::span<double> out) const { interleave_mn_outputs(cpg_, state_, out); }

void LampreyController::sense(const engine::Mechanics& mechanics) { wiring_->sense(mechanics, state_); }

void LampreyController::step(double /*t_s: the drive plan is constant*/, double dt_s) {
  cpg_.network().step(state_, dt_s);
}

void LampreyController::motor_output(std::span<double> m_left, std::span<double> m_right) const {
  wiring_->motor_output(state_, m_left, m_right);
}

namespace {

std::unique_ptr<Controller> make_salamander_controller(const Scene& scene, const engine::Body* body) {
  if (!body) throw std::invalid_argument("controller.kind = \"salamander\" needs a body (body.kind = \"salamander\")");
  auto cpg = [&] {
    try {
      neural::WalkingParams w = neural::WalkingParams::from_swimming(scene.cpg);
      w.connections = scene.walking.connections;
      std::tie(w.anterior_mn_segments, w.posterior_mn_segments) =
          walking_regions(scene.wiring, body->trunk_joint_count, scene.cpg.segments, scene.walking.anterior_joints);
      return neural::build_salamander_cpg(network_params(scene), w);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("the network cannot be built: ") + e.what());
    }
  }();
  const auto& d = scene.salamander_drive;
  neural::SalamanderDrive before{scene.drive, d.walking, d.walking_asymmetry, d.limb_flexor, d.walking_silent};
  neural::SalamanderDrive after = before;
  after.swimming.global = d.after_global;
  after.walking = d.after_walking;
  after.limb_flexor = d.after_limb_flexor;
  after.walking_silent = d.after_walking_silent;
  auto c = std::make_unique<SalamanderController>(std::move(cpg), before, after, d.switch_time_s,
                                                  scene.initial.kick_left, scene.walking.kick_left);
  try {
    c->attach(*body, scene.wiring);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("the body cannot be built: ") + e.what());
  }
  return c;
}

}  // namespace

std::unique_ptr<Controller> make_controller(const Scene& scene, const engine::Body* body) {
  if (scene.controller == ControllerKind::Salamander) return make_salamander_controller(scene, body);
  auto cpg = [&] {
    try {
      return neural::build_cpg(network_params(scene));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("the network cannot be built: ") + e.what());
    }
  }();
  auto c = std::make_unique<LampreyController>(std::move(cpg), scene.drive, scene.initial.kick_left);
  if (body) {
    try {
      c->attach(*body, scene.wiring);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("the body cannot be built: ") + e.what());
    }
  }
  return c;
}

}  // namespace animat::scenes
