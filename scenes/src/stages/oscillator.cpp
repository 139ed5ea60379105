// Stage (a), the segmental oscillator (paper section 3.1): every connection between the segment's
// interneuron types and onto the MNs, each source type's sign, and the drive weights evolved on
// one segment at four drive levels. docs/evolution.md section 2.1.
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "animat/scenes/fitness.hpp"
#include "common.hpp"

namespace animat::scenes::evolution {
namespace {

// A connection's gene maps onto [kAbsentWeight, kMaxWeight]; at or below 0 the connection is
// absent, above it the value is the weight's magnitude (Ekeberg's smallest, 0.4, EIN → EIN, is
// representable). A random genome so lacks a quarter of its 24 connections, and the GA removes
// one by a gene below 0.25 [I].
constexpr double kAbsentWeight = -5.0;
constexpr std::size_t kWeightGenes = kInterneurons.size() * kTargets.size() * 2;
// An interneuron type is active, takes part in the oscillation, when some unit of it exceeds this
// output (1 % of the largest, u ≤ 1) after settling at a level where the segment oscillates [I]: the
// paper's "number of neurons active in the creation of oscillations" (section 3.1).
constexpr double kFiringOutput = 0.01;

ga::EvaluationResult evaluate_oscillator(const Scene& s0, bool count_connections,
                                         const fitness::OscillatorFitnessParams& params);

// The interneurons a segment's wiring uses, both sides counted (the paper's "4 interneurons" of
// section 3.1 are two types on each side): a type is wired in when it receives input (drive or a
// connection) and projects to the MNs or to another wired interneuron. A fixed point from the MNs
// backwards. A wired type may still never fire (kFiringOutput counts those that do).
int wired_interneurons(const Scene& s) {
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

const neural::SegmentConnection* find_connection(const Scene& s, UnitType from, UnitType to, bool contra) {
  for (const auto& c : s.cpg.connections)
    if (c.from == from && c.to == to && c.contralateral == contra) return &c;
  return nullptr;
}

std::vector<GeneSpec> oscillator_genes() {
  std::vector<GeneSpec> g;
  for (UnitType from : kInterneurons)
    for (UnitType to : kTargets)
      for (bool contra : {false, true}) {
        neural::SegmentConnection c{from, to, contra, 0.0, 0, 0};
        g.push_back(gene("w." + conn_name(c),
                         "|weight| of neural.connections " + conn_name(c) + " (absent at or below 0)", kAbsentWeight,
                         kMaxWeight, "1"));
      }
  for (UnitType from : kInterneurons)
    g.push_back(gene("sign." + unit_name(from),
                     "sign of every " + unit_name(from) + " output: inhibitory below 0.5, excitatory from 0.5", 0.0,
                     1.0, "1"));
  add_drive_genes(g);
  return g;
}

class OscillatorModel final : public OscillatorRunsModel {
 public:
  OscillatorModel(StageSpec spec, Scene base, std::vector<GeneSpec> genes)
      : OscillatorRunsModel(std::move(spec), std::move(base), std::move(genes), true) {}

  Scene decode(std::span<const double> genome) const override {
    check_size(genome);
    Scene s = base();
    auto v = [&](size_t i) { return genes()[i].value(genome[i]); };
    std::vector<neural::SegmentConnection> conns;
    size_t k = 0;
    for (size_t fi = 0; fi < kInterneurons.size(); ++fi)
      for (UnitType to : kTargets)
        for (bool contra : {false, true}) {
          const double w = v(k++);
          const double sign = genome[kWeightGenes + fi] < 0.5 ? -1.0 : 1.0;
          if (w > 0.0) conns.push_back({kInterneurons[fi], to, contra, sign * w, 0, 0});
        }
    decode_drive(*this, genome, kWeightGenes + kInterneurons.size(), s);
    s.cpg.connections = std::move(conns);
    return s;
  }

  // An absent connection is gene 0 (weight −5); a type's sign is its first connection's
  // (excitatory for a type without any).
  ga::Genome encode(const Scene& scene) const override {
    ga::Genome g(genes().size(), 0.0);
    size_t k = 0;
    for (UnitType from : kInterneurons)
      for (UnitType to : kTargets)
        for (bool contra : {false, true}) {
          if (const auto* c = find_connection(scene, from, to, contra)) g[k] = gene_of(genes()[k], std::abs(c->weight));
          ++k;
        }
    for (UnitType from : kInterneurons) {
      const auto c = std::find_if(scene.cpg.connections.begin(), scene.cpg.connections.end(),
                                  [&](const auto& x) { return x.from == from && x.weight != 0.0; });
      g[k++] = c != scene.cpg.connections.end() && c->weight < 0.0 ? 0.0 : 1.0;
    }
    encode_drive(*this, scene, k, g);
    return g;
  }
};

class OscillatorStage final : public LampreyStage {
 public:
  OscillatorStage() : LampreyStage("oscillator", "ekeberg_segment.toml", StageSceneKind::Segment, 100, 100) {}
  std::vector<StageSetting> settings() const override { return oscillator_settings(true); }
  std::unique_ptr<StageModel> build(const StageSpec& spec, const Scene* from) const override {
    Scene base = lamprey_base(spec, from, oscillator_run_lengths());
    check_one_segment(base, spec);
    validate(base);
    return std::make_unique<OscillatorModel>(spec, std::move(base), oscillator_genes());
  }
};

}  // namespace

RunLengths oscillator_run_lengths() { return {4.0, 1.0, 0.7}; }  // calibration covers one cycle at 1.5 Hz

std::vector<StageSetting> oscillator_settings(bool count_connections) {
  const fitness::OscillatorFitnessParams d;
  std::vector<StageSetting> s{{"range_full_hz", d.range_full_hz, 1.0, 100.0, "Hz",
                               "the rising frequency range at which fit_range reaches 1", std::nullopt},
                              {"max_frequency_hz", d.max_frequency_hz, 0.0, 1000.0, "Hz",
                               "a level oscillating faster counts as not oscillating (0: no bound)", std::nullopt}};
  if (count_connections) {
    s.push_back({"few_at_all", d.few_at_all, 0.0, 1.0, "1",
                 "fit_few with all 24 connections (1 with none, linear between)", std::nullopt});
    s.push_back({"interneuron_type_factor", d.per_type, 0.0, 1.0, "1",
                 "factor of fit_few for each interneuron type active in the oscillation (1: not counted)",
                 std::nullopt});
  }
  return s;
}

OscillatorRunsModel::OscillatorRunsModel(StageSpec spec_in, Scene base_in, std::vector<GeneSpec> genes_in,
                                         bool count_connections)
    : LampreyModel(std::move(spec_in), std::move(base_in), std::move(genes_in)), count_connections_(count_connections) {
  params_.range_full_hz = stage_setting(spec(), "range_full_hz");
  params_.max_frequency_hz = stage_setting(spec(), "max_frequency_hz");
  if (count_connections_) {
    params_.few_at_all = stage_setting(spec(), "few_at_all");
    params_.per_type = stage_setting(spec(), "interneuron_type_factor");
  }
}

void add_drive_genes(std::vector<GeneSpec>& g) {
  for (UnitType t : kTargets)
    g.push_back(gene("drive." + unit_name(t), "neural.drive_weight." + unit_name(t), 0.0, kMaxDriveWeight, "1"));
}

void decode_drive(const StageModel& m, std::span<const double> genome, std::size_t first, Scene& s) {
  for (size_t t = 0; t < kTargets.size(); ++t) s.cpg.drive_weight[t] = m.genes()[first + t].value(genome[first + t]);
}

void encode_drive(const StageModel& m, const Scene& s, std::size_t first, ga::Genome& g) {
  for (size_t t = 0; t < kTargets.size(); ++t) g[first + t] = gene_of(m.genes()[first + t], s.cpg.drive_weight[t]);
}

Scene OscillatorRunsModel::reference_scene(std::span<const double> genome) const {
  Scene s = decode(genome);
  s.drive.global = fitness::kOscillatorReferenceDrive;
  return s;
}

ga::EvaluationResult OscillatorRunsModel::run(const Scene& scene) const {
  return evaluate_oscillator(scene, count_connections_, params_);
}

void check_one_segment(const Scene& base, const StageSpec& spec) {
  if (base.cpg.segments != 1)
    throw SceneError(spec.scene_name + ": neural.segments = " + std::to_string(base.cpg.segments) + ": stage " +
                     spec.stage + " evolves one segment (neural.segments = 1)");
}

namespace {
// One genome's evaluation: the four drive levels, stopped once two oscillating levels are out of
// reach. Its runs are asked for one after the other (next, take), so that run_scene and
// run_in_lanes give the same decisions and the same result.
class OscillatorLevels {
 public:
  OscillatorLevels(const Scene& s0, bool count_connections, const fitness::OscillatorFitnessParams& params)
      : s0_(s0), count_connections_(count_connections), params_(params) {}

  std::optional<Scene> next() const {
    // Fewer than two oscillating levels score 0 whatever the rest do: stop.
    if (failed_ || k_ >= levels_.size() || oscillating_ + static_cast<int>(levels_.size() - k_) < 2)
      return std::nullopt;
    Scene s = s0_;
    s.drive.global = fitness::kOscillatorDrives[k_];
    return s;
  }

  void take(Run r) {
    ++run_count_;
    early_ += r.stopped_early ? 1 : 0;
    if (r.summary.diverged) {
      Metrics m;
      failed_ = diverged(r, std::move(m), "drive " + drive_label(fitness::kOscillatorDrives[k_]));
      return;
    }
    levels_[k_] = {r.summary.oscillating, r.summary.frequency_hz, r.summary.lr_phase};
    if (r.summary.oscillating)
      for (size_t t = 0; t < peak_.size(); ++t) peak_[t] = std::max(peak_[t], r.peak_interneuron_output[t]);
    const bool usable = r.summary.oscillating &&
                        (params_.max_frequency_hz <= 0.0 || r.summary.frequency_hz <= params_.max_frequency_hz);
    oscillating_ += usable ? 1 : 0;
    ++k_;
  }

  ga::EvaluationResult result() const {
    if (failed_) return *failed_;
    Metrics m;
    m.reserve(24);  // also keeps GCC 12 from a false -Warray-bounds on the first emplace_back
    std::size_t connections = 0;
    for (const auto& c : s0_.cpg.connections) connections += c.weight != 0.0 ? 1 : 0;
    const int interneurons = wired_interneurons(s0_);
    const int firing_types =
        static_cast<int>(std::count_if(peak_.begin(), peak_.end(), [](double u) { return u > kFiringOutput; }));
    const auto sc = fitness::score_oscillator(levels_, connections, count_connections_, firing_types, params_);
    for (size_t k = 0; k < levels_.size(); ++k)
      m.emplace_back("f_hz@" + drive_label(fitness::kOscillatorDrives[k]),
                     levels_[k].oscillating ? levels_[k].frequency_hz : 0.0);
    m.emplace_back("oscillating_levels", sc.oscillating_levels);
    m.emplace_back("range_hz", sc.range_hz);
    m.emplace_back("connections", static_cast<double>(connections));
    m.emplace_back("interneurons", static_cast<double>(interneurons));
    m.emplace_back("active_interneurons", static_cast<double>(2 * firing_types));
    m.emplace_back("fit_antiphase", sc.fit_antiphase);
    m.emplace_back("fit_range", sc.fit_range);
    m.emplace_back("fit_few", sc.fit_few);
    m.emplace_back("runs", static_cast<double>(run_count_));
    m.emplace_back("stopped_early", static_cast<double>(early_));
    return {sc.fitness, std::move(m), false, ""};
  }

 private:
  const Scene& s0_;
  bool count_connections_;
  const fitness::OscillatorFitnessParams& params_;
  std::array<fitness::OscillatorLevel, fitness::kOscillatorDrives.size()> levels_{};
  std::size_t k_ = 0;
  int oscillating_ = 0;
  size_t run_count_ = 0, early_ = 0;
  std::array<double, kInterneurons.size()> peak_{};  // each type's largest output at an oscillating level
  std::optional<ga::EvaluationResult> failed_;
};

ga::EvaluationResult evaluate_oscillator(const Scene& s0, bool count_connections,
                                         const fitness::OscillatorFitnessParams& params) {
  OscillatorLevels e(s0, count_connections, params);
  while (std::optional<Scene> s = e.next()) e.take(run_scene(*s, true));
  return e.result();
}
}  // namespace

void OscillatorRunsModel::evaluate_lanes(std::span<const ga::Genome> genomes, std::size_t lanes,
                                         ga::LaneQueue& queue) const {
  // One genome in a lane: its levels, and its result put when the last has run.
  struct LaneGenome final : LaneRuns {
    LaneGenome(std::size_t i, Scene s, const OscillatorRunsModel& m, ga::LaneQueue& q)
        : index(i), scene(std::move(s)), levels(scene, m.count_connections_, m.params_), queue(q) {}
    std::optional<Scene> next() override {
      std::optional<Scene> s = levels.next();
      if (!s) queue.put(index, levels.result());
      return s;
    }
    void take(Run r) { levels.take(std::move(r)); }
    std::size_t index;
    Scene scene;
    OscillatorLevels levels;
    ga::LaneQueue& queue;
  };
  std::vector<std::unique_ptr<LaneGenome>> taken;
  run_in_lanes(
      lanes,
      [&]() -> LaneRuns* {
        while (const auto i = queue.next()) {
          Scene s;
          if (auto failed = unbuildable(*this, genomes[*i], s)) {
            queue.put(*i, std::move(*failed));
            continue;
          }
          taken.push_back(std::make_unique<LaneGenome>(*i, std::move(s), *this, queue));
          return taken.back().get();
        }
        return nullptr;
      },
      true);
}

std::unique_ptr<EvolutionStage> make_oscillator_stage() { return std::make_unique<OscillatorStage>(); }

}  // namespace animat::scenes::evolution
