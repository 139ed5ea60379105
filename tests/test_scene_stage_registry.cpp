// The stage registry (scenes/evolution_stage.hpp): a stage added by a test with one class and one
// register_stage call is a stage like the built-in ones (its problem, its description and the
// factory that rebuilds it, its best.json round trip, the --help text), the walk-through of
// docs/evolution.md "Adding a stage"; and every stage's encode is the inverse of its decode.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "animat/scenes/evolution_stage.hpp"
#include "animat/scenes/problem.hpp"

namespace animat::scenes {
namespace {

// --- A newcomer's stage: one gene, the EIN's drive weight, scored without a run -------------
constexpr const char* kTestStage = "test_drive";

class TestDriveModel final : public StageModel {
 public:
  using StageModel::StageModel;
  Scene decode(std::span<const double> genome) const override {
    check_size(genome);
    Scene s = base();
    s.cpg.drive_weight[0] = genes()[0].value(genome[0]);
    return s;
  }
  ga::Genome encode(const Scene& scene) const override {
    const GeneSpec& g = genes()[0];
    return {std::clamp((scene.cpg.drive_weight[0] - g.min) / (g.max - g.min), 0.0, 1.0)};
  }
  // Highest at a drive weight of 7; a function of the genome alone, so the test can predict it.
  ga::EvaluationResult evaluate(std::span<const double> genome) const override {
    const double w = decode(genome).cpg.drive_weight[0];
    return {1.0 / (1.0 + std::abs(w - 7.0)), {{"drive_EIN", w}}, false, ""};
  }
};

class TestDriveStage final : public EvolutionStage {
 public:
  std::string name() const override { return kTestStage; }
  std::string scene_file() const override { return "ekeberg_segment.toml"; }
  StageSceneKind scene_kind() const override { return StageSceneKind::Segment; }
  engine::Backend default_backend() const override { return engine::Backend::Reference; }
  ga::GaParameters ga_defaults() const override { return {.population = 4, .children = 4, .generations = 2}; }
  std::unique_ptr<StageModel> build(const StageSpec& spec, const Scene* from) const override {
    Scene base = parse_scene(spec.scene_toml, spec.scene_name);
    base.backend = *spec.backend;
    for (const auto& o : spec.overrides) apply_override(base, o);
    if (from) apply_controller(base, *from);
    validate(base);
    std::vector<GeneSpec> genes{{"drive.EIN", "neural.drive_weight.EIN", 0.0, 10.0, "1"}};
    return std::make_unique<TestDriveModel>(spec, std::move(base), std::move(genes));
  }
};

// The one registry call, made once for the whole test program.
const EvolutionStage& test_stage() {
  static const EvolutionStage& s = []() -> const EvolutionStage& {
    register_stage(std::make_unique<TestDriveStage>());
    return stage_named(kTestStage);
  }();
  return s;
}

TEST(StageRegistry, ATestStageIsListedAfterTheBuiltInOnes) {
  test_stage();
  const auto names = stage_names();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.back(), kTestStage);
  EXPECT_EQ(std::count(names.begin(), names.end(), kTestStage), 1);
  EXPECT_EQ(find_stage(kTestStage), &test_stage());
  EXPECT_EQ(find_stage("no_such_stage"), nullptr);
  EXPECT_THROW(stage_named("no_such_stage"), SceneError);
  EXPECT_THROW(register_stage(std::make_unique<TestDriveStage>()), SceneError);  // the name is taken
  EXPECT_EQ(stage_ga_defaults(kTestStage).population, 4u);
  // The --help text is built from the stages: the built-in ones on ODE, this one on the reference.
  EXPECT_NE(stage_backends_text().find("reference for test_drive"), std::string::npos) << stage_backends_text();
  EXPECT_NE(stage_backends_text().find("ode for oscillator, "), std::string::npos) << stage_backends_text();
}

TEST(StageRegistry, ATestStageIsAProblemItsDescriptionRebuilds) {
  test_stage();
  const StageSpec spec = stage_spec(kTestStage, {"drive.global=0.5"});
  const auto p = make_stage_problem(spec);
  ASSERT_EQ(p->dimension(), 1u);
  const auto r = p->evaluate(ga::Genome{0.7});
  EXPECT_FALSE(r.failed);
  EXPECT_EQ(r.fitness, 1.0 / (1.0 + std::abs(GeneSpec{"", "", 0.0, 10.0, "1"}.value(0.7) - 7.0)));
  const auto d = p->describe();
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, kStageProblemKind);
  const StageSpec back = StageSpec::from_bytes(d->data);
  EXPECT_EQ(back.stage, kTestStage);
  EXPECT_EQ(back.backend, engine::Backend::Reference);  // the stage's default, resolved
  EXPECT_EQ(back, resolve_stage_spec(spec));
  const auto rebuilt = stage_problem_factory()(d->data);
  ASSERT_EQ(rebuilt->dimension(), 1u);
  const auto r2 = rebuilt->evaluate(ga::Genome{0.7});
  EXPECT_EQ(r2.fitness, r.fitness);
  EXPECT_EQ(r2.metrics, r.metrics);
}

TEST(StageRegistry, ATestStageGenomeFileRoundTripsAndGivesItsScene) {
  test_stage();
  GenomeFile f;
  f.stage = kTestStage;
  f.spec = resolve_stage_spec(stage_spec(kTestStage));
  f.genes = stage_genes(f.spec);
  f.genome = ekeberg_genome(f.spec);  // the shipped segment's own drive weight
  f.fitness = 0.5;
  f.metrics = {{"drive_EIN", std::nan("")}};
  f.seed = 3;
  f.generation = 1;
  const GenomeFile back = GenomeFile::from_json(f.to_json(), "test.best.json");
  EXPECT_EQ(back.to_json(), f.to_json());
  EXPECT_TRUE(std::isnan(back.metrics[0].second));
  const Scene base = parse_scene(f.spec.scene_toml, f.spec.scene_name);
  EXPECT_DOUBLE_EQ(scene_for_genome(back).cpg.drive_weight[0], base.cpg.drive_weight[0]);
  // A genome of a stage the reader does not know is refused, naming the field.
  std::string other = f.to_json();
  for (std::size_t at; (at = other.find("\"test_drive\"")) != std::string::npos;)
    other.replace(at, 12, "\"test_nope\"");
  try {
    GenomeFile::from_json(other, "x.json");
    ADD_FAILURE() << "an unknown stage was read";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("x.json: stage: unknown stage"), std::string::npos) << e.what();
  }
}

// Every stage's encode inverts its decode: the genome of its own scene decodes to a scene whose
// genome is the same (the genes' grid is the encode's fixed point).
TEST(StageRegistry, EveryStagesEncodeInvertsItsDecode) {
  for (const EvolutionStage* stage : evolution_stages()) {
    const auto model = build_stage_model(stage_spec(stage->name()));
    const ga::Genome g = model->encode(model->base());
    ASSERT_EQ(g.size(), model->genes().size()) << stage->name();
    for (double x : g) EXPECT_TRUE(x >= 0.0 && x <= 1.0) << stage->name();
    const ga::Genome again = model->encode(model->decode(g));
    ASSERT_EQ(again.size(), g.size());
    for (std::size_t i = 0; i < g.size(); ++i) EXPECT_NEAR(again[i], g[i], 1e-12) << stage->name() << " gene " << i;
    EXPECT_EQ(g, ekeberg_genome(stage_spec(stage->name()))) << stage->name();
  }
}

}  // namespace
}  // namespace animat::scenes
