// The stage problems: genes → scene, scene → runs, runs → fitness (docs/evolution.md section 2).
#include "animat/scenes/problem.hpp"

#include "animat/scenes/walking_problem.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "animat/ga/number_text.hpp"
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
  // The swimming stages run on the reference mechanics: it solves the same equations as ODE to
  // round-off (speeds within 6e-15, docs/reproduction.md §4) at 2.6× the speed
  // (docs/performance.md "Closed loop"). A user's override (mechanics.backend) still wins.
  if (kind != Kind::Oscillator && kind != Kind::OscillatorBio) s.backend = engine::Backend::Reference;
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
  d.spec = spec_in;
  auto kind = kind_of(spec_in.stage);
  if (!kind) {
    std::string all;
    for (const auto& n : stage_names()) all += (all.empty() ? "" : ", ") + n;
    throw SceneError(stage_error(spec_in.stage, "unknown stage; allowed: " + all));
  }
  d.kind = *kind;
  if (d.spec.scene_toml.empty()) {
    auto file = shipped_scene(default_scene_file(d.kind));
    d.spec.scene_toml = read_text(file);
    if (d.spec.scene_name.empty()) d.spec.scene_name = file.string();
  }
  if (d.spec.scene_name.empty()) d.spec.scene_name = "<" + d.spec.stage + ">";
  d.base = parse_scene(d.spec.scene_toml, d.spec.scene_name);
  stage_timing(d.kind, d.base);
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

// --- plain text of a StageSpec: "animat.stage-spec 1\n" then length-prefixed fields. ---
void put(std::string& out, const std::string& field) {
  out += std::to_string(field.size());
  out += ':';
  out += field;
  out += '\n';
}

std::string take(const std::string& in, size_t& pos, const char* what) {
  const size_t colon = in.find(':', pos);
  if (colon == std::string::npos || colon == pos || colon - pos > 12)
    throw SceneError("stage spec: " + std::string(what) + ": truncated or corrupted");
  size_t n = 0;
  for (size_t i = pos; i < colon; ++i) {
    if (in[i] < '0' || in[i] > '9') throw SceneError("stage spec: " + std::string(what) + ": bad length");
    n = n * 10 + static_cast<size_t>(in[i] - '0');
  }
  if (colon + 1 + n + 1 > in.size() || in[colon + 1 + n] != '\n')
    throw SceneError("stage spec: " + std::string(what) + ": truncated or corrupted");
  pos = colon + 1 + n + 1;
  return in.substr(colon + 1, n);
}

constexpr const char* kSpecMagic = "animat.stage-spec 1\n";

}  // namespace

std::string StageSpec::to_bytes() const {
  std::string out = kSpecMagic;
  put(out, stage);
  put(out, scene_toml);
  put(out, scene_name);
  put(out, std::to_string(overrides.size()));
  for (const auto& o : overrides) put(out, o);
  put(out, from_genome_json);
  // Written only when set, so a spec of the stage's own levels keeps its bytes.
  if (!levels.empty()) {
    put(out, "levels " + std::to_string(levels.size()));
    for (const double v : levels) put(out, ga::exact_text(v));
  }
  return out;
}

StageSpec StageSpec::from_bytes(const std::string& bytes) {
  if (bytes.rfind(kSpecMagic, 0) != 0) throw SceneError("stage spec: not an animat.stage-spec 1 text");
  size_t pos = std::char_traits<char>::length(kSpecMagic);
  StageSpec s;
  s.stage = take(bytes, pos, "stage");
  s.scene_toml = take(bytes, pos, "scene_toml");
  s.scene_name = take(bytes, pos, "scene_name");
  const std::string count = take(bytes, pos, "overrides");
  if (count.empty() || count.size() > 6 || count.find_first_not_of("0123456789") != std::string::npos)
    throw SceneError("stage spec: overrides: bad count");
  const size_t n = std::stoul(count);
  for (size_t i = 0; i < n; ++i) s.overrides.push_back(take(bytes, pos, "overrides"));
  s.from_genome_json = take(bytes, pos, "from_genome_json");
  if (pos != bytes.size()) {
    const std::string head = take(bytes, pos, "levels");
    const auto sp = head.find(' ');
    const std::string levels = sp == std::string::npos ? "" : head.substr(sp + 1);
    if (head.substr(0, sp) != "levels" || levels.empty() || levels.size() > 6 ||
        levels.find_first_not_of("0123456789") != std::string::npos)
      throw SceneError("stage spec: trailing bytes after from_genome_json");
    for (size_t i = 0, nl = std::stoul(levels); i < nl; ++i) {
      const std::string t = take(bytes, pos, "levels");
      double v = 0.0;
      const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
      if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(v))
        throw SceneError("stage spec: levels: '" + t + "' is not a finite number");
      s.levels.push_back(v);
    }
  }
  if (pos != bytes.size()) throw SceneError("stage spec: trailing bytes after levels");
  return s;
}

std::vector<std::string> stage_names() {
  return {"oscillator", "coupling", "feedback", "oscillator_bio", "coupling_bio", kWalkingStage};
}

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

// --- best.json ---
namespace {
using nlohmann::json;

[[noreturn]] void bad(const std::string& name, const std::string& field, const std::string& what) {
  throw SceneError(name + ": " + field + ": " + what);
}

const json& field(const json& j, const char* key, const std::string& name, const std::string& where,
                  json::value_t type) {
  auto it = j.find(key);
  const std::string f = where.empty() ? key : where + "." + key;
  if (it == j.end()) bad(name, f, "missing");
  const bool number = type == json::value_t::number_float;
  const bool ok = number ? it->is_number() : type == json::value_t::number_unsigned ? it->is_number_unsigned()
                                                                                     : it->type() == type;
  if (!ok) bad(name, f, std::string("wrong type (") + it->type_name() + ")");
  return *it;
}

double finite(const json& j, const char* key, const std::string& name, const std::string& where) {
  // NaN and infinities are written as null by the JSON library, so they arrive here as "wrong type".
  auto it = j.find(key);
  const std::string f = where.empty() ? key : where + "." + key;
  if (it != j.end() && it->is_null()) bad(name, f, "not a finite number (NaN or infinite)");
  const double v = field(j, key, name, where, json::value_t::number_float).get<double>();
  if (!std::isfinite(v)) bad(name, f, "not a finite number");
  return v;
}

std::string text(const json& j, const char* key, const std::string& name, const std::string& where) {
  return field(j, key, name, where, json::value_t::string).get<std::string>();
}
}  // namespace

std::string GenomeFile::to_json() const {
  json j;
  j["format"] = "animat.genome";
  j["version"] = 1;
  j["stage"] = stage;
  json g = json::array();
  for (size_t i = 0; i < genes.size(); ++i)
    g.push_back({{"name", genes[i].name}, {"target", genes[i].target}, {"min", genes[i].min},
                 {"max", genes[i].max}, {"unit", genes[i].unit},
                 {"value", i < genome.size() ? genes[i].value(genome[i]) : 0.0}});
  j["genes"] = g;
  j["genome"] = genome;
  j["fitness"] = fitness;
  json m = json::array();
  for (const auto& [k, v] : metrics) m.push_back({{"name", k}, {"value", v}});
  j["metrics"] = m;
  j["failed"] = failed;
  j["failure"] = failure;
  j["spec"] = {{"stage", spec.stage}, {"scene_toml", spec.scene_toml}, {"scene_name", spec.scene_name},
               {"overrides", spec.overrides}, {"from_genome_json", spec.from_genome_json}};
  if (!spec.levels.empty()) j["spec"]["levels"] = spec.levels;
  j["seed"] = seed;
  j["generation"] = generation;
  return j.dump(2) + "\n";
}

GenomeFile GenomeFile::from_json(const std::string& text_in, const std::string& name) {
  json j;
  try {
    j = json::parse(text_in);
  } catch (const json::parse_error& e) {
    bad(name, "(file)", std::string("not valid JSON (truncated?): ") + e.what());
  } catch (const json::out_of_range& e) {
    // A number too large for a double (1e999) is refused by the parser as out_of_range, not parse_error.
    bad(name, "(file)", std::string("a number out of range: ") + e.what());
  }
  if (!j.is_object()) bad(name, "(file)", "not a JSON object");
  if (text(j, "format", name, "") != "animat.genome") bad(name, "format", "not \"animat.genome\"");
  if (field(j, "version", name, "", json::value_t::number_unsigned).get<std::uint64_t>() != 1)
    bad(name, "version", "only version 1 is known");
  GenomeFile f;
  f.stage = text(j, "stage", name, "");
  if (!kind_of(f.stage) && f.stage != kWalkingStage) bad(name, "stage", "unknown stage \"" + f.stage + "\"");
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
    if (genome[i].is_null()) bad(name, w, "not a finite number (NaN or infinite)");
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
    // which JSON writes as null; it reads back as NaN. Every other value must be finite.
    const std::string metric = text(metrics[i], "name", name, w);
    const bool unmeasured = metrics[i].contains("value") && metrics[i]["value"].is_null();
    f.metrics.emplace_back(metric, unmeasured ? std::numeric_limits<double>::quiet_NaN() : finite(metrics[i], "value", name, w));
  }
  f.failed = field(j, "failed", name, "", json::value_t::boolean).get<bool>();
  f.failure = text(j, "failure", name, "");
  const json& spec = field(j, "spec", name, "", json::value_t::object);
  f.spec.stage = text(spec, "stage", name, "spec");
  f.spec.scene_toml = text(spec, "scene_toml", name, "spec");
  f.spec.scene_name = text(spec, "scene_name", name, "spec");
  const json& ov = field(spec, "overrides", name, "spec", json::value_t::array);
  for (size_t i = 0; i < ov.size(); ++i) {
    if (!ov[i].is_string()) bad(name, "spec.overrides[" + std::to_string(i) + "]", "not a string");
    f.spec.overrides.push_back(ov[i].get<std::string>());
  }
  f.spec.from_genome_json = text(spec, "from_genome_json", name, "spec");
  if (spec.contains("levels")) {
    const json& lv = field(spec, "levels", name, "spec", json::value_t::array);
    for (size_t i = 0; i < lv.size(); ++i) {
      if (!lv[i].is_number() || !std::isfinite(lv[i].get<double>()))
        bad(name, "spec.levels[" + std::to_string(i) + "]", "not a finite number");
      f.spec.levels.push_back(lv[i].get<double>());
    }
  }
  f.seed = field(j, "seed", name, "", json::value_t::number_unsigned).get<std::uint64_t>();
  f.generation = field(j, "generation", name, "", json::value_t::number_unsigned).get<std::uint64_t>();
  if (f.spec.stage != f.stage) bad(name, "spec.stage", "\"" + f.spec.stage + "\" differs from stage \"" + f.stage + "\"");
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
  if (!file.spec.scene_toml.empty() || !file.spec.overrides.empty())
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
  t += "base = \"" + std::string(default_scene_file(*kind)) + "\"\n";
  t += "description = \"Evolved " + file.stage + " controller (" + buf + ")\"\n";
  return t + network_toml(s.cpg);
}

}  // namespace animat::scenes
