#pragma once
// The walking stage of the paper's evolution (section 4.2, "Encoding" and "Evaluation") as a
// ga::Problem, for the code that measures it directly (Table 1); the stage itself is
// scenes/src/stages/walking.cpp in the registry (evolution_stage.hpp). The genome is the walking CPG's connections
// (neural::walking_gene_slots, mapped by neural::decode_walking_genome), the fitness the product of the max-speed,
// speed-range and four-limb factors (walking_fitness, scenes/src/stages/fitness.cpp) over runs at several levels of the
// walking drive. The swimming controller the walking CPG copies its segment from is the base scene's (Ekeberg's by
// default, an evolved one through the scene's neural.connections). Formulas, gene list and where every number comes
// from: docs/evolution.md, section 4.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "animat/ga/problem.hpp"
#include "animat/neural/walking.hpp"
#include "animat/scenes/gait.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::scenes {

// The walking stage's spec is the one stage spec (problem.hpp): stage "walking", its scene (empty:
// scenes/salamander_walk.toml), overrides, the swimming controller's best.json (from_genome_json,
// empty: Ekeberg's), and the settings a study varies: levels (drive.walking at each evaluation run,
// increasing, dimensionless [I]; default 0.3, 0.5, 0.7, 0.9), gene ranges and fitness settings.
using WalkingStageSpec = StageSpec;

// One evaluation's measurements, per level and of the level the fitness takes the ground times
// from (the fastest).
struct WalkingEvaluation {
  std::vector<double> speeds_m_s;  // per level
  std::size_t fastest_level = 0;
  GaitMetrics gait;                // of the fastest level's run
  std::vector<GaitMetrics> gaits;  // per level
  WalkingFitness fitness;
};

class WalkingModel;  // the walking stage's model (scenes/src/stages/walking.cpp)

class WalkingProblem final : public ga::Problem {
 public:
  // Throws SceneError naming the scene and key when the spec's scene is bad or is not a salamander
  // scene with the salamander controller, or a level is out of drive.walking's range. The spec's
  // stage is the walking stage (an empty one is taken as it); spec() is the resolved spec.
  explicit WalkingProblem(StageSpec spec);

  std::size_t dimension() const override;
  ga::EvaluationResult evaluate(std::span<const double> genome) const override;
  double worst_fitness() const override { return 0.0; }  // a product of factors in [0, 1]
  std::optional<ga::ProblemDescription> describe() const override;

  const StageSpec& spec() const;
  const Scene& base_scene() const;
  // The scene of one evaluation run: the genome's connections at drive.walking = level.
  Scene scene_for(std::span<const double> genome, double level) const;
  // Every measurement behind evaluate(); throws (SceneError, std::invalid_argument) when a run
  // cannot be built, and std::runtime_error when one diverged.
  WalkingEvaluation measure(std::span<const double> genome) const;

 private:
  std::shared_ptr<const WalkingModel> model_;
};

// The walking stage's problem, genes and `simulate --genome` scene: make_stage_problem,
// stage_genes and scene_for_genome of a walking spec or genome.
std::unique_ptr<ga::Problem> make_walking_stage_problem(const StageSpec& spec);
std::vector<GeneSpec> walking_stage_genes(const StageSpec& spec);
Scene walking_scene_for_genome(const GenomeFile& file);  // at the highest level
// The walking stage's name, for the code that makes its genome files (animat table1).
inline constexpr const char* kWalkingStage = "walking";

// The walking stage's scene text on a swimming controller: salamander_walk.toml with the
// swimmer's segmental connections replacing Ekeberg's. `why` names the swimmer in a comment line.
std::string walking_scene_on_swimmer(const Scene& swimmer, const std::string& why);

}  // namespace animat::scenes
