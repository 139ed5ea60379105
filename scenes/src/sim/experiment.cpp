#include "animat/scenes/experiment.hpp"
#include "animat/scenes/interrupt.hpp"

#include <array>
#include <cmath>
#include <span>
#include <stdexcept>
#include <utility>

#include "animat/scenes/trace.hpp"

namespace animat::scenes {
namespace {

std::string scene_name(const Scene& scene) {
  return scene.path.empty() ? std::string("built-in scene") : scene.path.string();
}

std::unique_ptr<Plant> build_plant(const Scene& scene) {
  if (!scene.closed_loop()) return nullptr;
  try {
    auto body = std::make_unique<engine::Body>(engine::build_body(scene.body));
    // numerics: body straight, limbs perpendicular, head at the origin heading +x.
    auto mechanics = engine::make_mechanics(scene.backend, *body, scene.medium, {}, scene.mechanics);
    return std::make_unique<Plant>(std::move(body), std::move(mechanics));
  } catch (const std::invalid_argument& e) {
    throw SceneError(scene_name(scene) + ": the body cannot be built: " + e.what());
  }
}

std::unique_ptr<Controller> build_controller(const Scene& scene, const Plant* plant,
                                             const Experiment::ControllerFactory& make) {
  try {
    return make(scene, plant ? plant->body.get() : nullptr);
  } catch (const std::invalid_argument& e) {
    throw SceneError(scene_name(scene) + ": " + e.what());
  }
}

}  // namespace

Experiment::Experiment(Scene scene) : Experiment(std::move(scene), make_controller) {}

Experiment::Experiment(Scene scene, const ControllerFactory& make)
    : scene_(std::move(scene)),
      plant_(build_plant(scene_)),
      controller_(build_controller(scene_, plant_.get(), make)),
      analyzer_(controller_->mn_pairs(), scene_.analysis),
      locomotion_(scene_.analysis.settle_s) {
  const auto& sim = scene_.simulation;
  total_steps_ = std::llround(sim.duration_s / sim.dt_s);
  steps_per_sample_ = std::max(1LL, std::llround(sim.sample_interval_s / sim.dt_s));
  mn_values_.resize(2 * static_cast<size_t>(controller_->mn_pairs()));
  column_count_ = trace_columns().size();
  salamander_ = plant_ ? dynamic_cast<const SalamanderController*>(controller_.get()) : nullptr;
  gait_.sample_interval_s = static_cast<double>(steps_per_sample_) * sim.dt_s;
}

Experiment::~Experiment() = default;

double Experiment::time_s() const { return static_cast<double>(step_) * scene_.simulation.dt_s; }

std::vector<std::string> Experiment::trace_columns() const {
  std::vector<std::string> c{std::string(trace_columns::kTime)};
  for (int s = 0; s < controller_->mn_pairs(); ++s) {
    c.push_back(trace_columns::mn_left(s));
    c.push_back(trace_columns::mn_right(s));
  }
  if (plant_) {
    const engine::Body& body = *plant_->body;
    for (int i = 0; i < body.link_count(); ++i) {
      c.push_back(trace_columns::link_x(i));
      c.push_back(trace_columns::link_y(i));
      c.push_back(trace_columns::link_theta(i));
    }
    for (int j = 0; j < body.trunk_joint_count; ++j) c.push_back(trace_columns::joint_angle(j));
    for (int k = 0; k < body.limb_count(); ++k) c.push_back(trace_columns::limb_stance(k));
  }
  return c;
}

TraceHeader Experiment::trace_header() const {
  TraceHeader h;
  h.sample_interval_s = static_cast<double>(steps_per_sample_) * scene_.simulation.dt_s;
  h.scene = scene_.path.string();
  if (plant_) {
    const engine::Body& body = *plant_->body;
    h.backend = engine::to_string(scene_.backend);
    h.medium = engine::to_string(scene_.medium.kind);
    for (int i = 0; i < body.link_count(); ++i) {
      const auto& l = body.links[i];
      h.links.push_back(TraceLink{i, l.kind, l.length_m, l.width_m});
    }
    for (int k = 0; k < body.limb_count(); ++k) {
      const auto& l = body.limbs[k];
      h.limbs.push_back(TraceLimb{k, l.link, l.side, l.girdle});
    }
  }
  return h;
}

void Experiment::sample(std::vector<double>& row) const {
  row.resize(column_count_);
  size_t c = 0;
  row[c++] = time_s();
  const auto mn = static_cast<size_t>(2 * controller_->mn_pairs());
  controller_->mn_outputs(std::span<double>(row).subspan(c, mn));
  c += mn;
  if (plant_) {
    const engine::Mechanics& m = *plant_->mechanics;
    for (const auto& p : m.link_poses()) {
      row[c++] = p.x_m;
      row[c++] = p.y_m;
      row[c++] = p.theta_rad;
    }
    for (int j = 0; j < plant_->body->trunk_joint_count; ++j) row[c++] = m.joint_angle(j);
    for (int k = 0; k < plant_->body->limb_count(); ++k) row[c++] = m.foot_pinned(k) ? 1.0 : 0.0;
  }
}

bool Experiment::step(StageObserver* observer) {
  const double dt = scene_.simulation.dt_s;
  auto done = [observer](Stage s) {
    if (observer) observer->after(s);
  };
  if (plant_) {
    stages::sense(*controller_, *plant_);
    done(Stage::Sense);
  }
  stages::neural(*controller_, time_s(), dt);
  ++step_;
  done(Stage::Neural);
  if (!plant_) return true;
  if (motor_override_) {
    plant_->m_left = override_left_;
    plant_->m_right = override_right_;
    stages::muscles(*plant_);
  } else {
    stages::actuate(*controller_, *plant_);
  }
  done(Stage::Actuate);
  const bool ok = stages::mechanics(*plant_, dt);
  done(Stage::Mechanics);
  return ok;
}

void Experiment::override_motor(std::span<const double> m_left, std::span<const double> m_right) {
  if (!plant_) throw std::invalid_argument("a motor command needs a body (body.kind = none)");
  const std::size_t n = plant_->body->joints.size();
  if (m_left.size() != n || m_right.size() != n)
    throw std::invalid_argument("a motor command has one value per body joint and side: " + std::to_string(n) +
                                " left and " + std::to_string(n) + " right, not " + std::to_string(m_left.size()) +
                                " and " + std::to_string(m_right.size()));
  for (auto side : {m_left, m_right})
    for (double v : side)
      if (!(v >= 0.0 && v <= 1.0))
        throw std::invalid_argument("a motor command is MN outputs, each in [0, 1], not " + std::to_string(v));
  override_left_.assign(m_left.begin(), m_left.end());
  override_right_.assign(m_right.begin(), m_right.end());
  motor_override_ = true;
}

void Experiment::record(TraceWriter* trace) {
  controller_->mn_outputs(mn_values_);
  analyzer_.add_sample(time_s(), mn_values_.data());
  if (step_ % steps_per_sample_ != 0) return;
  if (plant_) locomotion_.add_sample(time_s(), *plant_->mechanics);
  if (salamander_ && time_s() >= scene_.analysis.settle_s) record_gait();
  if (trace) {
    sample(row_);
    trace->write_row(row_);
    ++samples_;
  }
}

void Experiment::record_gait() {
  const engine::Mechanics& m = *plant_->mechanics;
  std::array<bool, kGaitLimbs> stance{};
  for (int k = 0; k < kGaitLimbs; ++k) stance[static_cast<std::size_t>(k)] = m.foot_pinned(k);
  gait_.stance.push_back(stance);
  // The MN outputs the analyzer just got (mn_values_): chain pairs, then (flexor, extensor) per limb.
  const auto& cpg = salamander_->cpg();
  double trunk = 0.0;
  const auto& anterior = cpg.trunk_mn_segments(neural::WalkingSegment::Anterior);
  for (int seg : anterior)
    trunk += mn_values_[2 * static_cast<std::size_t>(seg)] - mn_values_[2 * static_cast<std::size_t>(seg) + 1];
  gait_.anterior_trunk_lr.push_back(anterior.empty() ? 0.0 : trunk / static_cast<double>(anterior.size()));
  const auto limbs = 2 * static_cast<std::size_t>(cpg.swimming().segments());
  gait_.fore_flexor_lr.push_back(mn_values_[limbs] - mn_values_[limbs + 2]);  // fore-left minus fore-right flexor
  std::vector<double> angles(static_cast<std::size_t>(plant_->body->trunk_joint_count));
  for (std::size_t j = 0; j < angles.size(); ++j) angles[j] = m.joint_angle(static_cast<int>(j));
  gait_.trunk_joint_angles.push_back(std::move(angles));
  gait_.body_heading_rad.push_back(locomotion_.heading_rad());  // sampled by record() just before
  const neural::NetworkState& state = *salamander_->network_state();
  std::array<double, 4> ein{};
  std::size_t c = 0;
  for (neural::WalkingSegment g : neural::kWalkingSegments)
    for (neural::Side side : {neural::Side::Left, neural::Side::Right})
      ein[c++] = state.output[static_cast<std::size_t>(cpg.walking_unit(g, neural::UnitType::EIN, side))];
  gait_.walking_ein.push_back(ein);
}

void Experiment::start(TraceWriter* trace) {
  if (started_) return;
  started_ = true;
  record(trace);
}

bool Experiment::advance(TraceWriter* trace, StageObserver* observer) {
  if (!started_) start(trace);
  if (diverged_ || step_ >= total_steps_) return false;
  check_interrupt();
  const bool ok = step(observer);
  ++steps_taken_;
  if (!ok) {
    // The failing step's state (possibly non-finite) is neither traced nor measured: trace and
    // metrics describe the run up to the last good step.
    diverged_ = true;
    return false;
  }
  record(trace);
  if (observer) observer->after(Stage::Record);
  return step_ < total_steps_;
}

ExperimentResult Experiment::result() const {
  ExperimentResult r;
  r.steps = steps_taken_;
  r.samples = samples_;
  r.simulated_s = time_s();
  r.oscillation = analyzer_.finish();
  r.diverged = diverged_;
  if (diverged_) r.divergence_reason = plant_->mechanics->status().reason;
  if (plant_) r.locomotion = locomotion_.finish();
  if (salamander_) r.gait = analyse_gait(gait_);
  return r;
}

ExperimentResult Experiment::run(TraceWriter* trace) {
  start(trace);
  while (advance(trace)) {
  }
  return result();
}

}  // namespace animat::scenes
