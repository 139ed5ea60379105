// The stage problems: genes → scene, scene → runs, runs → fitness (docs/evolution.md section 2).
#include "animat/scenes/problem.hpp"

#include "animat/scenes/walking_problem.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "animat/neural/neuron.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/fitness.hpp"
#include "animat/scenes/summary.hpp"

namespace animat::scenes {
namespace {

using neural::UnitType;
using Metrics = std::vector<std::pair<std::string, double>>;

constexpr std::array<UnitType, 3> kInterneurons{UnitType::EIN, UnitType::CIN, UnitType::LIN};
constexpr std::array<UnitType, 4> kTargets{UnitType::EIN, UnitType::CIN, UnitType::LIN, UnitType::MN};

// Stage (a): a connection's gene maps onto [kAbsentWeight, kMaxWeight]; at or below 0 the
// connection is absent, above it the value is the weight's magnitude (Ekeberg's largest is 13,
// EIN → LIN; his smallest 0.4, EIN → EIN, is representable). A random genome so lacks a quarter
// of its 24 connections, and the GA removes one by a gene below 0.25 [I].
constexpr double kMaxWeight = 15.0;
constexpr double kAbsentWeight = -5.0;
constexpr double kMaxDriveWeight = 10.0;  // Ekeberg's largest drive weight is 7 (CIN) [I]
constexpr int kMaxExtent = 10;            // segments; Ekeberg's longest is the CIN's 10 caudal [I]
constexpr double kMaxEdgeWeight = 3.0;    // |edge-cell weight| [I]

std::string stage_error(const std::string& stage, const std::string& what) {
  return "stage " + (stage.empty() ? std::string("\"\"") : stage) + ": " + what;
}

std::string unit_name(UnitType t) { return std::string(neural::name(t)); }

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SceneError(file.string() + ": cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::filesystem::path shipped_scene(const char* name) { return std::filesystem::path(ANIMAT_SCENES_DIR) / name; }


enum class Kind { Oscillator, OscillatorBio, Coupling, CouplingBio, Feedback };

std::optional<Kind> kind_of(const std::string& stage) {
  if (stage == "oscillator") return Kind::Oscillator;
  if (stage == "oscillator_bio") return Kind::OscillatorBio;
  if (stage == "coupling") return Kind::Coupling;
  if (stage == "coupling_bio") return Kind::CouplingBio;
  if (stage == "feedback") return Kind::Feedback;
  return std::nullopt;
}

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

// Everything a stage's evaluation is built from: the base scene with the input controller in it,
// and the genes.
struct StageDef {
  StageSpec spec;  // scene_toml resolved to text
  Kind kind = Kind::Oscillator;
  Scene base;
  std::vector<GeneSpec> genes;
};

const char* default_scene_file(Kind kind) {
  switch (kind) {
    case Kind::Oscillator:
    case Kind::OscillatorBio: return "ekeberg_segment.toml";
    case Kind::Coupling:
    case Kind::CouplingBio: return "lamprey_swim.toml";
    case Kind::Feedback: return "speed_barrier_feedback.toml";
  }
  return "";
}

// Run lengths of each stage [I]: docs/evolution.md section 2, "Evaluation cost".
void stage_timing(Kind kind, Scene& s) {
  switch (kind) {
    case Kind::Oscillator:
    case Kind::OscillatorBio:
      s.simulation.duration_s = 4.0;
      s.analysis.settle_s = 1.0;
      s.analysis.calibration_s = 0.7;  // covers one cycle at 1.5 Hz
      break;
    case Kind::Coupling:
    case Kind::CouplingBio:
      s.simulation.duration_s = 7.0;
      s.analysis.settle_s = 2.5;
      s.analysis.calibration_s = 1.0;
      break;
    case Kind::Feedback: break;  // the barrier scene's own 20 s
  }
}

GeneSpec gene(std::string name, std::string target, double min, double max, std::string unit) {
  return GeneSpec{std::move(name), std::move(target), min, max, std::move(unit)};
}

std::string conn_name(const neural::SegmentConnection& c) {
  return unit_name(c.from) + ">" + unit_name(c.to) + (c.contralateral ? ".contra" : ".ipsi");
}

std::vector<GeneSpec> genes_of(Kind kind, const Scene& base) {
  std::vector<GeneSpec> g;
  switch (kind) {
    case Kind::Oscillator:
      for (UnitType from : kInterneurons)
        for (UnitType to : kTargets)
          for (bool contra : {false, true}) {
            neural::SegmentConnection c{from, to, contra, 0.0, 0, 0};
            g.push_back(gene("w." + conn_name(c), "|weight| of neural.connections " + conn_name(c) +
                                                      " (absent at or below 0)",
                             kAbsentWeight, kMaxWeight, "1"));
          }
      for (UnitType from : kInterneurons)
        g.push_back(gene("sign." + unit_name(from), "sign of every " + unit_name(from) +
                                                        " output: inhibitory below 0.5, excitatory from 0.5",
                         0.0, 1.0, "1"));
      for (UnitType t : kTargets)
        g.push_back(gene("drive." + unit_name(t), "neural.drive_weight." + unit_name(t), 0.0, kMaxDriveWeight, "1"));
      break;
    case Kind::OscillatorBio:
      for (size_t i = 0; i < base.cpg.connections.size(); ++i)
        g.push_back(gene("w." + conn_name(base.cpg.connections[i]),
                         "|neural.connections[" + std::to_string(i) + "].weight| (Ekeberg's sign)", 0.0,
                         kMaxWeight, "1"));
      for (UnitType t : kTargets)
        g.push_back(gene("drive." + unit_name(t), "neural.drive_weight." + unit_name(t), 0.0, kMaxDriveWeight, "1"));
      break;
    case Kind::Coupling:
      for (size_t i = 0; i < base.cpg.connections.size(); ++i)
        for (const char* dir : {"rostral_extent", "caudal_extent"})
          g.push_back(gene(std::string(dir == std::string("rostral_extent") ? "rostral." : "caudal.") +
                               conn_name(base.cpg.connections[i]),
                           "neural.connections[" + std::to_string(i) + "]." + dir + " (rounded)", 0.0,
                           static_cast<double>(kMaxExtent), "segment"));
      break;
    case Kind::CouplingBio:
      for (UnitType from : kInterneurons)
        for (const char* dir : {"rostral", "caudal"})
          g.push_back(gene(std::string(dir) + "." + unit_name(from),
                           std::string(dir) + "_extent of every connection from " + unit_name(from) + " (rounded)",
                           0.0, static_cast<double>(kMaxExtent), "segment"));
      break;
    case Kind::Feedback:
      for (size_t i = 0; i < base.cpg.edge_cell_connections.size(); ++i) {
        const auto& e = base.cpg.edge_cell_connections[i];
        g.push_back(gene("ec>" + unit_name(e.to) + (e.contralateral ? ".contra" : ".ipsi"),
                         "neural.edge_cells.connections[" + std::to_string(i) + "].weight", -kMaxEdgeWeight,
                         kMaxEdgeWeight, "1"));
      }
      break;
  }
  return g;
}

// The interneurons a segment uses, both sides counted (the paper's "4 interneurons" of section
// 3.1 are two types on each side): a type is used when it receives input (drive or a connection)
// and projects to the MNs or to another used interneuron. A fixed point from the MNs backwards.
int active_interneurons(const Scene& s) {
  std::array<bool, 4> used{false, false, false, true};  // EIN, CIN, LIN, MN
  const auto idx = [](UnitType t) { return static_cast<size_t>(t); };
  for (bool changed = true; changed;) {
    changed = false;
    for (UnitType t : kInterneurons) {
      if (used[idx(t)]) continue;
      bool input = s.cpg.drive_weight[idx(t)] != 0.0, output = false;
      for (const auto& c : s.cpg.connections) {
        if (c.weight == 0.0) continue;
        if (c.to == t && c.from != t) input = true;
        if (c.from == t && c.to != t && used[idx(c.to)]) output = true;
      }
      if (input && output) used[idx(t)] = changed = true;
    }
  }
  return 2 * static_cast<int>(used[0] + used[1] + used[2]);
}

// The previous stage's controller into this stage's base scene.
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
      throw SceneError(scene.path.string() + ": the genome has edge-cell connections but the scene has no "
                                             "edge cells (neural.edge_cells.segments or wiring.edge_cells_at_joints)");
    scene.cpg.edge_cell_connections = from.cpg.edge_cell_connections;
    scene.cpg.edge_cell_gain_per_m = from.cpg.edge_cell_gain_per_m;
  }
}

// Stage (c) evolves the edge cells' connections to every neuron type of the segment, ipsi- and
// contralateral (8 weights; paper section 3.3: excitatory and inhibitory edge-cell connections,
// their targets left to evolution). The scene's connections give the extents (its first one's)
// and the starting weights of the targets it lists; the others start at 0.
void all_edge_cell_connections(neural::CpgParams& cpg) {
  const auto& old = cpg.edge_cell_connections;
  const int rostral = old.empty() ? 5 : old.front().rostral_extent;
  const int caudal = old.empty() ? 5 : old.front().caudal_extent;
  std::vector<neural::EdgeCellConnection> all;
  for (UnitType to : kTargets)
    for (bool contra : {false, true}) {
      neural::EdgeCellConnection c{to, contra, 0.0, rostral, caudal};
      for (const auto& o : old)
        if (o.to == to && o.contralateral == contra) c.weight = o.weight;
      all.push_back(c);
    }
  cpg.edge_cell_connections = std::move(all);
}

StageDef make_def(const StageSpec& spec_in) {
  StageDef d;
  d.spec = resolve_stage_spec(spec_in);
  d.kind = *kind_of(d.spec.stage);
  d.base = parse_scene(d.spec.scene_toml, d.spec.scene_name);
  stage_timing(d.kind, d.base);
  d.base.backend = *d.spec.backend;
  for (const auto& o : d.spec.overrides) apply_override(d.base, o);
  if (!d.spec.from_genome_json.empty()) {
    GenomeFile prev = GenomeFile::from_json(d.spec.from_genome_json, "--from genome");
    apply_network(d.base, scene_for_genome(prev));
  }
  if ((d.kind == Kind::Oscillator || d.kind == Kind::OscillatorBio) && d.base.cpg.segments != 1)
    throw SceneError(d.spec.scene_name + ": neural.segments = " + std::to_string(d.base.cpg.segments) +
                     ": stage " + d.spec.stage + " evolves one segment (neural.segments = 1)");
  if ((d.kind == Kind::Coupling || d.kind == Kind::CouplingBio || d.kind == Kind::Feedback) &&
      !d.base.closed_loop())
    throw SceneError(d.spec.scene_name + ": body.kind = none: stage " + d.spec.stage +
                     " needs a swimming body (body.kind = \"lamprey\")");
  if (d.kind == Kind::Feedback && d.base.cpg.edge_cell_connections.empty())
    throw SceneError(d.spec.scene_name + ": neural.edge_cells.connections is empty: stage feedback evolves "
                                         "their weights");
  if (d.kind == Kind::Feedback && !d.base.medium.water.counter_flow.enabled)
    throw SceneError(d.spec.scene_name + ": medium.water.counter_flow.enabled = false: stage feedback runs the "
                                         "speed barrier");
  if (d.kind == Kind::Feedback) all_edge_cell_connections(d.base.cpg);
  d.genes = genes_of(d.kind, d.base);
  validate(d.base);
  return d;
}

int extent_of(double v) { return static_cast<int>(std::lround(v)); }

// The scene a genome stands for (at the base scene's drive).
Scene genome_scene(const StageDef& d, std::span<const double> genome) {
  if (genome.size() != d.genes.size())
    throw SceneError(stage_error(d.spec.stage, "genome has " + std::to_string(genome.size()) + " genes, the stage " +
                                                   std::to_string(d.genes.size())));
  Scene s = d.base;
  auto v = [&](size_t i) { return d.genes[i].value(genome[i]); };
  size_t k = 0;
  switch (d.kind) {
    case Kind::Oscillator: {
      std::vector<neural::SegmentConnection> conns;
      const size_t signs = kInterneurons.size() * kTargets.size() * 2;
      for (size_t fi = 0; fi < kInterneurons.size(); ++fi)
        for (UnitType to : kTargets)
          for (bool contra : {false, true}) {
            const double w = v(k++);
            const double sign = genome[signs + fi] < 0.5 ? -1.0 : 1.0;
            if (w > 0.0) conns.push_back({kInterneurons[fi], to, contra, sign * w, 0, 0});
          }
      k = signs + kInterneurons.size();
      for (size_t t = 0; t < kTargets.size(); ++t) s.cpg.drive_weight[t] = v(k++);
      s.cpg.connections = std::move(conns);
      break;
    }
    case Kind::OscillatorBio:
      for (auto& c : s.cpg.connections) c.weight = std::copysign(v(k++), c.weight);
      for (size_t t = 0; t < kTargets.size(); ++t) s.cpg.drive_weight[t] = v(k++);
      break;
    case Kind::Coupling:
      for (auto& c : s.cpg.connections) {
        c.rostral_extent = extent_of(v(k++));
        c.caudal_extent = extent_of(v(k++));
      }
      break;
    case Kind::CouplingBio:
      for (size_t fi = 0; fi < kInterneurons.size(); ++fi) {
        const int r = extent_of(v(2 * fi)), c = extent_of(v(2 * fi + 1));
        for (auto& conn : s.cpg.connections)
          if (conn.from == kInterneurons[fi]) {
            conn.rostral_extent = r;
            conn.caudal_extent = c;
          }
      }
      break;
    case Kind::Feedback:
      for (auto& e : s.cpg.edge_cell_connections) e.weight = v(k++);
      break;
  }
  return s;
}

// One run, stopped as soon as it can no longer score (docs/evolution.md section 2.5): at
// check_time, a run in which some MN has not burst once is silent, and a swimming body whose
// centre of mass has not moved forward by kStoppedSpeedMS has stopped.
struct Run {
  Summary summary;
  bool stopped_early = false;
  double simulated_s = 0.0;
};

// Settling, calibration and two periods at the slowest frequency the stages reward (1.5 Hz,
// below Ekeberg's 1.65 Hz at the lowest drive): an MN that has not burst by then is silent
// (its range stayed below analysis.min_amplitude, or it is held on or off).
constexpr double kSlowestHz = 1.5;
double check_time(const Scene& s) { return s.analysis.settle_s + s.analysis.calibration_s + 2.0 / kSlowestHz; }

Run run_scene(const Scene& scene) {
  Experiment e(scene);
  e.start();
  const double check_s = check_time(scene);
  bool checked = false;
  Run r;
  while (e.advance()) {
    if (checked || e.time_s() < check_s) continue;
    checked = true;
    ExperimentResult partial = e.result();
    if (partial.diverged) break;
    const auto& bursts = partial.oscillation.bursts_by_channel;
    const bool silent = bursts.empty() || *std::min_element(bursts.begin(), bursts.end()) == 0;
    const bool stopped = e.closed_loop() && partial.locomotion &&
                         partial.locomotion->speed_m_s < fitness::kStoppedSpeedMS;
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

ga::EvaluationResult evaluate_oscillator(const StageDef& d, const Scene& s0) {
  Metrics m;
  m.reserve(24);  // also keeps GCC 12 from a false -Warray-bounds on the first emplace_back
  std::size_t connections = 0;
  for (const auto& c : s0.cpg.connections) connections += c.weight != 0.0 ? 1 : 0;
  std::array<fitness::OscillatorLevel, fitness::kOscillatorDrives.size()> levels{};
  int oscillating = 0;
  size_t run_count = 0, early = 0;
  for (size_t k = 0; k < levels.size(); ++k) {
    // Fewer than two oscillating levels score 0 whatever the rest do: stop.
    if (oscillating + static_cast<int>(levels.size() - k) < 2) break;
    Scene s = s0;
    s.drive.global = fitness::kOscillatorDrives[k];
    Run r = run_scene(s);
    ++run_count;
    early += r.stopped_early ? 1 : 0;
    if (r.summary.diverged) return diverged(r, m, "drive " + drive_label(s.drive.global));
    levels[k] = {r.summary.oscillating, r.summary.frequency_hz, r.summary.lr_phase};
    oscillating += r.summary.oscillating ? 1 : 0;
  }
  const auto sc = fitness::score_oscillator(levels, connections, d.kind == Kind::Oscillator);
  for (size_t k = 0; k < levels.size(); ++k)
    m.emplace_back("f_hz@" + drive_label(fitness::kOscillatorDrives[k]), levels[k].oscillating ? levels[k].frequency_hz : 0.0);
  m.emplace_back("oscillating_levels", sc.oscillating_levels);
  m.emplace_back("range_hz", sc.range_hz);
  m.emplace_back("connections", static_cast<double>(connections));
  m.emplace_back("interneurons", static_cast<double>(active_interneurons(s0)));
  m.emplace_back("fit_antiphase", sc.fit_antiphase);
  m.emplace_back("fit_range", sc.fit_range);
  m.emplace_back("fit_few", sc.fit_few);
  m.emplace_back("runs", static_cast<double>(run_count));
  m.emplace_back("stopped_early", static_cast<double>(early));
  return {sc.fitness, std::move(m), false, ""};
}

// Head-to-tail lags measured over segments first_lag_segment..last_lag_segment (the analysis'
// own window, which leaves out the chain's ends where the lag falls, paper section 2).
double wave_fraction(const Scene& s, const Summary& q) {
  const auto& lag = q.lag_by_segment;
  const int first = std::max(0, s.analysis.first_lag_segment);
  const int last = std::min(static_cast<int>(lag.size()) - 1, s.analysis.last_lag_segment);
  if (last < first) return 0.0;
  int good = 0;
  for (int i = first; i <= last; ++i) good += (std::isfinite(lag[static_cast<size_t>(i)]) && lag[static_cast<size_t>(i)] > 0.0) ? 1 : 0;
  return static_cast<double>(good) / static_cast<double>(last - first + 1);
}

ga::EvaluationResult evaluate_coupling(const Scene& s0) {
  Metrics m;
  m.reserve(32);  // also keeps GCC 12 from a false -Warray-bounds on the first emplace_back
  std::array<fitness::CouplingPoint, fitness::kCouplingGrid.size()> p{};
  size_t runs = 0, early = 0;
  for (size_t k = 0; k < p.size(); ++k) {
    Scene s = s0;
    s.drive.global = fitness::kCouplingGrid[k].global;
    s.drive.extra = fitness::kCouplingGrid[k].extra;
    Run r = run_scene(s);
    ++runs;
    early += r.stopped_early ? 1 : 0;
    if (r.summary.diverged) return diverged(r, m, "drive " + drive_label(s.drive.global) + " + " + drive_label(s.drive.extra));
    const Summary& q = r.summary;
    p[k] = {q.oscillating, q.frequency_hz, q.phase_lag_per_segment, q.oscillating ? wave_fraction(s, q) : 0.0,
            q.speed_m_s.value_or(0.0)};
    // No wave or no swimming at one grid point: the fitness is 0 whatever the others do.
    if (!q.oscillating || p[k].speed_m_s < fitness::kStoppedSpeedMS) break;
  }
  const auto sc = fitness::score_coupling(p);
  m.emplace_back("fit_wave", sc.fit_wave);
  m.emplace_back("fit_speed", sc.fit_speed);
  m.emplace_back("fit_adjust", sc.fit_adjust);
  m.emplace_back("fit_freq", sc.fit_freq);
  m.emplace_back("fit_lag", sc.fit_lag);
  for (size_t k = 0; k < p.size(); ++k) {
    const std::string pre = "g" + std::to_string(k) + ".";
    m.emplace_back(pre + "f_hz", p[k].frequency_hz);
    m.emplace_back(pre + "lag", p[k].phase_lag_per_segment);
    m.emplace_back(pre + "wave", p[k].wave_fraction);
    m.emplace_back(pre + "speed_m_s", p[k].speed_m_s);
  }
  m.emplace_back("v_max_m_s", sc.v_max_m_s);
  m.emplace_back("runs", static_cast<double>(runs));
  m.emplace_back("stopped_early", static_cast<double>(early));
  return {sc.fitness, std::move(m), false, ""};
}

// Stage (c)'s open water: the barrier switched off, 10 s, speed over the last 5 s (the still-water
// speed is steady after about 5 s, docs/reproduction.md §3).
Scene open_water(Scene s) {
  s.medium.water.counter_flow.enabled = false;
  s.simulation.duration_s = 10.0;
  s.analysis.settle_s = 5.0;
  return s;
}

ga::EvaluationResult evaluate_feedback(const Scene& s0, double v_no_feedback) {
  Metrics m;
  m.reserve(24);  // also keeps GCC 12 from a false -Warray-bounds on the first emplace_back
  Run open = run_scene(open_water(s0));
  if (open.summary.diverged) return diverged(open, m, "open water");
  const double v_fb = open.summary.speed_m_s.value_or(0.0);
  m.emplace_back("v_open_feedback_m_s", v_fb);
  m.emplace_back("v_open_no_feedback_m_s", v_no_feedback);
  if (!open.summary.oscillating || v_fb < fitness::kStoppedSpeedMS) {
    m.emplace_back("stopped_early", 1.0);
    return {0.0, std::move(m), false, ""};
  }
  Scene b = s0;
  b.medium.water.counter_flow.speed_m_s = fitness::kFlowFactor * v_no_feedback;
  Experiment e(b);
  ExperimentResult res = e.run();
  Summary q = summarise(e.scene(), res);
  if (q.diverged) return diverged(Run{q, false, res.simulated_s}, m, "barrier");
  const auto& loc = res.locomotion;
  const auto& flow = b.medium.water.counter_flow;
  const double x_goal = flow.x_start_m + flow.width_m;
  // Progress of the centre of mass at the end of the run: 0 one band width before the band's
  // near edge, 0.5 at it, 1 at its far edge (crossed). Measured from a fixed place, not from the
  // position at settle_s, which a fast swimmer has already passed the band by.
  double progress = 0.0;
  if (loc) progress = (loc->com_end_x_m - (flow.x_start_m - flow.width_m)) / (2.0 * flow.width_m);
  // A run that ended before settling has no heading: it counts as turned around.
  const double heading = q.heading_change_rad.value_or(std::numbers::pi);
  const auto sc = fitness::score_feedback(progress, heading, v_fb, v_no_feedback);
  m.emplace_back("flow_m_s", flow.speed_m_s);
  m.emplace_back("progress", progress);
  m.emplace_back("crossed", loc && loc->com_end_x_m > x_goal ? 1.0 : 0.0);
  m.emplace_back("com_end_x_m", loc ? loc->com_end_x_m : 0.0);
  m.emplace_back("heading_change_rad", heading);
  m.emplace_back("fit_progress", sc.fit_progress);
  m.emplace_back("fit_heading", sc.fit_heading);
  m.emplace_back("fit_speed", sc.fit_speed);
  m.emplace_back("stopped_early", 0.0);
  return {sc.fitness, std::move(m), false, ""};
}


class StageProblem final : public ga::Problem {
 public:
  explicit StageProblem(StageDef def) : def_(std::move(def)) {
    if (def_.kind == Kind::Feedback) {
      Scene s = def_.base;
      s.cpg.edge_cell_connections.clear();
      Run r = run_scene(open_water(s));
      if (r.summary.diverged || !r.summary.oscillating || r.summary.speed_m_s.value_or(0.0) <= 0.0)
        throw SceneError(def_.spec.scene_name + ": the controller without feedback does not swim forward in open "
                                                "water, so the barrier's flow cannot be set from its speed");
      v_no_feedback_ = *r.summary.speed_m_s;
    }
  }
  std::size_t dimension() const override { return def_.genes.size(); }
  double worst_fitness() const override { return 0.0; }
  std::optional<ga::ProblemDescription> describe() const override {
    return ga::ProblemDescription{kStageProblemKind, def_.spec.to_bytes()};
  }
  ga::EvaluationResult evaluate(std::span<const double> genome) const override {
    Scene s;
    try {
      s = genome_scene(def_, genome);
      validate(s);
    } catch (const std::exception& e) {
      return {0.0, {}, true, std::string("the scene cannot be built: ") + e.what()};
    }
    switch (def_.kind) {
      case Kind::Oscillator:
      case Kind::OscillatorBio: return evaluate_oscillator(def_, s);
      case Kind::Coupling:
      case Kind::CouplingBio: return evaluate_coupling(s);
      case Kind::Feedback: return evaluate_feedback(s, v_no_feedback_);
    }
    return {0.0, {}, true, "unknown stage"};
  }

 private:
  StageDef def_;
  double v_no_feedback_ = 0.0;
};

}  // namespace

StageSpec stage_spec(std::string stage, std::vector<std::string> overrides, std::string from_genome_json) {
  StageSpec s;
  s.stage = std::move(stage);
  s.overrides = std::move(overrides);
  s.from_genome_json = std::move(from_genome_json);
  return s;
}

StageSpec resolve_stage_spec(StageSpec spec) {
  const bool walking = spec.stage == kWalkingStage;
  const auto kind = kind_of(spec.stage);
  if (!kind && !walking) {
    std::string all;
    for (const auto& n : stage_names()) all += (all.empty() ? "" : ", ") + n;
    throw SceneError(stage_error(spec.stage, "unknown stage; allowed: " + all));
  }
  if (spec.scene_toml.empty()) {
    const std::string file = walking ? "salamander_walk.toml" : default_scene_file(*kind);
    spec.scene_toml = resolved_scene_file(shipped_scene(file.c_str()));
    spec.scene_file = file;
    if (spec.scene_name.empty()) spec.scene_name = file;
  } else {
    if (spec.scene_name.empty()) spec.scene_name = "<" + spec.stage + ">";
    spec.scene_toml = resolved_scene_toml(spec.scene_toml, spec.scene_name);
  }
  if (!spec.backend) spec.backend = engine::Backend::Ode;
  if (walking && spec.levels.empty()) spec.levels = {0.3, 0.5, 0.7, 0.9};
  if (spec.from_genome_json.size() > kMaxFromGenomeBytes)
    throw SceneError(stage_error(spec.stage, "the --from genome is " + std::to_string(spec.from_genome_json.size()) +
                                                 " bytes; at most " + std::to_string(kMaxFromGenomeBytes) + " (4 MiB)"));
  return spec;
}

StageSpec stage_spec_from_files(const std::string& stage, const std::filesystem::path& scene,
                                const std::vector<std::string>& overrides, const std::filesystem::path& from,
                                std::optional<engine::Backend> backend) {
  StageSpec spec;
  spec.stage = stage;
  if (!scene.empty()) {
    spec.scene_toml = resolved_scene_file(scene);
    spec.scene_name = scene.string();
  }
  spec.overrides = overrides;
  spec.backend = backend;
  if (!from.empty()) {
    std::error_code ec;
    const auto st = std::filesystem::status(from, ec);
    if (!std::filesystem::is_regular_file(st)) throw SceneError(from.string() + ": --from: not a regular file");
    const auto size = std::filesystem::file_size(from, ec);
    if (ec || size > kMaxFromGenomeBytes)
      throw SceneError(from.string() + ": --from: " + (ec ? ec.message() : std::to_string(size) + " bytes") +
                       "; a genome file may be at most " + std::to_string(kMaxFromGenomeBytes) + " bytes (4 MiB)");
    spec.from_genome_json = read_text(from);
    GenomeFile::from_json(spec.from_genome_json, from.string());  // its own errors name the file
  }
  return resolve_stage_spec(std::move(spec));
}

std::vector<std::string> stage_names() {
  return {"oscillator", "coupling", "feedback", "oscillator_bio", "coupling_bio", kWalkingStage};
}

std::string stage_backends_text() { return "ode for every stage"; }

// The walking stage lives in problem_walking.cpp; these entry points hand it over.
std::vector<GeneSpec> stage_genes(const StageSpec& spec) {
  if (spec.stage == kWalkingStage) return walking_stage_genes(spec);
  return make_def(spec).genes;
}

std::unique_ptr<ga::Problem> make_stage_problem(const StageSpec& spec) {
  if (spec.stage == kWalkingStage) return make_walking_stage_problem(spec);
  return std::make_unique<StageProblem>(make_def(spec));
}

ga::ProblemFactory stage_problem_factory() {
  return [](const std::string& data) { return make_stage_problem(StageSpec::from_bytes(data)); };
}

ga::GaParameters stage_ga_defaults(const std::string& stage) {
  if (stage == kWalkingStage) {
    // [P] "small populations", two-digit numbers not recovered; the scale of the Table 1 batch
    // (docs/evolution.md section 4.3) [I].
    ga::GaParameters p;
    p.population = 30;
    p.children = 30;
    p.generations = 12;
    return p;
  }
  auto kind = kind_of(stage);
  if (!kind) throw SceneError(stage_error(stage, "unknown stage"));
  ga::GaParameters p;
  switch (*kind) {
    case Kind::Oscillator:
    case Kind::OscillatorBio: p.population = 100; p.children = 100; p.generations = 100; break;
    case Kind::Coupling:
    case Kind::CouplingBio: p.population = 30; p.children = 30; p.generations = 30; break;
    case Kind::Feedback: p.population = 20; p.children = 20; p.generations = 20; break;
  }
  return p;
}

// --- The stage spec and best.json as JSON ---
namespace {
using nlohmann::json;
using ojson = nlohmann::ordered_json;

constexpr const char* kSpecFormat = "animat.stage-spec";
constexpr std::uint64_t kSpecVersion = 2;  // version 1 was a length-prefixed text
constexpr const char* kGenomeFormat = "animat.genome";
constexpr std::uint64_t kGenomeVersion = 2;  // version 2: the spec self-contained

[[noreturn]] void bad(const std::string& name, const std::string& field, const std::string& what) {
  throw SceneError(name + ": " + field + ": " + what);
}

std::string at(const std::string& where, const char* key) { return where.empty() ? key : where + "." + key; }

const json& field(const json& j, const char* key, const std::string& name, const std::string& where,
                  json::value_t type) {
  auto it = j.find(key);
  const std::string f = at(where, key);
  if (it == j.end()) bad(name, f, "missing");
  const bool number = type == json::value_t::number_float;
  const bool ok = number ? it->is_number() : type == json::value_t::number_unsigned ? it->is_number_unsigned()
                                                                                     : it->type() == type;
  if (!ok) bad(name, f, std::string("wrong type (") + it->type_name() + ")");
  return *it;
}

double finite(const json& j, const char* key, const std::string& name, const std::string& where) {
  auto it = j.find(key);
  if (it != j.end() && (it->is_null() || it->is_string())) bad(name, at(where, key), "not a finite number");
  const double v = field(j, key, name, where, json::value_t::number_float).get<double>();
  if (!std::isfinite(v)) bad(name, at(where, key), "not a finite number");
  return v;
}

// Any double, the non-finite ones as the strings "nan", "inf", "-inf" (JSON has no such numbers).
json any_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}
double any_number(const json& j, const char* key, const std::string& name, const std::string& where) {
  auto it = j.find(key);
  if (it != j.end() && it->is_string()) {
    const auto& t = it->get_ref<const std::string&>();
    if (t == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (t == "inf") return std::numeric_limits<double>::infinity();
    if (t == "-inf") return -std::numeric_limits<double>::infinity();
    bad(name, at(where, key), "\"" + t.substr(0, 40) + "\" is neither a number nor \"nan\", \"inf\", \"-inf\"");
  }
  return field(j, key, name, where, json::value_t::number_float).get<double>();
}

std::string text(const json& j, const char* key, const std::string& name, const std::string& where) {
  return field(j, key, name, where, json::value_t::string).get<std::string>();
}

json parse_json(const std::string& text_in, const std::string& name) {
  try {
    return json::parse(text_in);
  } catch (const json::parse_error& e) {
    bad(name, "(file)", std::string("not valid JSON (truncated?): ") + e.what());
  } catch (const json::out_of_range& e) {
    // A number too large for a double (1e999) is refused by the parser as out_of_range, not parse_error.
    bad(name, "(file)", std::string("a number out of range: ") + e.what());
  }
}

void check_format(const json& j, const char* format, std::uint64_t version, const std::string& name,
                  const std::string& where) {
  if (!j.is_object()) bad(name, where.empty() ? "(file)" : where, "not a JSON object");
  if (text(j, "format", name, where) != format) bad(name, at(where, "format"), std::string("not \"") + format + "\"");
  const auto v = field(j, "version", name, where, json::value_t::number_unsigned).get<std::uint64_t>();
  if (v != version)
    bad(name, at(where, "version"), "version " + std::to_string(v) + "; this animat reads version " +
                                        std::to_string(version) + " (rewrite the file with the command that made it)");
}

ojson spec_json(const StageSpec& s) {
  ojson j;
  j["format"] = kSpecFormat;
  j["version"] = kSpecVersion;
  j["stage"] = s.stage;
  j["scene"] = {{"name", s.scene_name}, {"file", s.scene_file}, {"toml", s.scene_toml}};
  j["overrides"] = s.overrides;
  j["backend"] = s.backend ? ojson(engine::to_string(*s.backend)) : ojson(nullptr);
  j["from_genome"] = s.from_genome_json;
  j["settings"] = {{"levels", s.levels},
                   {"gene_ranges", {{"inhibitory_max", s.ranges.inhibitory_max}, {"excitatory_max", s.ranges.excitatory_max}}},
                   {"fitness", {{"floor", s.fitness.floor},
                                {"speed_full_m_s", s.fitness.speed_full_m_s},
                                {"range_full_m_s", s.fitness.range_full_m_s},
                                {"ground_full_fraction", s.fitness.ground_full_fraction}}}};
  return j;
}

StageSpec spec_of_json(const json& j, const std::string& name, const std::string& where) {
  check_format(j, kSpecFormat, kSpecVersion, name, where);
  StageSpec s;
  s.stage = text(j, "stage", name, where);
  const std::string sw = at(where, "scene");
  const json& scene = field(j, "scene", name, where, json::value_t::object);
  s.scene_name = text(scene, "name", name, sw);
  s.scene_file = text(scene, "file", name, sw);
  s.scene_toml = text(scene, "toml", name, sw);
  const json& ov = field(j, "overrides", name, where, json::value_t::array);
  for (size_t i = 0; i < ov.size(); ++i) {
    if (!ov[i].is_string()) bad(name, at(where, "overrides") + "[" + std::to_string(i) + "]", "not a string");
    s.overrides.push_back(ov[i].get<std::string>());
  }
  auto be = j.find("backend");
  if (be == j.end()) bad(name, at(where, "backend"), "missing");
  if (!be->is_null()) {
    if (!be->is_string()) bad(name, at(where, "backend"), "not a string or null");
    const auto& v = be->get_ref<const std::string&>();
    if (v == "ode") s.backend = engine::Backend::Ode;
    else if (v == "reference") s.backend = engine::Backend::Reference;
    else bad(name, at(where, "backend"), "\"" + v.substr(0, 40) + "\"; allowed: \"ode\", \"reference\", null");
  }
  s.from_genome_json = text(j, "from_genome", name, where);
  if (s.from_genome_json.size() > kMaxFromGenomeBytes)
    bad(name, at(where, "from_genome"), std::to_string(s.from_genome_json.size()) + " bytes; at most " +
                                           std::to_string(kMaxFromGenomeBytes) + " (4 MiB)");
  const std::string tw = at(where, "settings");
  const json& st = field(j, "settings", name, where, json::value_t::object);
  const json& lv = field(st, "levels", name, tw, json::value_t::array);
  for (size_t i = 0; i < lv.size(); ++i) {
    if (!lv[i].is_number() || !std::isfinite(lv[i].get<double>()))
      bad(name, tw + ".levels[" + std::to_string(i) + "]", "not a finite number");
    s.levels.push_back(lv[i].get<double>());
  }
  const json& r = field(st, "gene_ranges", name, tw, json::value_t::object);
  s.ranges.inhibitory_max = finite(r, "inhibitory_max", name, tw + ".gene_ranges");
  s.ranges.excitatory_max = finite(r, "excitatory_max", name, tw + ".gene_ranges");
  const std::string fw = tw + ".fitness";
  const json& f = field(st, "fitness", name, tw, json::value_t::object);
  s.fitness.floor = finite(f, "floor", name, fw);
  s.fitness.speed_full_m_s = finite(f, "speed_full_m_s", name, fw);
  s.fitness.range_full_m_s = finite(f, "range_full_m_s", name, fw);
  s.fitness.ground_full_fraction = finite(f, "ground_full_fraction", name, fw);
  return s;
}
}  // namespace

std::string StageSpec::to_bytes() const { return spec_json(*this).dump() + "\n"; }

StageSpec StageSpec::from_bytes(const std::string& bytes) {
  return spec_of_json(parse_json(bytes, "stage spec"), "stage spec", "");
}

std::string GenomeFile::to_json() const {
  ojson j;
  j["format"] = kGenomeFormat;
  j["version"] = kGenomeVersion;
  j["stage"] = stage;
  ojson g = ojson::array();
  for (size_t i = 0; i < genes.size(); ++i)
    g.push_back({{"name", genes[i].name}, {"target", genes[i].target}, {"min", genes[i].min},
                 {"max", genes[i].max}, {"unit", genes[i].unit},
                 {"value", i < genome.size() ? genes[i].value(genome[i]) : 0.0}});
  j["genes"] = g;
  j["genome"] = genome;
  j["fitness"] = fitness;
  ojson m = ojson::array();
  for (const auto& [k, v] : metrics) m.push_back({{"name", k}, {"value", any_number(v)}});
  j["metrics"] = m;
  j["failed"] = failed;
  j["failure"] = failure;
  j["spec"] = spec_json(spec);
  j["seed"] = seed;
  j["generation"] = generation;
  return j.dump(2) + "\n";
}

GenomeFile GenomeFile::from_json(const std::string& text_in, const std::string& name) {
  const json j = parse_json(text_in, name);
  check_format(j, kGenomeFormat, kGenomeVersion, name, "");
  GenomeFile f;
  f.stage = text(j, "stage", name, "");
  const auto known = stage_names();
  if (std::find(known.begin(), known.end(), f.stage) == known.end()) bad(name, "stage", "unknown stage \"" + f.stage + "\"");
  const json& genes = field(j, "genes", name, "", json::value_t::array);
  for (size_t i = 0; i < genes.size(); ++i) {
    const std::string w = "genes[" + std::to_string(i) + "]";
    if (!genes[i].is_object()) bad(name, w, "not an object");
    GeneSpec g{text(genes[i], "name", name, w), text(genes[i], "target", name, w), finite(genes[i], "min", name, w),
               finite(genes[i], "max", name, w), text(genes[i], "unit", name, w)};
    finite(genes[i], "value", name, w);
    f.genes.push_back(std::move(g));
  }
  const json& genome = field(j, "genome", name, "", json::value_t::array);
  for (size_t i = 0; i < genome.size(); ++i) {
    const std::string w = "genome[" + std::to_string(i) + "]";
    if (!genome[i].is_number()) bad(name, w, "not a number");
    const double v = genome[i].get<double>();
    if (!(v >= ga::kGeneMin && v <= ga::kGeneMax)) bad(name, w, std::to_string(v) + " is outside [0, 1]");
    f.genome.push_back(v);
  }
  f.fitness = finite(j, "fitness", name, "");
  const json& metrics = field(j, "metrics", name, "", json::value_t::array);
  for (size_t i = 0; i < metrics.size(); ++i) {
    const std::string w = "metrics[" + std::to_string(i) + "]";
    if (!metrics[i].is_object()) bad(name, w, "not an object");
    // A metric the run could not measure (the lag of a segment that does not oscillate) is NaN,
    // written "nan"; it reads back as NaN.
    const std::string metric = text(metrics[i], "name", name, w);
    f.metrics.emplace_back(metric, any_number(metrics[i], "value", name, w));
  }
  f.failed = field(j, "failed", name, "", json::value_t::boolean).get<bool>();
  f.failure = text(j, "failure", name, "");
  f.spec = spec_of_json(field(j, "spec", name, "", json::value_t::object), name, "spec");
  f.seed = field(j, "seed", name, "", json::value_t::number_unsigned).get<std::uint64_t>();
  f.generation = field(j, "generation", name, "", json::value_t::number_unsigned).get<std::uint64_t>();
  if (f.spec.stage != f.stage) bad(name, "spec.stage", "\"" + f.spec.stage + "\" differs from stage \"" + f.stage + "\"");
  if (f.spec.scene_toml.empty()) bad(name, "spec.scene.toml", "empty: a genome file holds its scene's text");
  std::vector<GeneSpec> expected;
  try {
    expected = stage_genes(f.spec);
  } catch (const SceneError& e) {
    bad(name, "spec", std::string("the stage cannot be rebuilt: ") + e.what());
  }
  if (f.genome.size() != expected.size())
    bad(name, "genome", std::to_string(f.genome.size()) + " genes; stage " + f.stage + " has " +
                            std::to_string(expected.size()));
  if (f.genes != expected) bad(name, "genes", "do not match the genes of stage " + f.stage + " for this spec");
  return f;
}

GenomeFile GenomeFile::read(const std::filesystem::path& file) {
  return from_json(read_text(file), file.string());
}

Scene scene_for_genome(const GenomeFile& file) {
  if (file.stage == kWalkingStage) return walking_scene_for_genome(file);
  StageDef d = make_def(file.spec);
  Scene s = genome_scene(d, file.genome);
  if (d.kind == Kind::Coupling || d.kind == Kind::CouplingBio) {
    s.drive.global = fitness::kCouplingGrid[0].global;
    s.drive.extra = fitness::kCouplingGrid[0].extra;
  } else if (d.kind == Kind::Oscillator || d.kind == Kind::OscillatorBio) {
    s.drive.global = fitness::kOscillatorReferenceDrive;
  }
  validate(s);
  return s;
}

void apply_genome(Scene& scene, const GenomeFile& file) {
  const Scene evolved = scene_for_genome(file);
  // A chain's evolved extents would be dropped silently by a one-segment scene.
  if (evolved.cpg.segments > 1 && scene.cpg.segments == 1)
    throw SceneError(scene.path.string() + ": neural.segments = 1: the " + file.stage + " genome is a " +
                     std::to_string(evolved.cpg.segments) + "-segment controller (its extents need a chain)");
  if (file.stage == kWalkingStage) {
    // A walking genome is its walking connections on the swimming controller it was evolved on:
    // both replace the scene's, so one controller walks and (on a swimming scene) swims.
    if (scene.controller != ControllerKind::Salamander)
      throw SceneError(scene.path.string() + ": controller.kind: a walking genome needs controller.kind = "
                                             "\"salamander\" (e.g. scenes/salamander_walk.toml)");
    scene.walking.connections = evolved.walking.connections;
  }
  apply_network(scene, evolved);
  validate(scene);
}


std::string network_toml(const neural::CpgParams& cpg) {
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  std::string t = "\n[neural.drive_weight]\n";
  for (std::size_t i = 0; i < kTargets.size(); ++i) t += unit_name(kTargets[i]) + " = " + num(cpg.drive_weight[i]) + "\n";
  for (const auto& c : cpg.connections) {
    t += "\n[[neural.connections]]\nfrom = \"" + unit_name(c.from) + "\"\nto = \"" + unit_name(c.to) +
         "\"\ncontralateral = " + (c.contralateral ? "true" : "false") + "\nweight = " + num(c.weight) +
         "\nrostral_extent = " + std::to_string(c.rostral_extent) + "\ncaudal_extent = " +
         std::to_string(c.caudal_extent) + "\n";
  }
  if (!cpg.edge_cell_connections.empty()) t += "\n[neural.edge_cells]\ngain_per_m = " + num(cpg.edge_cell_gain_per_m) + "\n";
  for (const auto& c : cpg.edge_cell_connections) {
    t += "\n[[neural.edge_cells.connections]]\nto = \"" + unit_name(c.to) + "\"\ncontralateral = " +
         (c.contralateral ? "true" : "false") + "\nweight = " + num(c.weight) + "\nrostral_extent = " +
         std::to_string(c.rostral_extent) + "\ncaudal_extent = " + std::to_string(c.caudal_extent) + "\n";
  }
  return t;
}

std::string genome_scene_toml(const GenomeFile& file, const std::string& name) {
  if (file.stage == kWalkingStage)
    throw SceneError(name + ": stage walking: a walking controller's scene is written by `animat table1` "
                            "(runNN/walking.toml)");
  const auto kind = kind_of(file.stage);
  if (!kind) throw SceneError(name + ": " + stage_error(file.stage, "unknown"));
  // The network alone fits only the scene it was evolved on; a scene of the user's own is not in
  // the shipped folder to be named as a base.
  if (file.spec.scene_file.empty() || !file.spec.overrides.empty())
    throw SceneError(name + ": spec: the genome was evolved on a scene of its own (--scene or --set); only a genome "
                            "evolved on the stage's built-in scene can be written as a scene based on it");
  const Scene s = scene_for_genome(file);
  char buf[160];
  std::snprintf(buf, sizeof buf, "seed %llu, generation %llu, fitness %.6g",
                static_cast<unsigned long long>(file.seed), static_cast<unsigned long long>(file.generation),
                file.fitness);
  // The file name alone: a scene file is shipped, and the folder it was made in is not its business.
  std::string t = "# The evolved " + file.stage + " controller of " + std::filesystem::path(name).filename().string() + " (" + buf +
                  "): its network on the stage's scene.\n# Written by `animat simulate --genome FILE --save-scene OUT` "
                  "(docs/evolution.md).\n";
  t += "base = \"" + file.spec.scene_file + "\"\n";
  t += "description = \"Evolved " + file.stage + " controller (" + buf + ")\"\n";
  return t + network_toml(s.cpg);
}

}  // namespace animat::scenes
