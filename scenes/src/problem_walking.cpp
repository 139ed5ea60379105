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

// The walking oscillators copy the swimming segment: its connections and its brainstem drive
// weights (WalkingParams::from_swimming); the edge cells are not part of the segment.
void copy_swimming_segment(Scene& walker, const Scene& swimmer) {
  walker.cpg.connections = swimmer.cpg.connections;
  walker.cpg.drive_weight = swimmer.cpg.drive_weight;
}

StageSpec walking_spec(StageSpec spec) {
  if (spec.stage.empty()) spec.stage = kWalkingStage;
  if (spec.stage != kWalkingStage) throw SceneError("stage " + spec.stage + ": not the walking stage");
  if (!spec.from_genome_json.empty() && !spec.scene_toml.empty() && spec.scene_file.empty())
    throw SceneError("stage walking: --from (a swimming genome) needs the built-in walking scene (no --scene)");
  return resolve_stage_spec(std::move(spec));
}

}  // namespace

WalkingProblem::WalkingProblem(StageSpec spec) : spec_(walking_spec(std::move(spec))) {
  const std::string& name = spec_.scene_name;
  base_ = parse_scene(spec_.scene_toml, name);
  if (!spec_.from_genome_json.empty()) {
    const GenomeFile prev = GenomeFile::from_json(spec_.from_genome_json, "--from genome");
    if (prev.stage == kWalkingStage) throw SceneError("--from genome: stage walking rests on a swimming genome, not a walking one");
    copy_swimming_segment(base_, scene_for_genome(prev));
  }
  base_.backend = *spec_.backend;
  for (const auto& o : spec_.overrides) apply_override(base_, o);
  if (!spec_.overrides.empty()) validate(base_);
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
  return ga::ProblemDescription{kStageProblemKind, spec_.to_bytes()};
}

std::string walking_scene_on_swimmer(const Scene& swimmer, const std::string& why) {
  // The walking oscillators copy the swimming segment: its connections and its brainstem drive
  // weights (WalkingParams::from_swimming); the edge cells are not part of the segment.
  neural::CpgParams segment = swimmer.cpg;
  segment.edge_cell_connections.clear();
  return "# walking stage on " + why + "\nbase = \"salamander_walk.toml\"\n" + network_toml(segment);
}

std::unique_ptr<ga::Problem> make_walking_stage_problem(const StageSpec& spec) {
  return std::make_unique<WalkingProblem>(spec);
}

std::vector<GeneSpec> walking_stage_genes(const StageSpec& spec) {
  const WalkingProblem p(spec);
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
  const WalkingProblem p(file.spec);
  if (file.genome.size() != p.dimension())
    throw SceneError("walking genome: " + std::to_string(file.genome.size()) + " genes, the stage has " +
                     std::to_string(p.dimension()));
  Scene s = p.scene_for(file.genome, p.spec().levels.back());
  validate(s);
  return s;
}

}  // namespace animat::scenes
