// What the stage files share: gene naming, the swimming stages' base scene and controller
// transfer, the run that stops early, and the Stage/StageModel defaults.
#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "animat/scenes/controller.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/interrupt.hpp"
#include "animat/neural/cpg.hpp"
#include "animat/scenes/fitness.hpp"

namespace animat::scenes {

void StageModel::check_size(std::span<const double> genome) const {
  if (genome.size() != genes_.size())
    throw SceneError(evolution::stage_error(spec_.stage, "genome has " + std::to_string(genome.size()) +
                                                             " genes, the stage " + std::to_string(genes_.size())));
}

void StageModel::evaluate_lanes(std::span<const ga::Genome> genomes, std::size_t lanes, ga::LaneQueue& queue) const {
  (void)lanes;
  while (const auto i = queue.next()) queue.put(*i, evaluate(genomes[*i]));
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

namespace {

// The interneurons of a network (EIN, CIN, LIN; MNs and walking units are not counted): each unit
// with its type's index.
std::vector<std::pair<int, std::size_t>> interneuron_units(const neural::Network& net) {
  std::vector<std::pair<int, std::size_t>> out;
  for (const auto& b : net.blocks()) {
    const auto t = static_cast<std::size_t>(b.type);
    if (t >= std::tuple_size_v<decltype(Run::peak_interneuron_output)>) continue;  // an MN or a walking unit
    for (int u = b.first_unit; u < b.first_unit + b.count; ++u) out.emplace_back(u, t);
  }
  return out;
}

// Each interneuron type's largest output so far, unit u's output at output[u · stride].
void track_peaks(const std::vector<std::pair<int, std::size_t>>& units, const double* output, std::size_t stride,
                 std::array<double, 3>& peak) {
  for (const auto& [u, t] : units) peak[t] = std::max(peak[t], output[static_cast<std::size_t>(u) * stride]);
}

// Whether some MN has not burst once by the check time.
bool some_mn_silent(const neural::OscillationMetrics& o) {
  const auto& bursts = o.bursts_by_channel;
  return bursts.empty() || *std::min_element(bursts.begin(), bursts.end()) == 0;
}

// A run stopped at the check time t_s.
void stop_early(Run& r, const Scene& scene, const ExperimentResult& partial, bool silent, double t_s) {
  r.summary = summarise(scene, partial);
  if (silent) {
    r.summary.oscillating = false;
    if (r.summary.reason.empty()) r.summary.reason = "an MN had not burst by the check time";
  }
  r.stopped_early = true;
  r.simulated_s = t_s;
}

}  // namespace

Run run_scene(const Scene& scene, bool track_interneurons) {
  Experiment e(scene);
  e.start();
  const double check_s = check_time(scene);
  bool checked = false;
  Run r;
  const neural::Network* net = track_interneurons ? e.controller().network() : nullptr;
  const neural::NetworkState* state = net ? e.controller().network_state() : nullptr;
  const auto interneurons = net ? interneuron_units(*net) : std::vector<std::pair<int, std::size_t>>{};
  while (e.advance()) {
    if (state && e.time_s() >= scene.analysis.settle_s)
      track_peaks(interneurons, state->output.data(), 1, r.peak_interneuron_output);
    if (checked || e.time_s() < check_s) continue;
    checked = true;
    ExperimentResult partial = e.result();
    if (partial.diverged) break;
    const bool silent = some_mn_silent(partial.oscillation);
    const bool stopped =
        e.closed_loop() && partial.locomotion && partial.locomotion->speed_m_s < fitness::kStoppedSpeedMS;
    if (silent || stopped) {
      stop_early(r, e.scene(), partial, silent, e.time_s());
      return r;
    }
  }
  r.summary = summarise(e.scene(), e.result());
  r.simulated_s = e.time_s();
  return r;
}

namespace {

// One lane of run_in_lanes: its network (built once, from its first scene) and the run in progress,
// kept as Experiment keeps a neural-only run (its step count, time = steps · dt, the analyzer fed
// after every step and at t = 0).
struct Lane {
  LaneRuns* work = nullptr;
  std::optional<neural::Cpg> cpg;
  Scene scene;
  std::optional<neural::BurstAnalyzer> analyzer;
  std::array<int, 2> mn{};                                // the segment's left and right MN
  std::vector<std::pair<int, std::size_t>> interneurons;  // interneuron_units
  long long step = 0, total_steps = 0;
  double check_s = 0.0;
  bool checked = false;
  Run run;
};

// The lane's initial state (drive plan, kick) as its own controller makes it.
neural::NetworkState start_state(const Lane& l) {
  const LampreyController c(*l.cpg, l.scene.drive, l.scene.initial.kick_left);
  return *c.network_state();
}

// The analyzer's sample, the MN outputs of the one segment (as interleave_mn_outputs gives them),
// from the lane's outputs, unit u at output[u · stride].
void record(Lane& l, const double* output, std::size_t stride) {
  const std::array<double, 2> mn{output[static_cast<std::size_t>(l.mn[0]) * stride],
                                 output[static_cast<std::size_t>(l.mn[1]) * stride]};
  l.analyzer->add_sample(static_cast<double>(l.step) * l.scene.simulation.dt_s, mn.data());
}

// Takes the lane's next scene and starts its run; false when the lane is done.
bool next_run(Lane& l) {
  std::optional<Scene> s = l.work->next();
  if (!s) return false;
  if (s->closed_loop() || s->controller != ControllerKind::Lamprey)
    throw std::invalid_argument("run_in_lanes: a scene with a body or another controller");
  if (s->cpg.segments != 1) throw std::invalid_argument("run_in_lanes: a scene of more than one segment");
  if (!l.cpg) {
    l.cpg = neural::build_cpg(s->cpg);
    l.mn = {l.cpg->mn(0, neural::Side::Left), l.cpg->mn(0, neural::Side::Right)};
    l.interneurons = interneuron_units(l.cpg->network());
  } else if (s->cpg.segments != l.cpg->segments()) {
    throw std::invalid_argument("run_in_lanes: a lane's scenes build different networks");
  }
  l.scene = std::move(*s);
  l.analyzer.emplace(l.cpg->segments(), l.scene.analysis);
  l.step = 0;
  l.total_steps = std::llround(l.scene.simulation.duration_s / l.scene.simulation.dt_s);
  if (l.total_steps <= 0) throw std::invalid_argument("run_in_lanes: a run of no steps");
  l.check_s = check_time(l.scene);
  l.checked = false;
  l.run = Run{};
  return true;
}

ExperimentResult lane_result(const Lane& l) {
  ExperimentResult r;
  r.steps = l.step;
  r.simulated_s = static_cast<double>(l.step) * l.scene.simulation.dt_s;
  r.oscillation = l.analyzer->finish();
  return r;
}

// The lanes' networks, each lane's units carried over from `from` (its lane index there, −1: a
// run just started, its initial state), and the samples at t = 0 of the runs just started.
struct LaneSet {
  std::optional<neural::LaneNetworks> nets;
  neural::NetworkState state;
};

LaneSet lane_set(const std::vector<Lane*>& live, const LaneSet& from, const std::vector<int>& carry) {
  std::vector<const neural::Network*> parts;
  for (const Lane* l : live) parts.push_back(&l->cpg->network());
  LaneSet next;
  next.nets.emplace(parts);
  next.state = next.nets->initial_state();
  for (std::size_t k = 0; k < live.size(); ++k) {
    Lane& l = *live[k];
    const int lane = static_cast<int>(k);
    if (carry[k] >= 0) {
      next.nets->set_lane(next.state, lane, from.nets->lane_state(from.state, carry[k]));
      continue;
    }
    const neural::NetworkState s = start_state(l);
    next.nets->set_lane(next.state, lane, s);
    record(l, s.output.data(), 1);
  }
  return next;
}

}  // namespace

void run_in_lanes(std::size_t lanes, const std::function<LaneRuns*()>& next_work, bool track_interneurons) {
  std::vector<Lane> pool(lanes);
  // The lane's next work that has a run, or none left.
  auto fill = [&](Lane& l) {
    for (;;) {
      l.work = next_work();
      l.cpg.reset();
      if (!l.work) return false;
      if (next_run(l)) return true;
    }
  };
  std::vector<Lane*> live;  // the lanes in the networks, in their order
  for (Lane& l : pool)
    if (fill(l)) live.push_back(&l);
  if (live.empty()) return;
  const double dt = live.front()->scene.simulation.dt_s;
  LaneSet set = lane_set(live, {}, std::vector<int>(live.size(), -1));
  constexpr int kNew = -1, kGone = -2;
  while (!live.empty()) {
    check_interrupt();
    set.nets->step(set.state, dt);
    const auto stride = static_cast<std::size_t>(set.nets->stride());
    std::vector<int> carry;  // per live lane: its index (kept), kNew (another work's network) or kGone
    for (std::size_t k = 0; k < live.size(); ++k) {
      Lane& l = *live[k];
      if (l.scene.simulation.dt_s != dt) throw std::invalid_argument("run_in_lanes: lanes of different dt");
      ++l.step;
      const double* output = set.state.output.data() + k;  // unit u at output[u · stride]
      record(l, output, stride);
      const double t = static_cast<double>(l.step) * l.scene.simulation.dt_s;
      bool ended = l.step >= l.total_steps;
      if (ended) {
        l.run.summary = summarise(l.scene, lane_result(l));
        l.run.simulated_s = t;
      } else {
        if (track_interneurons && t >= l.scene.analysis.settle_s)
          track_peaks(l.interneurons, output, stride, l.run.peak_interneuron_output);
        if (!l.checked && t >= l.check_s) {
          l.checked = true;
          const ExperimentResult partial = lane_result(l);
          if (some_mn_silent(partial.oscillation)) {
            stop_early(l.run, l.scene, partial, true, t);
            ended = true;
          }
        }
      }
      if (!ended) continue;
      l.work->take(std::move(l.run));
      if (next_run(l)) {  // the same work's next run, on the same network
        const neural::NetworkState s = start_state(l);
        set.nets->set_lane(set.state, static_cast<int>(k), s);
        record(l, s.output.data(), 1);
        continue;
      }
      if (carry.empty())
        for (std::size_t j = 0; j < live.size(); ++j) carry.push_back(static_cast<int>(j));
      carry[k] = fill(l) ? kNew : kGone;
    }
    if (carry.empty()) continue;
    std::vector<Lane*> still;
    std::vector<int> from;
    for (std::size_t k = 0; k < live.size(); ++k)
      if (carry[k] != kGone) still.push_back(live[k]), from.push_back(carry[k]);
    live = std::move(still);
    if (!live.empty()) set = lane_set(live, set, from);
  }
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
