// The stage spec, best.json and the stage problem over the registry's stages (evolution_stage.hpp): what
// every stage shares. A stage's genes, scenes, runs and fitness are in its file in stages/.
#include "animat/scenes/problem.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "animat/ga/number_text.hpp"
#include "animat/scenes/evolution_stage.hpp"
#include "animat/scenes/io/read_file.hpp"
#include "animat/scenes/io/shipped_scenes.hpp"
#include "common.hpp"

namespace animat::scenes {
namespace {

// A stage problem: a model's genes and evaluations as a ga::Problem whose description is its spec.
class StageProblem final : public ga::Problem {
 public:
  explicit StageProblem(std::unique_ptr<StageModel> model) : model_(std::move(model)) { model_->prepare(); }
  std::size_t dimension() const override { return model_->genes().size(); }
  double worst_fitness() const override { return 0.0; }  // every stage's fitness is a product of factors in [0, 1]
  std::optional<ga::ProblemDescription> describe() const override {
    return ga::ProblemDescription{kStageProblemKind, model_->spec().to_bytes()};
  }
  ga::EvaluationResult evaluate(std::span<const double> genome) const override { return model_->evaluate(genome); }
  void evaluate_lanes(std::span<const ga::Genome> genomes, std::size_t lanes, ga::LaneQueue& queue) const override {
    model_->evaluate_lanes(genomes, lanes, queue);
  }

 private:
  std::unique_ptr<StageModel> model_;
};

}  // namespace

StageSpec stage_spec(std::string stage, std::vector<std::string> overrides, std::string from_genome_json) {
  StageSpec s;
  s.stage = std::move(stage);
  s.overrides = std::move(overrides);
  s.from_genome_json = std::move(from_genome_json);
  return s;
}

StageSpec resolve_stage_spec(StageSpec spec) {
  const EvolutionStage& stage = stage_named(spec.stage);
  if (spec.scene_toml.empty()) {
    const std::string file = stage.scene_file();
    spec.scene_toml = resolved_scene_file(shipped_scene_file(file));
    spec.scene_file = file;
    if (spec.scene_name.empty()) spec.scene_name = file;
  } else {
    if (spec.scene_name.empty()) spec.scene_name = "<" + spec.stage + ">";
    spec.scene_toml = resolved_scene_toml(spec.scene_toml, spec.scene_name);
  }
  if (!spec.backend) spec.backend = stage.default_backend();
  if (spec.levels.empty()) spec.levels = stage.default_levels();
  const auto settings = stage.settings();
  for (const auto& [name, value] : spec.stage_settings) {
    const std::string& wanted = name;  // clang 14 cannot capture a structured binding
    const auto it = std::find_if(settings.begin(), settings.end(), [&](const auto& x) { return x.name == wanted; });
    if (it == settings.end()) {
      std::string names;
      for (const auto& x : settings) names += (names.empty() ? "" : ", ") + x.name;
      throw SceneError(evolution::stage_error(
          spec.stage,
          "setting " + name + ": unknown; " + (names.empty() ? "the stage has none" : "allowed: " + names)));
    }
    if (!(value >= it->min && value <= it->max))
      throw SceneError(evolution::stage_error(spec.stage, "setting " + name + " = " + ga::exact_text(value) +
                                                              ": allowed " + ga::exact_text(it->min) + " to " +
                                                              ga::exact_text(it->max) + " " + it->unit));
  }
  for (const auto& x : settings) spec.stage_settings.try_emplace(x.name, x.default_value);
  if (spec.from_genome_json.size() > kMaxFromGenomeBytes)
    throw SceneError(
        evolution::stage_error(spec.stage, "the --from genome is " + std::to_string(spec.from_genome_json.size()) +
                                               " bytes; at most " + std::to_string(kMaxFromGenomeBytes) + " (4 MiB)"));
  const std::size_t bytes = spec.to_bytes().size();
  if (bytes > kMaxStageSpecBytes)
    throw SceneError(evolution::stage_error(
        spec.stage, "its spec (the scene with its bases merged, the --set overrides, the --from genome) is " +
                        std::to_string(bytes) + " bytes; at most " + io::byte_limit_text(kMaxStageSpecBytes)));
  return spec;
}

std::unique_ptr<StageModel> build_stage_model(const StageSpec& spec_in) {
  const StageSpec spec = resolve_stage_spec(spec_in);
  const EvolutionStage& stage = stage_named(spec.stage);
  std::optional<Scene> from;
  if (!spec.from_genome_json.empty()) {
    const GenomeFile prev = GenomeFile::from_json(spec.from_genome_json, "--from genome");
    if (!stage.takes_from(stage_named(prev.stage)))
      throw SceneError("--from genome: stage " + spec.stage +
                       (stage.has_body() ? " does not take a genome of stage " + prev.stage + " as its input controller"
                                         : " takes no input controller (it evolves its segment from nothing)"));
    from = scene_for_genome(prev);
  }
  return stage.build(spec, from ? &*from : nullptr);
}

ga::Genome ekeberg_genome(const StageSpec& spec) {
  const auto model = build_stage_model(spec);
  return model->encode(model->base());
}

StageSpec stage_spec_from_files(const std::string& stage, const std::filesystem::path& scene,
                                const std::vector<std::string>& overrides, const std::filesystem::path& from,
                                std::optional<engine::Backend> backend, const std::map<std::string, double>& settings) {
  StageSpec spec;
  spec.stage = stage;
  spec.stage_settings = settings;
  if (!scene.empty()) {
    try {
      spec.scene_toml = resolved_scene_file(scene);
    } catch (const SceneError& e) {
      throw SceneError(std::string("--scene: ") + e.what(), e.key, scene.string(), e.line);
    }
    spec.scene_name = scene.string();
  }
  spec.overrides = overrides;
  spec.backend = backend;
  if (!from.empty()) {
    try {
      spec.from_genome_json = io::read_file(from, kMaxFromGenomeBytes, "genome file");
    } catch (const io::ReadError& e) {
      throw SceneError(std::string("--from: ") + e.what(), "", from.string());
    }
    GenomeFile::from_json(spec.from_genome_json, from.string());  // its own errors name the file
  }
  return resolve_stage_spec(std::move(spec));
}

std::vector<std::string> stage_names() {
  std::vector<std::string> out;
  for (const EvolutionStage* s : evolution_stages()) out.push_back(s->name());
  return out;
}

std::string stage_backends_text() {
  // Stages listed by backend, in registry order: "ode for every stage" when they share one.
  std::vector<std::pair<std::string, std::string>> by;  // backend, its stages
  for (const EvolutionStage* s : evolution_stages()) {
    const std::string b = engine::to_string(s->default_backend());
    auto it = std::find_if(by.begin(), by.end(), [&](const auto& x) { return x.first == b; });
    if (it == by.end())
      by.emplace_back(b, s->name());
    else
      it->second += ", " + s->name();
  }
  if (by.size() == 1) return by.front().first + " for every stage";
  std::string t;
  for (const auto& [b, names] : by) t += (t.empty() ? "" : "; ") + b + " for " + names;
  return t;
}

std::vector<GeneSpec> stage_genes(const StageSpec& spec) { return build_stage_model(spec)->genes(); }

std::unique_ptr<ga::Problem> make_stage_problem(const StageSpec& spec) {
  return std::make_unique<StageProblem>(build_stage_model(spec));
}

ga::ProblemFactory stage_problem_factory() {
  return [](const std::string& data) { return make_stage_problem(StageSpec::from_bytes(data)); };
}

ga::GaParameters stage_ga_defaults(const std::string& stage) { return stage_named(stage).ga_defaults(); }

std::vector<StageSetting> stage_settings(const std::string& stage) { return stage_named(stage).settings(); }

double stage_setting(const StageSpec& resolved, const std::string& name) {
  const auto it = resolved.stage_settings.find(name);
  if (it == resolved.stage_settings.end())
    throw SceneError(evolution::stage_error(resolved.stage, "the spec has no setting " + name));
  return it->second;
}

// --- The stage spec and best.json as JSON ---
namespace {
using nlohmann::json;
using ojson = nlohmann::ordered_json;

constexpr const char* kSpecFormat = "animat.stage-spec";
constexpr std::uint64_t kSpecVersion = 2;  // version 1 was a length-prefixed text
constexpr const char* kGenomeFormat = "animat.genome";
constexpr std::uint64_t kGenomeVersion = 2;  // version 2: the spec self-contained

[[noreturn]] void bad(const std::string& name, const std::string& field, const std::string& what) {
  throw SceneError(name + ": " + field + ": " + what);
}

std::string at(const std::string& where, const char* key) { return where.empty() ? key : where + "." + key; }

const json& field(const json& j, const char* key, const std::string& name, const std::string& where,
                  json::value_t type) {
  auto it = j.find(key);
  const std::string f = at(where, key);
  if (it == j.end()) bad(name, f, "missing");
  const bool number = type == json::value_t::number_float;
  const bool ok = number                                   ? it->is_number()
                  : type == json::value_t::number_unsigned ? it->is_number_unsigned()
                                                           : it->type() == type;
  if (!ok) bad(name, f, std::string("wrong type (") + it->type_name() + ")");
  return *it;
}

double finite(const json& j, const char* key, const std::string& name, const std::string& where) {
  auto it = j.find(key);
  if (it != j.end() && (it->is_null() || it->is_string())) bad(name, at(where, key), "not a finite number");
  const double v = field(j, key, name, where, json::value_t::number_float).get<double>();
  if (!std::isfinite(v)) bad(name, at(where, key), "not a finite number");
  return v;
}

// Any double, the non-finite ones as the strings "nan", "inf", "-inf" (JSON has no such numbers).
json any_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}
double any_number(const json& j, const char* key, const std::string& name, const std::string& where) {
  auto it = j.find(key);
  if (it != j.end() && it->is_string()) {
    const auto& t = it->get_ref<const std::string&>();
    if (t == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (t == "inf") return std::numeric_limits<double>::infinity();
    if (t == "-inf") return -std::numeric_limits<double>::infinity();
    bad(name, at(where, key), "\"" + t.substr(0, 40) + "\" is neither a number nor \"nan\", \"inf\", \"-inf\"");
  }
  return field(j, key, name, where, json::value_t::number_float).get<double>();
}

std::string text(const json& j, const char* key, const std::string& name, const std::string& where) {
  return field(j, key, name, where, json::value_t::string).get<std::string>();
}

json parse_json(const std::string& text_in, const std::string& name) {
  try {
    return json::parse(text_in);
  } catch (const json::parse_error& e) {
    bad(name, "(file)", std::string("not valid JSON (truncated?): ") + e.what());
  } catch (const json::out_of_range& e) {
    // A number too large for a double (1e999) is refused by the parser as out_of_range, not parse_error.
    bad(name, "(file)", std::string("a number out of range: ") + e.what());
  }
}

void check_format(const json& j, const char* format, std::uint64_t version, const std::string& name,
                  const std::string& where) {
  if (!j.is_object()) bad(name, where.empty() ? "(file)" : where, "not a JSON object");
  if (text(j, "format", name, where) != format) bad(name, at(where, "format"), std::string("not \"") + format + "\"");
  const auto v = field(j, "version", name, where, json::value_t::number_unsigned).get<std::uint64_t>();
  if (v != version)
    bad(name, at(where, "version"),
        "version " + std::to_string(v) + "; this animat reads version " + std::to_string(version) +
            " (rewrite the file with the command that made it)");
}

ojson spec_json(const StageSpec& s) {
  ojson j;
  j["format"] = kSpecFormat;
  j["version"] = kSpecVersion;
  j["stage"] = s.stage;
  j["scene"] = {{"name", s.scene_name}, {"file", s.scene_file}, {"toml", s.scene_toml}};
  j["overrides"] = s.overrides;
  j["backend"] = s.backend ? ojson(engine::to_string(*s.backend)) : ojson(nullptr);
  j["from_genome"] = s.from_genome_json;
  j["settings"] = {
      {"levels", s.levels},
      {"gene_ranges", {{"inhibitory_max", s.ranges.inhibitory_max}, {"excitatory_max", s.ranges.excitatory_max}}},
      {"fitness",
       {{"floor", s.fitness.floor},
        {"speed_full_m_s", s.fitness.speed_full_m_s},
        {"range_full_m_s", s.fitness.range_full_m_s},
        {"ground_full_fraction", s.fitness.ground_full_fraction}}},
      {"stage", s.stage_settings}};
  return j;
}

StageSpec spec_of_json(const json& j, const std::string& name, const std::string& where) {
  check_format(j, kSpecFormat, kSpecVersion, name, where);
  StageSpec s;
  s.stage = text(j, "stage", name, where);
  const std::string sw = at(where, "scene");
  const json& scene = field(j, "scene", name, where, json::value_t::object);
  s.scene_name = text(scene, "name", name, sw);
  s.scene_file = text(scene, "file", name, sw);
  s.scene_toml = text(scene, "toml", name, sw);
  const json& ov = field(j, "overrides", name, where, json::value_t::array);
  for (size_t i = 0; i < ov.size(); ++i) {
    if (!ov[i].is_string()) bad(name, at(where, "overrides") + "[" + std::to_string(i) + "]", "not a string");
    s.overrides.push_back(ov[i].get<std::string>());
  }
  auto be = j.find("backend");
  if (be == j.end()) bad(name, at(where, "backend"), "missing");
  if (!be->is_null()) {
    if (!be->is_string()) bad(name, at(where, "backend"), "not a string or null");
    const auto& v = be->get_ref<const std::string&>();
    if (v == "ode")
      s.backend = engine::Backend::Ode;
    else if (v == "reference")
      s.backend = engine::Backend::Reference;
    else
      bad(name, at(where, "backend"), "\"" + v.substr(0, 40) + "\"; allowed: \"ode\", \"reference\", null");
  }
  s.from_genome_json = text(j, "from_genome", name, where);
  if (s.from_genome_json.size() > kMaxFromGenomeBytes)
    bad(name, at(where, "from_genome"),
        std::to_string(s.from_genome_json.size()) + " bytes; at most " + std::to_string(kMaxFromGenomeBytes) +
            " (4 MiB)");
  const std::string tw = at(where, "settings");
  const json& st = field(j, "settings", name, where, json::value_t::object);
  const json& lv = field(st, "levels", name, tw, json::value_t::array);
  for (size_t i = 0; i < lv.size(); ++i) {
    if (!lv[i].is_number() || !std::isfinite(lv[i].get<double>()))
      bad(name, tw + ".levels[" + std::to_string(i) + "]", "not a finite number");
    s.levels.push_back(lv[i].get<double>());
  }
  const json& r = field(st, "gene_ranges", name, tw, json::value_t::object);
  s.ranges.inhibitory_max = finite(r, "inhibitory_max", name, tw + ".gene_ranges");
  s.ranges.excitatory_max = finite(r, "excitatory_max", name, tw + ".gene_ranges");
  const std::string fw = tw + ".fitness";
  const json& f = field(st, "fitness", name, tw, json::value_t::object);
  s.fitness.floor = finite(f, "floor", name, fw);
  s.fitness.speed_full_m_s = finite(f, "speed_full_m_s", name, fw);
  s.fitness.range_full_m_s = finite(f, "range_full_m_s", name, fw);
  s.fitness.ground_full_fraction = finite(f, "ground_full_fraction", name, fw);
  // A spec written before the stages had settings has none: the stage's defaults.
  if (st.contains("stage")) {
    const std::string sw2 = tw + ".stage";
    const json& ss = field(st, "stage", name, tw, json::value_t::object);
    for (const auto& [k, v] : ss.items()) {
      (void)v;
      s.stage_settings[k] = finite(ss, k.c_str(), name, sw2);
    }
  }
  // A setting the file lacks is one its stage did not have when the file was written: the value
  // it was made with, which a later default must not replace.
  if (const EvolutionStage* stage = find_stage(s.stage))
    for (const auto& x : stage->settings())
      if (x.value_when_absent) s.stage_settings.try_emplace(x.name, *x.value_when_absent);
  return s;
}
}  // namespace

std::string StageSpec::to_bytes() const { return spec_json(*this).dump() + "\n"; }

StageSpec StageSpec::from_bytes(const std::string& bytes) {
  if (bytes.size() > kMaxStageSpecBytes)
    throw SceneError("stage spec: " + std::to_string(bytes.size()) + " bytes; at most " +
                     io::byte_limit_text(kMaxStageSpecBytes));
  return spec_of_json(parse_json(bytes, "stage spec"), "stage spec", "");
}

std::string GenomeFile::to_json() const {
  ojson j;
  j["format"] = kGenomeFormat;
  j["version"] = kGenomeVersion;
  j["stage"] = stage;
  ojson g = ojson::array();
  for (size_t i = 0; i < genes.size(); ++i)
    g.push_back({{"name", genes[i].name},
                 {"target", genes[i].target},
                 {"min", genes[i].min},
                 {"max", genes[i].max},
                 {"unit", genes[i].unit},
                 {"value", i < genome.size() ? genes[i].value(genome[i]) : 0.0}});
  j["genes"] = g;
  j["genome"] = genome;
  j["fitness"] = fitness;
  ojson m = ojson::array();
  for (const auto& [k, v] : metrics) m.push_back({{"name", k}, {"value", any_number(v)}});
  j["metrics"] = m;
  j["failed"] = failed;
  j["failure"] = failure;
  j["spec"] = spec_json(spec);
  j["seed"] = seed;
  j["generation"] = generation;
  return j.dump(2) + "\n";
}

GenomeFile GenomeFile::from_json(const std::string& text_in, const std::string& name) {
  const json j = parse_json(text_in, name);
  check_format(j, kGenomeFormat, kGenomeVersion, name, "");
  GenomeFile f;
  f.stage = text(j, "stage", name, "");
  const auto known = stage_names();
  if (std::find(known.begin(), known.end(), f.stage) == known.end())
    bad(name, "stage", "unknown stage \"" + f.stage + "\"");
  const json& genes = field(j, "genes", name, "", json::value_t::array);
  for (size_t i = 0; i < genes.size(); ++i) {
    const std::string w = "genes[" + std::to_string(i) + "]";
    if (!genes[i].is_object()) bad(name, w, "not an object");
    GeneSpec g{text(genes[i], "name", name, w), text(genes[i], "target", name, w), finite(genes[i], "min", name, w),
               finite(genes[i], "max", name, w), text(genes[i], "unit", name, w)};
    finite(genes[i], "value", name, w);
    f.genes.push_back(std::move(g));
  }
  const json& genome = field(j, "genome", name, "", json::value_t::array);
  for (size_t i = 0; i < genome.size(); ++i) {
    const std::string w = "genome[" + std::to_string(i) + "]";
    if (!genome[i].is_number()) bad(name, w, "not a number");
    const double v = genome[i].get<double>();
    if (!(v >= ga::kGeneMin && v <= ga::kGeneMax)) bad(name, w, std::to_string(v) + " is outside [0, 1]");
    f.genome.push_back(v);
  }
  f.fitness = finite(j, "fitness", name, "");
  const json& metrics = field(j, "metrics", name, "", json::value_t::array);
  for (size_t i = 0; i < metrics.size(); ++i) {
    const std::string w = "metrics[" + std::to_string(i) + "]";
    if (!metrics[i].is_object()) bad(name, w, "not an object");
    // A metric the run could not measure (the lag of a segment that does not oscillate) is NaN,
    // written "nan"; it reads back as NaN.
    const std::string metric = text(metrics[i], "name", name, w);
    f.metrics.emplace_back(metric, any_number(metrics[i], "value", name, w));
  }
  f.failed = field(j, "failed", name, "", json::value_t::boolean).get<bool>();
  f.failure = text(j, "failure", name, "");
  f.spec = spec_of_json(field(j, "spec", name, "", json::value_t::object), name, "spec");
  f.seed = field(j, "seed", name, "", json::value_t::number_unsigned).get<std::uint64_t>();
  f.generation = field(j, "generation", name, "", json::value_t::number_unsigned).get<std::uint64_t>();
  if (f.spec.stage != f.stage)
    bad(name, "spec.stage", "\"" + f.spec.stage + "\" differs from stage \"" + f.stage + "\"");
  if (f.spec.scene_toml.empty()) bad(name, "spec.scene.toml", "empty: a genome file holds its scene's text");
  std::vector<GeneSpec> expected;
  try {
    expected = stage_genes(f.spec);
  } catch (const SceneError& e) {
    bad(name, "spec", std::string("the stage cannot be rebuilt: ") + e.what());
  }
  if (f.genome.size() != expected.size())
    bad(name, "genome",
        std::to_string(f.genome.size()) + " genes; stage " + f.stage + " has " + std::to_string(expected.size()));
  if (f.genes != expected) bad(name, "genes", "do not match the genes of stage " + f.stage + " for this spec");
  return f;
}

GenomeFile GenomeFile::read(const std::filesystem::path& file) {
  try {
    return from_json(io::read_file(file, kMaxGenomeFileBytes, "genome file"), file.string());
  } catch (const io::ReadError& e) {
    throw SceneError(e.what(), "", file.string());
  }
}

Scene scene_for_genome(const GenomeFile& file) {
  Scene s = build_stage_model(file.spec)->reference_scene(file.genome);
  validate(s);
  return s;
}

void apply_genome(Scene& scene, const GenomeFile& file) {
  const Scene evolved = scene_for_genome(file);
  // A chain's evolved extents would be dropped silently by a one-segment scene.
  if (evolved.cpg.segments > 1 && scene.cpg.segments == 1)
    throw SceneError(scene.path.string() + ": neural.segments = 1: the " + file.stage + " genome is a " +
                     std::to_string(evolved.cpg.segments) + "-segment controller (its extents need a chain)");
  stage_named(file.stage).apply_controller(scene, evolved);
  validate(scene);
}

std::string network_toml(const neural::CpgParams& cpg) {
  const auto num = [](double v) { return ga::exact_text(v); };
  std::string t = "\n[neural.drive_weight]\n";
  for (std::size_t i = 0; i < evolution::kTargets.size(); ++i)
    t += evolution::unit_name(evolution::kTargets[i]) + " = " + num(cpg.drive_weight[i]) + "\n";
  for (const auto& c : cpg.connections) {
    t += "\n[[neural.connections]]\nfrom = \"" + evolution::unit_name(c.from) + "\"\nto = \"" +
         evolution::unit_name(c.to) + "\"\ncontralateral = " + (c.contralateral ? "true" : "false") +
         "\nweight = " + num(c.weight) + "\nrostral_extent = " + std::to_string(c.rostral_extent) +
         "\ncaudal_extent = " + std::to_string(c.caudal_extent) + "\n";
  }
  if (!cpg.edge_cell_connections.empty())
    t += "\n[neural.edge_cells]\ngain_per_m = " + num(cpg.edge_cell_gain_per_m) + "\n";
  for (const auto& c : cpg.edge_cell_connections) {
    t += "\n[[neural.edge_cells.connections]]\nto = \"" + evolution::unit_name(c.to) +
         "\"\ncontralateral = " + (c.contralateral ? "true" : "false") + "\nweight = " + num(c.weight) +
         "\nrostral_extent = " + std::to_string(c.rostral_extent) +
         "\ncaudal_extent = " + std::to_string(c.caudal_extent) + "\n";
  }
  return t;
}

namespace {

// A --set value in TOML's form (override_as_key).
std::string toml_value(const std::string& text) {
  if (text == "true" || text == "false" || (!text.empty() && text.front() == '[')) return text;
  double number = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), number);
  if (ec == std::errc() && end == text.data() + text.size() && std::isfinite(number)) {
    char shortest[32];
    return std::string(shortest, std::to_chars(shortest, shortest + sizeof shortest, number).ptr);
  }
  const std::string bare =
      text.size() >= 2 && text.front() == '"' && text.back() == '"' ? text.substr(1, text.size() - 2) : text;
  std::string quoted = "\"";
  for (char c : bare) quoted += c == '"' || c == '\\' ? std::string("\\") + c : std::string(1, c);
  return quoted + "\"";
}

}  // namespace

OverrideAsKey override_as_key(const std::string& o) {
  const auto eq = o.find('=');
  OverrideAsKey k;
  k.key = o.substr(0, eq);
  k.value = toml_value(eq == std::string::npos ? "" : o.substr(eq + 1));
  k.network_or_table_entry = k.key.rfind("neural.", 0) == 0 || k.key.find('[') != std::string::npos;
  return k;
}

std::string genome_scene_toml(const GenomeFile& file, const std::string& name) {
  const EvolutionStage* stage = find_stage(file.stage);
  if (!stage) throw SceneError(name + ": " + evolution::stage_error(file.stage, "unknown"));
  if (const std::string why = stage->why_no_network_scene(); !why.empty())
    throw SceneError(name + ": stage " + file.stage + ": " + why);
  // The network alone fits only the scene it was evolved on; a scene of the user's own is not in
  // the shipped folder to be named as a base.
  if (file.spec.scene_file.empty())
    throw SceneError(name +
                     ": spec: the genome was evolved on a scene of its own (--scene); only a genome evolved on "
                     "the stage's built-in scene, with or without --set, can be written as a scene based on it");
  // Its --set overrides become keys of the scene (dotted keys, before the network's tables), each
  // value in TOML's form: the scene it evolved on is the base with them.
  std::string keys;
  for (const std::string& o : file.spec.overrides) {
    const OverrideAsKey k = override_as_key(o);
    if (k.network_or_table_entry)
      throw SceneError(name + ": spec.overrides: " + o +
                       ": an override of the network or of a table entry cannot be written beside the evolved "
                       "network; only the other keys can");
    keys += k.key + " = " + k.value + "\n";
  }
  const Scene s = scene_for_genome(file);
  char buf[160];
  std::snprintf(buf, sizeof buf, "seed %llu, generation %llu, fitness %.6g", static_cast<unsigned long long>(file.seed),
                static_cast<unsigned long long>(file.generation), file.fitness);
  // The file name alone: a scene file is shipped, and the folder it was made in is not its business.
  std::string t = "# The evolved " + file.stage + " controller of " + std::filesystem::path(name).filename().string() +
                  " (" + buf +
                  "): its network on the stage's scene.\n# Written by `animat simulate --genome FILE --save-scene OUT` "
                  "(docs/evolution.md).\n";
  t += "base = \"" + file.spec.scene_file + "\"\n";
  t += "description = \"Evolved " + file.stage + " controller (" + buf + ")\"\n";
  if (!keys.empty()) t += "# The --set overrides it evolved with.\n" + keys;
  return t + network_toml(s.cpg);
}

}  // namespace animat::scenes
