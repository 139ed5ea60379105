// What the stage files share: gene naming, the swimming stages' base scene and controller
// transfer, the run that stops early, and the Stage/StageModel defaults.
#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/fitness.hpp"

namespace animat::scenes {

void StageModel::check_size(std::span<const double> genome) const {
  if (genome.size() != genes_.size())
    throw SceneError(evolution::stage_error(spec_.stage, "genome has " + std::to_string(genome.size()) +
                                                             " genes, the stage " + std::to_string(genes_.size())));
}

void EvolutionStage::apply_controller(Scene& scene, const Scene& evolved) const {
  evolution::apply_network(scene, evolved);
}

namespace evolution {
namespace {

// Ekeberg's extents of a connection by its source type, for a segment put into a chain.
void chain_extents(neural::SegmentConnection& c) {
  c.rostral_extent = 0;
  c.caudal_extent = 0;
  for (const auto& e : neural::CpgParams::ekeberg_connections()) {
    if (e.from == c.from) {
      c.rostral_extent = e.rostral_extent;
      c.caudal_extent = e.caudal_extent;
      return;
    }
  }
}

// Settling, calibration and two periods at the slowest frequency the stages reward (1.5 Hz,
// below Ekeberg's 1.65 Hz at the lowest drive): an MN that has not burst by then is silent
// (its range stayed below analysis.min_amplitude, or it is held on or off).
constexpr double kSlowestHz = 1.5;
double check_time(const Scene& s) { return s.analysis.settle_s + s.analysis.calibration_s + 2.0 / kSlowestHz; }

}  // namespace

std::string stage_error(const std::string& stage, const std::string& what) {
  return "stage " + (stage.empty() ? std::string("\"\"") : stage) + ": " + what;
}

std::string unit_name(UnitType t) { return std::string(neural::name(t)); }

std::string conn_name(const neural::SegmentConnection& c) {
  return unit_name(c.from) + ">" + unit_name(c.to) + (c.contralateral ? ".contra" : ".ipsi");
}

GeneSpec gene(std::string name, std::string target, double min, double max, std::string unit) {
  return GeneSpec{std::move(name), std::move(target), min, max, std::move(unit)};
}

int extent_of(double v) { return static_cast<int>(std::lround(v)); }

double gene_of(const GeneSpec& g, double value) {
  if (!(g.max > g.min)) return 0.0;
  return std::clamp((value - g.min) / (g.max - g.min), 0.0, 1.0);
}

Scene lamprey_base(const StageSpec& spec, const Scene* from, const std::optional<RunLengths>& lengths) {
  Scene base = parse_scene(spec.scene_toml, spec.scene_name);
  if (lengths) {
    base.simulation.duration_s = lengths->duration_s;
    base.analysis.settle_s = lengths->settle_s;
    base.analysis.calibration_s = lengths->calibration_s;
  }
  base.backend = *spec.backend;
  for (const auto& o : spec.overrides) apply_override(base, o);
  if (from) apply_network(base, *from);
  return base;
}

void apply_network(Scene& scene, const Scene& from) {
  const bool into_chain = scene.cpg.segments > 1 && from.cpg.segments == 1;
  scene.cpg.connections = from.cpg.connections;
  if (into_chain)
    for (auto& c : scene.cpg.connections) chain_extents(c);
  if (scene.cpg.segments == 1)
    for (auto& c : scene.cpg.connections) c.rostral_extent = c.caudal_extent = 0;
  scene.cpg.drive_weight = from.cpg.drive_weight;
  if (!from.cpg.edge_cell_connections.empty()) {
    if (scene.cpg.edge_cell_segments.empty() && !scene.wiring.edge_cells_at_joints)
      throw SceneError(scene.path.string() +
                       ": the genome has edge-cell connections but the scene has no "
                       "edge cells (neural.edge_cells.segments or wiring.edge_cells_at_joints)");
    scene.cpg.edge_cell_connections = from.cpg.edge_cell_connections;
    scene.cpg.edge_cell_gain_per_m = from.cpg.edge_cell_gain_per_m;
  }
}

Run run_scene(const Scene& scene, bool track_interneurons) {
  Experiment e(scene);
  e.start();
  const double check_s = check_time(scene);
  bool checked = false;
  Run r;
  const neural::Network* net = track_interneurons ? e.controller().network() : nullptr;
  const neural::NetworkState* state = net ? e.controller().network_state() : nullptr;
  while (e.advance()) {
    if (state && e.time_s() >= scene.analysis.settle_s)
      for (const auto& b : net->blocks()) {
        const auto t = static_cast<std::size_t>(b.type);
        if (t >= r.peak_interneuron_output.size()) continue;  // an MN or a walking unit
        for (int u = b.first_unit; u < b.first_unit + b.count; ++u)
          r.peak_interneuron_output[t] = std::max(r.peak_interneuron_output[t], state->output[u]);
      }
    if (checked || e.time_s() < check_s) continue;
    checked = true;
    ExperimentResult partial = e.result();
    if (partial.diverged) break;
    const auto& bursts = partial.oscillation.bursts_by_channel;
    const bool silent = bursts.empty() || *std::min_element(bursts.begin(), bursts.end()) == 0;
    const bool stopped =
        e.closed_loop() && partial.locomotion && partial.locomotion->speed_m_s < fitness::kStoppedSpeedMS;
    if (silent || stopped) {
      r.summary = summarise(e.scene(), partial);
      if (silent) {
        r.summary.oscillating = false;
        if (r.summary.reason.empty()) r.summary.reason = "an MN had not burst by the check time";
      }
      r.stopped_early = true;
      r.simulated_s = e.time_s();
      return r;
    }
  }
  r.summary = summarise(e.scene(), e.result());
  r.simulated_s = e.time_s();
  return r;
}

ga::EvaluationResult diverged(const Run& r, Metrics m, const std::string& where) {
  ga::EvaluationResult res;
  res.fitness = 0.0;
  res.failed = true;
  res.failure_reason = where + ": diverged: " + r.summary.divergence_reason;
  res.metrics = std::move(m);
  return res;
}

std::string drive_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::optional<ga::EvaluationResult> unbuildable(const StageModel& model, std::span<const double> genome, Scene& out) {
  try {
    out = model.decode(genome);
    validate(out);
  } catch (const std::exception& e) {
    return ga::EvaluationResult{0.0, {}, true, std::string("the scene cannot be built: ") + e.what()};
  }
  return std::nullopt;
}

}  // namespace evolution
}  // namespace animat::scenes
