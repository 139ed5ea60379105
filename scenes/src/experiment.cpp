#include "animat/scenes/experiment.hpp"

#include <cmath>
#include <stdexcept>

#include "animat/scenes/trace_columns.hpp"

namespace animat::scenes {
namespace {
neural::Cpg build(const Scene& scene) {
  try {
    return neural::build_cpg(scene.cpg);
  } catch (const std::invalid_argument& e) {
    throw SceneError((scene.path.empty() ? std::string("built-in scene") : scene.path.string()) +
                     ": the network cannot be built: " + e.what());
  }
}
}  // namespace

Experiment::Experiment(Scene scene)
    : scene_(std::move(scene)),
      cpg_(build(scene_)),
      state_(cpg_.network().initial_state()),
      analyzer_(cpg_.segments(), scene_.analysis) {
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
}

double Experiment::time_s() const { return static_cast<double>(step_) * scene_.simulation.dt_s; }

std::vector<std::string> Experiment::trace_columns() const {
  std::vector<std::string> c{std::string(trace_columns::kTime)};
  for (int s = 0; s < cpg_.segments(); ++s) {
    c.push_back(trace_columns::mn_left(s));
    c.push_back(trace_columns::mn_right(s));
  }
  return c;
}

TraceHeader Experiment::trace_header() const {
  TraceHeader h;
  h.sample_interval_s = static_cast<double>(steps_per_sample_) * scene_.simulation.dt_s;
  h.scene = scene_.path.string();
  return h;
}

void Experiment::sample(std::vector<double>& row) const {
  row.resize(1 + mn_units_.size());
  row[0] = time_s();
  for (size_t i = 0; i < mn_units_.size(); ++i) row[1 + i] = state_.output[static_cast<size_t>(mn_units_[i])];
}

void Experiment::step() {
  // sense: no body in a neural-only scene, so edge cells (if any) see no stretch.
  // drive: the plan is constant today; applied each step so a time-varying plan slots in here.
  cpg_.apply_drive(scene_.drive, state_);
  cpg_.network().step(state_, scene_.simulation.dt_s);
  // actuate, mechanics: none without a body.
  ++step_;
}

void Experiment::analyse() {
  for (size_t i = 0; i < mn_units_.size(); ++i) mn_values_[i] = state_.output[static_cast<size_t>(mn_units_[i])];
  analyzer_.add_sample(time_s(), mn_values_.data());
}

ExperimentResult Experiment::run(TraceWriter* trace) {
  ExperimentResult r;
  std::vector<double> row;
  auto record = [&] {
    analyse();
    if (trace && step_ % steps_per_sample_ == 0) {
      sample(row);
      trace->write_row(row);
      ++r.samples;
    }
  };
  if (step_ == 0) record();
  while (step_ < total_steps_) {
    step();
    ++r.steps;
    record();
  }
  r.simulated_s = time_s();
  r.oscillation = analyzer_.finish();
  return r;
}

}  // namespace animat::scenes
