#pragma once
// A stage of the paper's staged evolution (Ijspeert, Hallam & Willshaw 1998, sections 3 and 4)
// and the one registry that lists them. A stage is one file in scenes/src/stages/ and one line of
// the registry (scenes/src/stages/registry.cpp); everything else (the stage spec, best.json,
// `animat evolve`, the MPI workers) reaches it through this interface by its name.
// docs/evolution.md, "Adding a stage", walks through a new one.
//
// A stage travels to an MPI worker, a resume or a replay as plain data: its StageSpec
// (problem.hpp, to_bytes/from_bytes) names it and holds the settings it reads; the receiver's
// registry rebuilds the same stage and model from that.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "animat/engine/mechanics.hpp"
#include "animat/ga/algorithm.hpp"
#include "animat/ga/problem.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::scenes {

// What a stage's controller runs in, as data the tools ask instead of comparing stage names.
enum class StageSceneKind {
  Segment,   // one segment, no body (the oscillator stages)
  Swimming,  // a chain in a swimming body (the coupling and feedback stages)
  Walking,   // the salamander's walking controller on a walking body
};

// One stage bound to one resolved spec: the base scene (the stage's scene with its run lengths,
// the backend, the overrides and the input controller applied) and the genes.
class StageModel {
 public:
  virtual ~StageModel() = default;
  const StageSpec& spec() const { return spec_; }
  const Scene& base() const { return base_; }
  const std::vector<GeneSpec>& genes() const { return genes_; }

  // genome → the scene it stands for at the base scene's drive; throws SceneError naming the
  // stage when genome.size() is not genes().size().
  virtual Scene decode(std::span<const double> genome) const = 0;
  // scene → the genome nearest its controller (gene = (value − min) / (max − min), clipped to
  // [0, 1]): the inverse of decode on the genes' grid. encode(base()) is the input controller's
  // genome (ekeberg_genome).
  virtual ga::Genome encode(const Scene& scene) const = 0;
  // The scene of `animat simulate --genome`: decode at the stage's reference drive.
  virtual Scene reference_scene(std::span<const double> genome) const { return decode(genome); }
  // What the evaluations need beyond the genes and the scenes (the feedback stage's barrier flow,
  // from the input controller's speed): run once by make_stage_problem, not by stage_genes or
  // scene_for_genome. Throws SceneError when the stage cannot be evaluated on this spec.
  virtual void prepare() {}
  // The stage's runs and fitness (the formulas in scenes/src/stages/fitness.cpp). A genome whose scene
  // cannot be built or whose run diverged gives a failed result, or throws (the GA's evaluators
  // record an exception as a failed evaluation).
  virtual ga::EvaluationResult evaluate(std::span<const double> genome) const = 0;
  // Genomes evaluated together in `lanes` lanes from the queue (ga::Problem::evaluate_lanes),
  // each result bit for bit evaluate's. By default one after the other; the oscillator stages
  // step their networks in vector lanes.
  virtual void evaluate_lanes(std::span<const ga::Genome> genomes, std::size_t lanes, ga::LaneQueue& queue) const;

  StageModel(StageSpec spec, Scene base, std::vector<GeneSpec> genes)
      : spec_(std::move(spec)), base_(std::move(base)), genes_(std::move(genes)) {}

 protected:
  // Throws SceneError naming the stage unless genome.size() == genes().size() (every decode starts so).
  void check_size(std::span<const double> genome) const;

 private:
  StageSpec spec_;
  Scene base_;
  std::vector<GeneSpec> genes_;
};

class EvolutionStage {
 public:
  virtual ~EvolutionStage() = default;
  virtual std::string name() const = 0;        // as `--stage` and best.json's "stage" write it
  virtual std::string scene_file() const = 0;  // its shipped scene, a name in the scenes directory
  virtual StageSceneKind scene_kind() const = 0;
  bool has_body() const { return scene_kind() != StageSceneKind::Segment; }
  virtual engine::Backend default_backend() const { return engine::Backend::Ode; }
  virtual ga::GaParameters ga_defaults() const = 0;                  // docs/evolution.md section 2 says why
  virtual std::vector<double> default_levels() const { return {}; }  // the spec's levels when it has none
  // The numbers a study varies (the spec's stage_settings), with their defaults; none by default.
  virtual std::vector<StageSetting> settings() const { return {}; }
  // Whether a genome of `previous` can be this stage's input controller (--from).
  virtual bool takes_from(const EvolutionStage& previous) const {
    (void)previous;
    return true;
  }
  // Why `simulate --save-scene` cannot write a genome's controller as the stage's shipped scene
  // plus the evolved network (network_toml); "" when it can.
  virtual std::string why_no_network_scene() const { return {}; }

  // The model of a resolved spec (resolve_stage_spec; spec.stage is name()). `from` is the scene
  // of the spec's input genome (scene_for_genome of from_genome_json), null for none. Throws
  // SceneError naming the scene and key when the spec is bad for this stage.
  virtual std::unique_ptr<StageModel> build(const StageSpec& resolved, const Scene* from) const = 0;

  // The evolved controller `evolved` (a reference_scene of this stage) into a user's scene:
  // by default its swimming network (connections, drive weights, extents, edge cells).
  virtual void apply_controller(Scene& scene, const Scene& evolved) const;
};

// --- The registry ---------------------------------------------------------------------------

// The registered stages, in evolution order; the built-in ones first, then those added by
// register_stage in the order added.
std::vector<const EvolutionStage*> evolution_stages();
// The stage of that name, or null.
const EvolutionStage* find_stage(const std::string& name);
// The stage of that name; throws SceneError "stage <name>: unknown stage; allowed: ...".
const EvolutionStage& stage_named(const std::string& name);
// Adds a stage (a test's, a study's) after the built-in ones; throws SceneError if its name is
// taken. The registry keeps it for the program's life.
void register_stage(std::unique_ptr<EvolutionStage> stage);

// The model of a spec: resolved, its input genome read and checked against takes_from, built.
std::unique_ptr<StageModel> build_stage_model(const StageSpec& spec);

// The genome of a spec's input controller: encode(base()) of its model. For a stage's own scene
// and no --from this is Ekeberg's controller (the walking stage: the scene's walking network), the
// one definition the benches and tests use.
ga::Genome ekeberg_genome(const StageSpec& spec);

}  // namespace animat::scenes
