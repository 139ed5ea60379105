#pragma once
// What the stage files share (scenes/src/stages/): gene naming, the swimming stages' base scene
// and controller transfer, and a run that stops as soon as it can no longer score. Not a public
// header: a stage reaches the rest of animat through animat/scenes/evolution_stage.hpp.
#include <array>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "animat/ga/problem.hpp"
#include "animat/neural/neuron.hpp"
#include "animat/scenes/evolution_stage.hpp"
#include "animat/scenes/fitness.hpp"
#include "animat/scenes/summary.hpp"

namespace animat::scenes::evolution {

using neural::UnitType;
using Metrics = std::vector<std::pair<std::string, double>>;

inline constexpr std::array<UnitType, 3> kInterneurons{UnitType::EIN, UnitType::CIN, UnitType::LIN};
inline constexpr std::array<UnitType, 4> kTargets{UnitType::EIN, UnitType::CIN, UnitType::LIN, UnitType::MN};

// The oscillator stages' ranges: a weight's magnitude up to kMaxWeight (Ekeberg's largest is 13,
// EIN → LIN) and a drive weight up to kMaxDriveWeight (Ekeberg's largest is 7, CIN) [I].
inline constexpr double kMaxWeight = 15.0;
inline constexpr double kMaxDriveWeight = 10.0;
// The coupling stages' extents: up to 10 segments, Ekeberg's longest (the CIN's caudal) [I].
inline constexpr int kMaxExtent = 10;

std::string stage_error(const std::string& stage, const std::string& what);
std::string unit_name(UnitType t);
// "EIN>CIN.ipsi": a segment connection's name in gene names.
std::string conn_name(const neural::SegmentConnection& c);
GeneSpec gene(std::string name, std::string target, double min, double max, std::string unit);
int extent_of(double v);  // an extent gene's value rounded to whole segments
// (value − min) / (max − min) clipped to [0, 1]: the gene nearest a value (encode).
double gene_of(const GeneSpec& g, double value);

// The run lengths a swimming stage sets before the overrides [I]: docs/evolution.md section 2,
// "Evaluation cost".
struct RunLengths {
  double duration_s = 0.0;
  double settle_s = 0.0;
  double calibration_s = 0.0;
};

RunLengths oscillator_run_lengths();  // 4 s, settled at 1 s, calibrated over 0.7 s
RunLengths coupling_run_lengths();    // 7 s, settled at 2.5 s, calibrated over 1 s

// A lamprey stage's base scene: the spec's scene, the run lengths (none: the scene's own), the
// backend, the overrides, then the input controller (apply_network). Not yet validated.
Scene lamprey_base(const StageSpec& spec, const Scene* from, const std::optional<RunLengths>& lengths);

// The previous stage's controller into a scene: connections (Ekeberg's extents when a segment
// goes into a chain, none on one segment), drive weights and edge cells.
void apply_network(Scene& scene, const Scene& from);

// One run, stopped as soon as it can no longer score (docs/evolution.md section 2.5): at
// check time, a run in which some MN has not burst once is silent, and a swimming body whose
// centre of mass has not moved forward by fitness::kStoppedSpeedMS has stopped.
// With `track_interneurons`, the run also records the largest output of each interneuron type
// (EIN, CIN, LIN; over both sides and every segment) after settle_s.
struct Run {
  Summary summary;
  bool stopped_early = false;
  double simulated_s = 0.0;
  std::array<double, 3> peak_interneuron_output{};
};
Run run_scene(const Scene& scene, bool track_interneurons = false);

// Runs of one-segment, neural-only lamprey scenes (no body) stepped together in `lanes` lanes of
// one neural::LaneNetworks, every Run bit for bit the one run_scene gives alone. A lane holds one
// work at a time (a genome's evaluation), whose runs follow one another: when one ends (at its
// duration, or stopped early at the check time) the work's next() gives the next scene, or
// nullopt when it is done, and the lane takes the next work from next_work() (null: none left;
// the networks are rebuilt without the lane). Every scene of one work must build the same network
// (the same neural.* keys: they differ in drive, run lengths or analysis) and every scene the same
// simulation.dt_s; otherwise, and for a scene with a body, another controller or a network
// LaneNetworks does not take, throws std::invalid_argument (a caller falls back to run_scene).
class LaneRuns {
 public:
  virtual ~LaneRuns() = default;
  virtual std::optional<Scene> next() = 0;
  virtual void take(Run run) = 0;
};
void run_in_lanes(std::size_t lanes, const std::function<LaneRuns*()>& next_work, bool track_interneurons = false);

// The failed result of a run that diverged at `where`, with the metrics measured so far.
ga::EvaluationResult diverged(const Run& r, Metrics m, const std::string& where);
std::string drive_label(double v);  // "0.4"

// The model's decode of a genome, validated, or the failed result saying why it cannot be built.
std::optional<ga::EvaluationResult> unbuildable(const StageModel& model, std::span<const double> genome, Scene& out);

// A lamprey stage's fixed properties as data: its name, shipped scene, scene kind and GA scale
// (population = children, generations).
class LampreyStage : public EvolutionStage {
 public:
  LampreyStage(std::string name, std::string scene_file, StageSceneKind kind, std::size_t population,
               std::size_t generations)
      : name_(std::move(name)),
        scene_file_(std::move(scene_file)),
        kind_(kind),
        population_(population),
        generations_(generations) {}
  std::string name() const final { return name_; }
  std::string scene_file() const final { return scene_file_; }
  StageSceneKind scene_kind() const final { return kind_; }
  ga::GaParameters ga_defaults() const final {
    return {.population = population_, .children = population_, .generations = generations_};
  }
  // A segment stage evolves its oscillator from nothing: it takes no input controller. A body
  // stage rests on a swimming controller, never on a walking one (its genes are the walking CPG's).
  bool takes_from(const EvolutionStage& previous) const final {
    return kind_ != StageSceneKind::Segment && previous.scene_kind() != StageSceneKind::Walking;
  }

 private:
  std::string name_, scene_file_;
  StageSceneKind kind_;
  std::size_t population_, generations_;
};

// The oscillator stages' drive-weight genes (one per target type, [0, kMaxDriveWeight]): added to
// a gene list, decoded from genes first.. into a scene, encoded from a scene.
void add_drive_genes(std::vector<GeneSpec>& genes);
void decode_drive(const StageModel& m, std::span<const double> genome, std::size_t first, Scene& s);
void encode_drive(const StageModel& m, const Scene& s, std::size_t first, ga::Genome& g);

// A lamprey stage's model: evaluate builds the genome's scene (a failed result when it cannot
// be built) and hands it to the stage's runs.
class LampreyModel : public StageModel {
 public:
  using StageModel::StageModel;
  ga::EvaluationResult evaluate(std::span<const double> genome) const final {
    Scene s;
    if (auto failed = unbuildable(*this, genome, s)) return *failed;
    return run(s);
  }

 protected:
  virtual ga::EvaluationResult run(const Scene& scene) const = 0;  // the runs and the fitness
};

// The oscillator stages' settings (docs/evolution.md 2.2): the range's ramp and the frequency
// bound, and with `count_connections` (stage oscillator) the economy terms of fit_few.
std::vector<StageSetting> oscillator_settings(bool count_connections);

// The oscillator stages' runs (oscillator.cpp): the drive levels, the connections counted in the
// fitness or not, the fitness numbers of the spec's settings; the reference drive 0.4.
class OscillatorRunsModel : public LampreyModel {
 public:
  OscillatorRunsModel(StageSpec spec, Scene base, std::vector<GeneSpec> genes, bool count_connections);
  Scene reference_scene(std::span<const double> genome) const final;
  // The genomes' runs in lanes (run_in_lanes): each lane one genome's drive levels at a time.
  void evaluate_lanes(std::span<const ga::Genome> genomes, std::size_t lanes, ga::LaneQueue& queue) const final;

 protected:
  ga::EvaluationResult run(const Scene& scene) const final;

 private:
  bool count_connections_;
  fitness::OscillatorFitnessParams params_;
};

// The coupling stages' runs (coupling.cpp): the drive grid; the reference drive its first point.
class CouplingRunsModel : public LampreyModel {
 public:
  using LampreyModel::LampreyModel;
  Scene reference_scene(std::span<const double> genome) const final;

 protected:
  ga::EvaluationResult run(const Scene& scene) const final;
};

// The checks of the oscillator stages' scene (one segment) and the others' (a swimming body).
void check_one_segment(const Scene& base, const StageSpec& spec);
void check_swimming_body(const Scene& base, const StageSpec& spec);

}  // namespace animat::scenes::evolution
