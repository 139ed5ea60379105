#pragma once
// The stages of the paper's staged evolution (Ijspeert, Hallam & Willshaw 1998, sections 3 and 4)
// as ga::Problems: the fitness functions live in scenes/, never in ga/. A stage problem is built
// from plain data (StageSpec), maps each gene linearly onto one model parameter (GeneSpec), and
// scores a genome by running the scenes of its evaluation. The stages themselves are the
// registry's (evolution_stage.hpp); these functions reach them by the spec's stage name. Formulas and where every
// number comes from: docs/evolution.md, section 2.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "animat/ga/algorithm.hpp"
#include "animat/ga/problem.hpp"
#include "animat/neural/walking.hpp"
#include "animat/scenes/gait.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::scenes {

// What a stage evolves on: plain data, self-contained, so a remote worker, a resume or a replay
// rebuilds the same problem from it anywhere, whatever the scene files on disk hold by then.
struct StageSpec {
  std::string stage;  // a registered stage (stage_names())
  // The scene's text with every `base` merged in (resolved_scene_toml). "" = the stage's shipped
  // scene, read and merged when the spec is resolved (resolve_stage_spec, make_stage_problem).
  std::string scene_toml;
  std::string scene_name;  // stands for the scene file in messages
  // The shipped scene file (a name in the scenes directory) the scene is, "" for a user's scene:
  // `simulate --save-scene` names it as the base of an evolved controller's scene.
  std::string scene_file;
  std::vector<std::string> overrides;      // "dotted.key=value", applied after the stage's run lengths, in order
  std::string from_genome_json;            // best.json text of the previous stage ("" = Ekeberg's controller)
  std::optional<engine::Backend> backend;  // the mechanics of the evaluations; unset = the stage's default
  // The settings a study varies. The walking stage's:
  std::vector<double> levels{};      // drive levels of the runs, increasing; empty = the stage's own
  neural::WalkingGeneRanges ranges;  // the walking genes' weight ranges
  WalkingFitnessParams fitness;      // the walking fitness' ramps
  // A stage's own numbers by name (EvolutionStage::settings(): the lamprey stages' fitness
  // numbers); one left out is the stage's default, which resolve_stage_spec fills in.
  std::map<std::string, double> stage_settings{};

  // JSON (docs/evolution.md, "Stage spec"); exact round trip: from_bytes(to_bytes()) == *this.
  // from_bytes throws SceneError naming the field.
  std::string to_bytes() const;
  static StageSpec from_bytes(const std::string& bytes);

  friend bool operator==(const StageSpec&, const StageSpec&) = default;
};

// A spec of the stage's own scene with these overrides and input genome, the rest unset.
StageSpec stage_spec(std::string stage, std::vector<std::string> overrides = {}, std::string from_genome_json = {});

// The largest previous-stage genome (--from) a spec embeds, bytes: a best.json is a few hundred
// kB at most (the walking stage's, with its scene and its own input genome, about 150 kB).
inline constexpr std::size_t kMaxFromGenomeBytes = 4u << 20;  // 4 MiB
// The most bytes a stage spec (StageSpec::to_bytes) holds: its scene's text (a scene file's bound)
// and its --from genome, each at most doubled by JSON's escapes, and 4 MiB for the overrides and
// settings (twice what a command line can carry). resolve_stage_spec refuses a larger spec, so
// every spec a job writes reads back: 44 MiB.
inline constexpr std::uintmax_t kMaxStageSpecBytes = 2 * (kMaxSceneFileBytes + kMaxFromGenomeBytes) + (4u << 20);
// The most a best.json read by GenomeFile::read may hold: its spec, and as much again for the
// spec's indentation, the genes, the genome and the result (88 MiB). A job whose best.json could
// come out larger is refused before its first generation.
inline constexpr std::uintmax_t kMaxGenomeFileBytes = 2 * kMaxStageSpecBytes;

// The spec with everything filled that a problem is built from: the stage's shipped scene read and
// merged when scene_toml is empty (else the text's bases merged), the backend, the levels and
// every stage setting the stage's defaults when unset. make_stage_problem's describe() holds this
// form. Throws SceneError (a setting the stage does not have, or one outside its range).
StageSpec resolve_stage_spec(StageSpec spec);

// The spec of a command line: the stage, its scene file (empty: the shipped one), --set overrides,
// the --from best.json (empty: Ekeberg's controller; larger than kMaxFromGenomeBytes refused,
// naming the file), the backend and the stage settings (--setting), resolved. Files are read now, once.
StageSpec stage_spec_from_files(const std::string& stage, const std::filesystem::path& scene,
                                const std::vector<std::string>& overrides, const std::filesystem::path& from,
                                std::optional<engine::Backend> backend,
                                const std::map<std::string, double>& settings = {});

// One number of a stage a study varies (EvolutionStage::settings()), with its unit, meaning and
// the range a spec may give it.
struct StageSetting {
  std::string name;  // as --setting and the spec's settings.stage write it
  double default_value = 0.0;
  double min = 0.0, max = 0.0;  // allowed range, inclusive
  std::string unit;             // "Hz", "1", ...
  std::string meaning;          // one line, for --help
  // The value a spec written before the stage had this setting was made with (a spec file that
  // lacks it reads as this); unset: default_value.
  std::optional<double> value_when_absent;
};
// The settings of a stage, in its order (empty for a stage with none). Throws SceneError for an
// unknown stage.
std::vector<StageSetting> stage_settings(const std::string& stage);
// The value of a resolved spec's setting; throws SceneError naming the stage when it has none.
double stage_setting(const StageSpec& resolved, const std::string& name);

// One gene: its name, what it sets (a scene key or a named model parameter), its range and unit.
// gene g ∈ [0, 1] gives value = min + g · (max − min).
struct GeneSpec {
  std::string name;    // e.g. "w.EIN>CIN.ipsi"
  std::string target;  // the scene key it sets, e.g. "neural.connections[1].weight", or a parameter name
  double min = 0.0;
  double max = 1.0;
  std::string unit;  // "1" for dimensionless, "segment" for extents
  double value(double gene) const { return min + gene * (max - min); }

  friend bool operator==(const GeneSpec&, const GeneSpec&) = default;
};

// The registered stages' names, in evolution order (the registry: evolution_stage.hpp).
std::vector<std::string> stage_names();
// Which backend each stage evaluates on by default, for --help: "ode for every stage", or a list.
std::string stage_backends_text();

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
  ga::Genome genome;  // one gene per GeneSpec, each in [0, 1]
  double fitness = 0.0;
  std::vector<std::pair<std::string, double>> metrics;
  bool failed = false;
  std::string failure;  // reason, "" unless failed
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

// A --set override ("dotted.key=value") as a key of a scene file written on the scene it was
// applied to: the key, the value in TOML's form (booleans and arrays as given, a number as the
// shortest text that reads back as the same double, anything else a quoted string), and whether
// it is of the network (neural.*) or of a table entry (key[i]), which cannot be written beside an
// evolved network's tables.
struct OverrideAsKey {
  std::string key, value;
  bool network_or_table_entry = false;
};
OverrideAsKey override_as_key(const std::string& override_text);

// The scene file of a genome's controller (`animat simulate --genome FILE --save-scene OUT`): its
// stage's shipped scene as base and the evolved network (network_toml). `name` stands for the
// genome file in the comment and in errors. Throws SceneError for a walking genome (its scene is
// animat table1's walking.toml) and for a genome evolved on a scene of its own (--scene, --set).
std::string genome_scene_toml(const GenomeFile& file, const std::string& name);

}  // namespace animat::scenes
