#include "animat/scenes/walking_problem.hpp"

#include <algorithm>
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

WalkingProblem::WalkingProblem(WalkingStageSpec spec) : spec_(std::move(spec)) {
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
  return ga::ProblemDescription{kWalkingProblemKind, spec_.to_bytes()};
}

ga::ProblemFactory walking_problem_factory() {
  return [](const std::string& data) -> std::unique_ptr<ga::Problem> {
    return std::make_unique<WalkingProblem>(WalkingStageSpec::from_bytes(data));
  };
}

}  // namespace animat::scenes
