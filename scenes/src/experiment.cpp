#include "animat/scenes/experiment.hpp"

#include <cmath>
#include <stdexcept>

#include "animat/scenes/trace.hpp"

namespace animat::scenes {
namespace {

std::string scene_name(const Scene& scene) {
  return scene.path.empty() ? std::string("built-in scene") : scene.path.string();
}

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

neural::Cpg build(const Scene& scene) {
  try {
    return neural::build_cpg(network_params(scene));
  } catch (const std::invalid_argument& e) {
    throw SceneError(scene_name(scene) + ": the network cannot be built: " + e.what());
  }
}

}  // namespace

Experiment::Experiment(Scene scene)
    : scene_(std::move(scene)),
      cpg_(build(scene_)),
      state_(cpg_.network().initial_state()),
      analyzer_(cpg_.segments(), scene_.analysis),
      locomotion_(scene_.analysis.settle_s) {
  const auto& sim = scene_.simulation;
  total_steps_ = std::llround(sim.duration_s / sim.dt_s);
  steps_per_sample_ = std::max(1LL, std::llround(sim.sample_interval_s / sim.dt_s));
  const int n = cpg_.segments();
  mn_units_.resize(2 * static_cast<size_t>(n));
  for (int s = 0; s < n; ++s) {
    mn_units_[2 * static_cast<size_t>(s)] = cpg_.mn(s, neural::Side::Left);
    mn_units_[2 * static_cast<size_t>(s) + 1] = cpg_.mn(s, neural::Side::Right);
  }
  mn_values_.resize(mn_units_.size());
  cpg_.apply_drive(scene_.drive, state_);
  if (scene_.initial.kick_left > 0.0) cpg_.kick_left(state_, scene_.initial.kick_left);

  if (scene_.closed_loop()) {
    try {
      body_ = std::make_unique<engine::Body>(engine::build_body(scene_.body));
      // model.md 5: body straight, limbs perpendicular, head at the origin heading +x.
      mechanics_ = engine::make_mechanics(scene_.backend, *body_, scene_.medium, {}, scene_.mechanics);
      wiring_ = std::make_unique<BodyWiring>(cpg_, *body_, scene_.wiring);
    } catch (const std::invalid_argument& e) {
      throw SceneError(scene_name(scene_) + ": the body cannot be built: " + e.what());
    }
    actuation_ = engine::Actuation::zero(*body_);
  }
  column_count_ = trace_columns().size();
}

Experiment::~Experiment() = default;

double Experiment::time_s() const { return static_cast<double>(step_) * scene_.simulation.dt_s; }

std::vector<std::string> Experiment::trace_columns() const {
  std::vector<std::string> c{std::string(trace_columns::kTime)};
  for (int s = 0; s < cpg_.segments(); ++s) {
    c.push_back(trace_columns::mn_left(s));
    c.push_back(trace_columns::mn_right(s));
  }
  if (body_) {
    for (int i = 0; i < body_->link_count(); ++i) {
      c.push_back(trace_columns::link_x(i));
      c.push_back(trace_columns::link_y(i));
      c.push_back(trace_columns::link_theta(i));
    }
    for (int j = 0; j < body_->trunk_joint_count; ++j) c.push_back(trace_columns::joint_angle(j));
    for (int k = 0; k < body_->limb_count(); ++k) c.push_back(trace_columns::limb_stance(k));
  }
  return c;
}

TraceHeader Experiment::trace_header() const {
  TraceHeader h;
  h.sample_interval_s = static_cast<double>(steps_per_sample_) * scene_.simulation.dt_s;
  h.scene = scene_.path.string();
  if (body_) {
    h.backend = engine::to_string(scene_.backend);
    h.medium = engine::to_string(scene_.medium.kind);
    for (int i = 0; i < body_->link_count(); ++i) {
      const auto& l = body_->links[i];
      h.links.push_back(TraceLink{i, l.kind, l.length_m, l.width_m});
    }
    for (int k = 0; k < body_->limb_count(); ++k) {
      const auto& l = body_->limbs[k];
      h.limbs.push_back(TraceLimb{k, l.link, l.side, l.girdle});
    }
  }
  return h;
}

void Experiment::sample(std::vector<double>& row) const {
  row.resize(column_count_);
  size_t c = 0;
  row[c++] = time_s();
  for (int unit : mn_units_) row[c++] = state_.output[static_cast<size_t>(unit)];
  if (mechanics_) {
    for (const auto& p : mechanics_->link_poses()) {
      row[c++] = p.x_m;
      row[c++] = p.y_m;
      row[c++] = p.theta_rad;
    }
    for (int j = 0; j < body_->trunk_joint_count; ++j) row[c++] = mechanics_->joint_angle(j);
    for (int k = 0; k < body_->limb_count(); ++k) row[c++] = mechanics_->foot_pinned(k) ? 1.0 : 0.0;
  }
}

bool Experiment::step() {
  const double dt = scene_.simulation.dt_s;
  // 1. sense: the stretch of the joints as they are at the start of the step.
  if (wiring_) wiring_->sense(*mechanics_, state_);
  // 2. drive: the plan is constant over a run, so it was applied once, at construction (a
  //    time-varying plan would be applied here).
  // 3. neural
  cpg_.network().step(state_, dt);
  ++step_;
  if (!mechanics_) return true;
  // 4. actuate: the new MN outputs against the joint state at the start of the step.
  wiring_->actuate(state_, *mechanics_, actuation_);
  // 5. mechanics
  return mechanics_->step(actuation_, dt);
}

void Experiment::record(TraceWriter* trace) {
  for (size_t i = 0; i < mn_units_.size(); ++i) mn_values_[i] = state_.output[static_cast<size_t>(mn_units_[i])];
  analyzer_.add_sample(time_s(), mn_values_.data());
  if (step_ % steps_per_sample_ != 0) return;
  if (mechanics_) locomotion_.add_sample(time_s(), *mechanics_);
  if (trace) {
    sample(row_);
    trace->write_row(row_);
    ++samples_;
  }
}

void Experiment::start(TraceWriter* trace) {
  if (started_) return;
  started_ = true;
  record(trace);
}

bool Experiment::advance(TraceWriter* trace) {
  if (!started_) start(trace);
  if (diverged_ || step_ >= total_steps_) return false;
  const bool ok = step();
  ++steps_taken_;
  if (!ok) {
    // The failing step's state (possibly non-finite) is neither traced nor measured: trace and
    // metrics describe the run up to the last good step.
    diverged_ = true;
    return false;
  }
  record(trace);
  return step_ < total_steps_;
}

ExperimentResult Experiment::result() const {
  ExperimentResult r;
  r.steps = steps_taken_;
  r.samples = samples_;
  r.simulated_s = time_s();
  r.oscillation = analyzer_.finish();
  r.diverged = diverged_;
  if (diverged_) r.divergence_reason = mechanics_->status().reason;
  if (mechanics_) r.locomotion = locomotion_.finish();
  return r;
}

ExperimentResult Experiment::run(TraceWriter* trace) {
  start(trace);
  while (advance(trace)) {
  }
  return result();
}

}  // namespace animat::scenes
