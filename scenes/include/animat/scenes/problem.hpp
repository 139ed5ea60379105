#pragma once
// The lamprey stages of the paper's staged evolution (Ijspeert, Hallam & Willshaw 1998, section 4)
// as ga::Problems: the fitness functions live here, never in ga/. A stage problem is built from
// plain data (StageSpec), maps each gene linearly onto one model parameter (GeneSpec), and scores
// a genome by running the scenes of its evaluation. Formulas and where every number comes from:
// docs/evolution.md, section 2.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "animat/ga/algorithm.hpp"
#include "animat/ga/problem.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::scenes {

// What a stage evolves on: plain data, so a remote worker rebuilds the same problem from bytes.
struct StageSpec {
  std::string stage;                 // one of stage_names()
  std::string scene_toml;            // base scene text; "" = the stage's built-in scene
  std::string scene_name;            // stands for the scene file in messages ("" = "<stage>")
  std::vector<std::string> overrides;  // "dotted.key=value", applied after scene_toml, in order
  std::string from_genome_json;      // best.json text of the previous stage ("" = Ekeberg's controller)
  std::vector<double> levels{};      // drive levels of the runs, increasing; empty = the stage's own (walking only)

  // Exact round trip: from_bytes(to_bytes()) == *this. from_bytes throws SceneError.
  std::string to_bytes() const;
  static StageSpec from_bytes(const std::string& bytes);

  friend bool operator==(const StageSpec&, const StageSpec&) = default;
};

// One gene: its name, what it sets (a scene key or a named model parameter), its range and unit.
// gene g ∈ [0, 1] gives value = min + g · (max − min).
struct GeneSpec {
  std::string name;    // e.g. "w.EIN>CIN.ipsi"
  std::string target;  // the scene key it sets, e.g. "neural.connections[1].weight", or a parameter name
  double min = 0.0;
  double max = 1.0;
  std::string unit;    // "1" for dimensionless, "segment" for extents
  double value(double gene) const { return min + gene * (max - min); }

  friend bool operator==(const GeneSpec&, const GeneSpec&) = default;
};

// The stages, in evolution order: oscillator, coupling, feedback, oscillator_bio, coupling_bio.
std::vector<std::string> stage_names();

// The genes of a stage given its spec (the coupling stages' genes depend on the input segment).
// Throws SceneError for an unknown stage or a bad spec.
std::vector<GeneSpec> stage_genes(const StageSpec& spec);

// The problem of a stage. describe() is {kStageProblemKind, spec.to_bytes()}. Throws SceneError
// naming the stage, scene or from-genome file and field when the spec is bad.
std::unique_ptr<ga::Problem> make_stage_problem(const StageSpec& spec);

// The kind of ga::ProblemDescription a stage problem gives, and the factory that rebuilds it.
inline constexpr const char* kStageProblemKind = "animat.stage";
ga::ProblemFactory stage_problem_factory();

// Per-stage GA defaults (population, generations, ...): docs/evolution.md section 2 says why.
// Throws SceneError for an unknown stage.
ga::GaParameters stage_ga_defaults(const std::string& stage);

// best.json: a genome and everything needed to rebuild and re-score its controller.
struct GenomeFile {
  std::string stage;
  std::vector<GeneSpec> genes;
  ga::Genome genome;               // one gene per GeneSpec, each in [0, 1]
  double fitness = 0.0;
  std::vector<std::pair<std::string, double>> metrics;
  bool failed = false;
  std::string failure;             // reason, "" unless failed
  StageSpec spec;
  std::uint64_t seed = 0;
  std::uint64_t generation = 0;

  // JSON text (docs/evolution.md, "best.json"); doubles in the shortest exact form.
  std::string to_json() const;
  // Validates: every field present with its type, numbers finite, genes in [0, 1], genes and
  // genome of the stage's dimension and matching stage_genes(spec). Throws SceneError
  // "<name>: <field>: <problem>".
  static GenomeFile from_json(const std::string& text, const std::string& name);
  static GenomeFile read(const std::filesystem::path& file);  // from_json of the file's text

  friend bool operator==(const GenomeFile&, const GenomeFile&) = default;
};

// The scene a genome is evaluated on, at the stage's reference drive: the scene of
// `animat simulate --genome`. The stage's other evaluation scenes differ only in drive.global /
// drive.extra (docs/evolution.md section 2).
Scene scene_for_genome(const GenomeFile& file);

// The evolved controller of a genome applied to a user's scene: its network parameters
// (connections, drive weights, extents, edge cells; for a walking genome also the walking
// connections, on a salamander scene only) replace the scene's; everything else stays.
// Throws SceneError when the scene cannot hold it (e.g. a 1-segment scene for a coupling genome).
void apply_genome(Scene& scene, const GenomeFile& file);

// A network as scene keys, the text of a scene file's part that holds it: [neural.drive_weight],
// every [[neural.connections]] with its extents, and the edge cells' gain and connections when it
// has any. Doubles in the shortest form that reads back exactly.
std::string network_toml(const neural::CpgParams& cpg);

// The scene file of a genome's controller (`animat simulate --genome FILE --save-scene OUT`): its
// stage's shipped scene as base and the evolved network (network_toml). `name` stands for the
// genome file in the comment and in errors. Throws SceneError for a walking genome (its scene is
// animat table1's walking.toml) and for a genome evolved on a scene of its own (--scene, --set).
std::string genome_scene_toml(const GenomeFile& file, const std::string& name);

}  // namespace animat::scenes
