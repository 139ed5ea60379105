#include "animat/scenes/walking_problem.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "animat/scenes/experiment.hpp"

namespace animat::scenes {
namespace {

const char* kBuiltInScene = "salamander_walk.toml";

std::string built_in_scene_text() {
  const auto file = std::filesystem::path(ANIMAT_SCENES_DIR) / kBuiltInScene;
  std::ifstream in(file);
  if (!in) throw SceneError(file.string() + ": cannot read the walking stage's built-in scene");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string scene_label(const WalkingStageSpec& spec) {
  if (!spec.scene_name.empty()) return spec.scene_name;
  return spec.scene_toml.empty() ? (std::filesystem::path(ANIMAT_SCENES_DIR) / kBuiltInScene).string() : "walking";
}

}  // namespace

std::string WalkingStageSpec::to_bytes() const {
  nlohmann::ordered_json j;
  j["scene_toml"] = scene_toml;
  j["scene_name"] = scene_name;
  j["overrides"] = overrides;
  j["levels"] = levels;
  j["ranges"] = {{"inhibitory_max", ranges.inhibitory_max}, {"excitatory_max", ranges.excitatory_max}};
  j["fitness"] = {{"floor", fitness.floor},
                  {"speed_full_m_s", fitness.speed_full_m_s},
                  {"range_full_m_s", fitness.range_full_m_s},
                  {"ground_full_fraction", fitness.ground_full_fraction}};
  return j.dump();
}

WalkingStageSpec WalkingStageSpec::from_bytes(const std::string& bytes) {
  try {
    const auto j = nlohmann::json::parse(bytes);
    WalkingStageSpec s;
    s.scene_toml = j.at("scene_toml").get<std::string>();
    s.scene_name = j.at("scene_name").get<std::string>();
    s.overrides = j.at("overrides").get<std::vector<std::string>>();
    s.levels = j.at("levels").get<std::vector<double>>();
    s.ranges.inhibitory_max = j.at("ranges").at("inhibitory_max").get<double>();
    s.ranges.excitatory_max = j.at("ranges").at("excitatory_max").get<double>();
    const auto& f = j.at("fitness");
    s.fitness.floor = f.at("floor").get<double>();
    s.fitness.speed_full_m_s = f.at("speed_full_m_s").get<double>();
    s.fitness.range_full_m_s = f.at("range_full_m_s").get<double>();
    s.fitness.ground_full_fraction = f.at("ground_full_fraction").get<double>();
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw SceneError(std::string("walking stage spec: ") + e.what());
  }
}

WalkingProblem::WalkingProblem(WalkingStageSpec spec, std::optional<ga::ProblemDescription> describe_as)
    : spec_(std::move(spec)), description_(std::move(describe_as)) {
  const std::string name = scene_label(spec_);
  const std::string text = spec_.scene_toml.empty() ? built_in_scene_text() : spec_.scene_toml;
  const std::string resolve_as =
      spec_.scene_toml.empty() ? (std::filesystem::path(ANIMAT_SCENES_DIR) / kBuiltInScene).string() : name;
  base_ = parse_scene(text, resolve_as, spec_.overrides);
  if (base_.controller != ControllerKind::Salamander)
    throw SceneError(name + ": controller.kind must be \"salamander\" for the walking stage");
  if (spec_.levels.empty()) throw SceneError(name + ": the walking stage needs at least one drive.walking level");
  for (std::size_t i = 0; i < spec_.levels.size(); ++i) {
    const double v = spec_.levels[i];
    if (!(v >= 0.0 && v <= 10.0))
      throw SceneError(name + ": walking stage level " + std::to_string(i) + " = " + std::to_string(v) +
                       " must be a drive.walking in [0, 10]");
    if (i > 0 && !(v > spec_.levels[i - 1]))
      throw SceneError(name + ": walking stage levels must increase (level " + std::to_string(i) + ")");
  }
  const auto& r = spec_.ranges;
  if (!(std::isfinite(r.inhibitory_max) && r.inhibitory_max >= 0.0 && std::isfinite(r.excitatory_max) &&
        r.excitatory_max >= 0.0))
    throw SceneError(name + ": walking gene ranges must be finite and >= 0");
}

std::size_t WalkingProblem::dimension() const { return neural::walking_gene_slots().size(); }

Scene WalkingProblem::scene_for(std::span<const double> genome, double level) const {
  Scene s = base_;
  s.walking.connections = neural::decode_walking_genome(genome, neural::WalkingParams::from_swimming(s.cpg).segment,
                                                        spec_.ranges);
  s.salamander_drive.walking = level;
  return s;
}

WalkingEvaluation WalkingProblem::measure(std::span<const double> genome) const {
  WalkingEvaluation e;
  std::vector<GaitMetrics> gaits;
  for (double level : spec_.levels) {
    Experiment x(scene_for(genome, level));
    const ExperimentResult r = x.run();
    if (r.diverged) throw std::runtime_error("diverged at drive.walking = " + std::to_string(level) + ": " + r.divergence_reason);
    e.speeds_m_s.push_back(r.locomotion ? r.locomotion->speed_m_s : 0.0);
    gaits.push_back(r.gait.value_or(GaitMetrics{}));
  }
  e.fastest_level = static_cast<std::size_t>(
      std::max_element(e.speeds_m_s.begin(), e.speeds_m_s.end()) - e.speeds_m_s.begin());
  e.gait = gaits[e.fastest_level];
  std::array<double, kGaitLimbs> ground{};
  for (std::size_t k = 0; k < kGaitLimbs; ++k) ground[k] = e.gait.limbs[k].duty_factor;
  e.fitness = walking_fitness(e.speeds_m_s, ground, spec_.fitness);
  return e;
}

ga::EvaluationResult WalkingProblem::evaluate(std::span<const double> genome) const {
  const WalkingEvaluation e = measure(genome);
  ga::EvaluationResult r;
  r.fitness = e.fitness.fitness;
  r.metrics = {{"max_speed_m_s", e.fitness.max_speed_m_s},
               {"speed_range_m_s", e.fitness.speed_range_m_s},
               {"fit_max_speed", e.fitness.fit_max_speed},
               {"fit_speed_range", e.fitness.fit_speed_range},
               {"fit_limbs", e.fitness.fit_limbs},
               {"limbs_used", static_cast<double>(e.gait.limbs_used)}};
  for (std::size_t i = 0; i < e.speeds_m_s.size(); ++i)
    r.metrics.emplace_back("speed_level" + std::to_string(i) + "_m_s", e.speeds_m_s[i]);
  return r;
}

std::optional<ga::ProblemDescription> WalkingProblem::describe() const {
  if (description_) return description_;
  return ga::ProblemDescription{kWalkingProblemKind, spec_.to_bytes()};
}

std::string walking_scene_on_swimmer(const Scene& swimmer, const std::string& why) {
  // The walking oscillators copy the swimming segment: its connections and its brainstem drive
  // weights (WalkingParams::from_swimming); the edge cells are not part of the segment.
  neural::CpgParams segment = swimmer.cpg;
  segment.edge_cell_connections.clear();
  return "# walking stage on " + why + "\nbase = \"salamander_walk.toml\"\n" + network_toml(segment);
}

WalkingStageSpec walking_stage_spec(const StageSpec& spec) {
  if (spec.stage != kWalkingStage) throw SceneError("stage " + spec.stage + ": not the walking stage");
  WalkingStageSpec w;
  w.scene_toml = spec.scene_toml;
  w.scene_name = spec.scene_name;
  w.overrides = spec.overrides;
  if (!spec.levels.empty()) w.levels = spec.levels;
  if (!spec.from_genome_json.empty()) {
    if (!spec.scene_toml.empty())
      throw SceneError("stage walking: --from (a swimming genome) needs the built-in walking scene (no --scene)");
    const GenomeFile prev = GenomeFile::from_json(spec.from_genome_json, "--from genome");
    if (prev.stage == kWalkingStage) throw SceneError("--from genome: stage walking rests on a swimming genome, not a walking one");
    w.scene_toml = walking_scene_on_swimmer(scene_for_genome(prev), "the swimming controller of a " + prev.stage + " genome");
    if (w.scene_name.empty()) w.scene_name = "walking on a " + prev.stage + " genome";
  }
  return w;
}

std::unique_ptr<ga::Problem> make_walking_stage_problem(const StageSpec& spec) {
  return std::make_unique<WalkingProblem>(walking_stage_spec(spec),
                                          ga::ProblemDescription{kStageProblemKind, spec.to_bytes()});
}

std::vector<GeneSpec> walking_stage_genes(const StageSpec& spec) {
  const WalkingProblem p(walking_stage_spec(spec));
  const auto segment = neural::WalkingParams::from_swimming(p.base_scene().cpg).segment;
  const auto& r = p.spec().ranges;
  std::vector<GeneSpec> out;
  const auto slots = neural::walking_gene_slots();
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const auto& c = slots[k];
    const bool inhibitory = neural::is_inhibitory_source(c.from, segment);
    out.push_back(GeneSpec{"w." + neural::to_string(c.from) + ">" + neural::to_string(c.to) +
                               (c.contralateral ? ".contra" : ".ipsi"),
                           "walking.connections (gene slot " + std::to_string(k) + ")",
                           inhibitory ? -r.inhibitory_max : 0.0, inhibitory ? 0.0 : r.excitatory_max, "1"});
  }
  return out;
}

Scene walking_scene_for_genome(const GenomeFile& file) {
  const WalkingProblem p(walking_stage_spec(file.spec));
  if (file.genome.size() != p.dimension())
    throw SceneError("walking genome: " + std::to_string(file.genome.size()) + " genes, the stage has " +
                     std::to_string(p.dimension()));
  Scene s = p.scene_for(file.genome, p.spec().levels.back());
  validate(s);
  return s;
}

ga::ProblemFactory walking_problem_factory() {
  return [](const std::string& data) -> std::unique_ptr<ga::Problem> {
    return std::make_unique<WalkingProblem>(WalkingStageSpec::from_bytes(data));
  };
}

}  // namespace animat::scenes
