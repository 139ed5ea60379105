// The walking stage (paper section 4.2, "Encoding" and "Evaluation"): the walking CPG's
// connections (neural::walking_gene_slots, mapped by neural::decode_walking_genome) evolved on the
// salamander, its fitness the product of the max-speed, speed-range and four-limb factors
// (walking_fitness, scenes/src/stages/fitness.cpp) over runs at several levels of the walking drive. The
// swimming controller the walking CPG copies its segment from is the base scene's (Ekeberg's by
// default, a swimming stage's genome through --from). docs/evolution.md section 4.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "animat/ga/number_text.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/fitness.hpp"
#include "animat/scenes/walking_problem.hpp"
#include "common.hpp"

namespace animat::scenes {
namespace {
constexpr const char* kRangeOverEveryLevel = "range_over_every_level";
}  // namespace

// The walking oscillators copy the swimming segment: its connections and its brainstem drive
// weights (WalkingParams::from_swimming); the edge cells are not part of the segment.
class WalkingModel final : public StageModel {
 public:
  WalkingModel(StageSpec spec_in, Scene base_in, std::vector<GeneSpec> genes_in)
      : StageModel(std::move(spec_in), std::move(base_in), std::move(genes_in)),
        range_over_every_level_(stage_setting(spec(), kRangeOverEveryLevel) == 1.0) {}

  Scene scene_for(std::span<const double> genome, double level) const {
    Scene s = base();
    s.walking.connections =
        neural::decode_walking_genome(genome, neural::WalkingParams::from_swimming(s.cpg).segment, spec().ranges);
    s.salamander_drive.walking = level;
    return s;
  }

  WalkingEvaluation measure(std::span<const double> genome) const {
    WalkingEvaluation e;
    std::vector<GaitMetrics> gaits;
    for (double level : spec().levels) {
      Experiment x(scene_for(genome, level));
      const ExperimentResult r = x.run();
      if (r.diverged)
        throw std::runtime_error("diverged at drive.walking = " + std::to_string(level) + ": " + r.divergence_reason);
      e.speeds_m_s.push_back(r.locomotion ? r.locomotion->speed_m_s : 0.0);
      gaits.push_back(r.gait.value_or(GaitMetrics{}));
    }
    e.fastest_level =
        static_cast<std::size_t>(std::max_element(e.speeds_m_s.begin(), e.speeds_m_s.end()) - e.speeds_m_s.begin());
    e.gait = gaits[e.fastest_level];
    e.gaits = gaits;
    std::array<double, kGaitLimbs> ground{};
    for (std::size_t k = 0; k < kGaitLimbs; ++k) ground[k] = e.gait.limbs[k].duty_factor;
    e.fitness = walking_fitness(e.speeds_m_s, ground, spec().fitness, range_over_every_level_);
    return e;
  }

  Scene decode(std::span<const double> genome) const override {
    check_size(genome);
    return scene_for(genome, base().salamander_drive.walking);
  }

  // Each gene slot's weight in the scene's walking connections (0 for a slot it lacks; a
  // connection outside the slots is not encoded).
  ga::Genome encode(const Scene& scene) const override {
    const auto slots = neural::walking_gene_slots();
    ga::Genome g(genes().size(), 0.0);
    for (std::size_t k = 0; k < slots.size() && k < g.size(); ++k) {
      double w = 0.0;
      for (const auto& c : scene.walking.connections)
        if (c.from == slots[k].from && c.to == slots[k].to && c.contralateral == slots[k].contralateral) w = c.weight;
      g[k] = evolution::gene_of(genes()[k], w);
    }
    return g;
  }

  // The highest level's scene.
  Scene reference_scene(std::span<const double> genome) const override {
    check_size(genome);
    return scene_for(genome, spec().levels.back());
  }

  ga::EvaluationResult evaluate(std::span<const double> genome) const override {
    const WalkingEvaluation e = measure(genome);
    ga::EvaluationResult r;
    r.fitness = e.fitness.fitness;
    r.metrics = {{"max_speed_m_s", e.fitness.max_speed_m_s}, {"speed_range_m_s", e.fitness.speed_range_m_s},
                 {"fit_max_speed", e.fitness.fit_max_speed}, {"fit_speed_range", e.fitness.fit_speed_range},
                 {"fit_limbs", e.fitness.fit_limbs},         {"limbs_used", static_cast<double>(e.gait.limbs_used)}};
    for (std::size_t i = 0; i < e.speeds_m_s.size(); ++i)
      r.metrics.emplace_back("speed_level" + std::to_string(i) + "_m_s", e.speeds_m_s[i]);
    return r;
  }

 private:
  bool range_over_every_level_;
};

namespace evolution {
namespace {

// One GeneSpec per gene of neural::walking_gene_slots(): [−X, 0] for an inhibitory presynaptic
// cell, [0, XY] otherwise, so GeneSpec::value is the decoded weight.
std::vector<GeneSpec> walking_genes(const Scene& base, const neural::WalkingGeneRanges& r) {
  const auto segment = neural::WalkingParams::from_swimming(base.cpg).segment;
  std::vector<GeneSpec> out;
  const auto slots = neural::walking_gene_slots();
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const auto& c = slots[k];
    const bool inhibitory = neural::is_inhibitory_source(c.from, segment);
    out.push_back(GeneSpec{
        "w." + neural::to_string(c.from) + ">" + neural::to_string(c.to) + (c.contralateral ? ".contra" : ".ipsi"),
        "walking.connections (gene slot " + std::to_string(k) + ")", inhibitory ? -r.inhibitory_max : 0.0,
        inhibitory ? 0.0 : r.excitatory_max, "1"});
  }
  return out;
}

class WalkingStage final : public EvolutionStage {
 public:
  std::string name() const override { return kWalkingStage; }
  std::string scene_file() const override { return "salamander_walk.toml"; }
  StageSceneKind scene_kind() const override { return StageSceneKind::Walking; }
  // [P] "small populations", two-digit numbers not recovered; the scale of the Table 1 batch
  // (docs/evolution.md section 4.3) [I].
  ga::GaParameters ga_defaults() const override { return {.population = 30, .children = 30, .generations = 12}; }
  // drive.walking at each evaluation run, increasing, dimensionless [I].
  std::vector<double> default_levels() const override { return {0.3, 0.5, 0.7, 0.9}; }
  // The paper: "only ranges where speed rises monotonically with excitation count"; which
  // ranges those are is a reading [I] (docs/evolution.md section 4.2, docs/reproduction.md §7b
  // for the choice). A spec written before the setting was made with the widest rising run.
  std::vector<StageSetting> settings() const override {
    return {{kRangeOverEveryLevel, 1.0, 0.0, 1.0, "1",
             "0 or 1, fit_speed_range's range: 1 the highest level's speed minus the lowest's, only when speed "
             "rises at every step (0 otherwise); 0 the widest run of consecutive levels where speed rises",
             0.0}};
  }
  // The walking CPG rests on a swimming controller.
  bool takes_from(const EvolutionStage& previous) const override {
    return previous.scene_kind() != StageSceneKind::Walking;
  }
  std::string why_no_network_scene() const override {
    return "a walking controller's scene is written by `animat table1` (run_<seed>/walking.toml)";
  }

  std::unique_ptr<StageModel> build(const StageSpec& spec, const Scene* from) const override {
    if (from && spec.scene_file.empty())
      throw SceneError("stage walking: --from (a swimming genome) needs the built-in walking scene (no --scene)");
    const std::string& name = spec.scene_name;
    Scene base = parse_scene(spec.scene_toml, name);
    if (from) {
      base.cpg.connections = from->cpg.connections;
      base.cpg.drive_weight = from->cpg.drive_weight;
    }
    base.backend = *spec.backend;
    for (const auto& o : spec.overrides) apply_override(base, o);
    if (!spec.overrides.empty()) validate(base);
    if (base.controller != ControllerKind::Salamander)
      throw SceneError(name + ": controller.kind must be \"salamander\" for the walking stage");
    if (spec.levels.empty()) throw SceneError(name + ": the walking stage needs at least one drive.walking level");
    for (std::size_t i = 0; i < spec.levels.size(); ++i) {
      const double v = spec.levels[i];
      if (!(v >= 0.0 && v <= 10.0))
        throw SceneError(name + ": walking stage level " + std::to_string(i) + " = " + std::to_string(v) +
                         " must be a drive.walking in [0, 10]");
      if (i > 0 && !(v > spec.levels[i - 1]))
        throw SceneError(name + ": walking stage levels must increase (level " + std::to_string(i) + ")");
    }
    const double every = stage_setting(spec, kRangeOverEveryLevel);
    if (every != 0.0 && every != 1.0)
      throw SceneError(evolution::stage_error(
          kWalkingStage, std::string("setting ") + kRangeOverEveryLevel + " = " + ga::exact_text(every) +
                             ": allowed 0 or 1 (0 the widest rising run of levels, 1 every level)"));
    const auto& r = spec.ranges;
    if (!(std::isfinite(r.inhibitory_max) && r.inhibitory_max >= 0.0 && std::isfinite(r.excitatory_max) &&
          r.excitatory_max >= 0.0))
      throw SceneError(name + ": walking gene ranges must be finite and >= 0");
    auto genes = walking_genes(base, r);
    return std::make_unique<WalkingModel>(spec, std::move(base), std::move(genes));
  }

  // A walking genome is its walking connections on the swimming controller it was evolved on:
  // both replace the scene's, so one controller walks and (on a swimming scene) swims.
  void apply_controller(Scene& scene, const Scene& evolved) const override {
    if (scene.controller != ControllerKind::Salamander)
      throw SceneError(scene.path.string() +
                       ": controller.kind: a walking genome needs controller.kind = "
                       "\"salamander\" (e.g. scenes/salamander_walk.toml)");
    scene.walking.connections = evolved.walking.connections;
    apply_network(scene, evolved);
  }
};

}  // namespace

std::unique_ptr<EvolutionStage> make_walking_stage() { return std::make_unique<WalkingStage>(); }

}  // namespace evolution

// --- The walking stage's own API (walking_problem.hpp) ---

namespace {
std::shared_ptr<const WalkingModel> walking_model(StageSpec spec) {
  if (spec.stage.empty()) spec.stage = kWalkingStage;
  if (stage_named(spec.stage).scene_kind() != StageSceneKind::Walking)
    throw SceneError("stage " + spec.stage + ": not the walking stage");
  std::shared_ptr<StageModel> m = build_stage_model(spec);
  return std::dynamic_pointer_cast<const WalkingModel>(m);
}
}  // namespace

WalkingProblem::WalkingProblem(StageSpec spec) : model_(walking_model(std::move(spec))) {}

std::size_t WalkingProblem::dimension() const { return model_->genes().size(); }
ga::EvaluationResult WalkingProblem::evaluate(std::span<const double> genome) const { return model_->evaluate(genome); }
std::optional<ga::ProblemDescription> WalkingProblem::describe() const {
  return ga::ProblemDescription{kStageProblemKind, model_->spec().to_bytes()};
}
const StageSpec& WalkingProblem::spec() const { return model_->spec(); }
const Scene& WalkingProblem::base_scene() const { return model_->base(); }
Scene WalkingProblem::scene_for(std::span<const double> genome, double level) const {
  return model_->scene_for(genome, level);
}
WalkingEvaluation WalkingProblem::measure(std::span<const double> genome) const { return model_->measure(genome); }

std::string walking_scene_on_swimmer(const Scene& swimmer, const std::string& why) {
  // The walking oscillators copy the swimming segment (its connections and drive weights); the
  // edge cells are not part of the segment.
  neural::CpgParams segment = swimmer.cpg;
  segment.edge_cell_connections.clear();
  return "# walking stage on " + why + "\nbase = \"salamander_walk.toml\"\n" + network_toml(segment);
}

std::unique_ptr<ga::Problem> make_walking_stage_problem(const StageSpec& spec) {
  return std::make_unique<WalkingProblem>(spec);
}

std::vector<GeneSpec> walking_stage_genes(const StageSpec& spec) { return walking_model(spec)->genes(); }

Scene walking_scene_for_genome(const GenomeFile& file) { return scene_for_genome(file); }

}  // namespace animat::scenes
