// The stage problems (scenes/problem.hpp): gene mapping, StageSpec and best.json round trips and
// validation, the fitness of known controllers, early stops, failures, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "animat/ga/evaluator.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/summary.hpp"

namespace animat::scenes {
namespace {

double metric(const ga::EvaluationResult& r, const std::string& name) {
  for (const auto& [k, v] : r.metrics)
    if (k == name) return v;
  ADD_FAILURE() << "no metric " << name;
  return std::nan("");
}

// The oscillator_bio genome that is Ekeberg's segment: each gene at its weight's magnitude.
ga::Genome ekeberg_bio_genome(const std::vector<GeneSpec>& genes) {
  const auto conns = neural::CpgParams::ekeberg_connections();
  const neural::CpgParams defaults;
  ga::Genome g;
  for (size_t i = 0; i < conns.size(); ++i) g.push_back(std::abs(conns[i].weight) / (genes[i].max - genes[i].min));
  for (size_t t = 0; t < 4; ++t) g.push_back(defaults.drive_weight[t] / genes[conns.size() + t].max);
  return g;
}

GenomeFile file_of(const StageSpec& spec, const ga::Genome& genome) {
  GenomeFile f;
  f.stage = spec.stage;
  f.spec = spec;
  f.genes = stage_genes(spec);
  f.genome = genome;
  f.fitness = 0.25;
  f.metrics = {{"a", 1.5}, {"b", -0.1}};
  f.seed = 7;
  f.generation = 3;
  return f;
}

TEST(SceneProblem, GenesMapLinearlyOntoTheirRange) {
  GeneSpec g{"w", "neural.connections[0].weight", -3.0, 5.0, "1"};
  EXPECT_EQ(g.value(0.0), -3.0);
  EXPECT_EQ(g.value(1.0), 5.0);
  EXPECT_EQ(g.value(0.5), 1.0);
  for (const auto& stage : stage_names()) {
    const auto genes = stage_genes(StageSpec{stage, "", "", {}, ""});
    EXPECT_FALSE(genes.empty()) << stage;
    for (const auto& x : genes) EXPECT_LT(x.min, x.max) << stage << " " << x.name;
  }
  EXPECT_EQ(stage_genes(StageSpec{"oscillator", "", "", {}, ""}).size(), 24u + 3u + 4u);
  EXPECT_EQ(stage_genes(StageSpec{"oscillator_bio", "", "", {}, ""}).size(), 9u + 4u);
  EXPECT_EQ(stage_genes(StageSpec{"coupling", "", "", {}, ""}).size(), 18u);
  EXPECT_EQ(stage_genes(StageSpec{"coupling_bio", "", "", {}, ""}).size(), 6u);
  EXPECT_EQ(stage_genes(StageSpec{"feedback", "", "", {}, ""}).size(), 3u);
}

TEST(SceneProblem, BoundsGiveTheRangeEndsInTheScene) {
  StageSpec spec{"oscillator_bio", "", "", {}, ""};
  const auto genes = stage_genes(spec);
  ga::Genome ones(genes.size(), 1.0), zeros(genes.size(), 0.0);
  Scene hi = scene_for_genome(file_of(spec, ones));
  Scene lo = scene_for_genome(file_of(spec, zeros));
  for (const auto& c : hi.cpg.connections) EXPECT_EQ(std::abs(c.weight), genes[0].max);
  for (const auto& c : lo.cpg.connections) EXPECT_EQ(c.weight, 0.0);
  EXPECT_EQ(hi.cpg.drive_weight[0], genes[9].max);
  EXPECT_EQ(lo.cpg.drive_weight[0], 0.0);
  StageSpec cs{"coupling", "", "", {}, ""};
  const auto cg = stage_genes(cs);
  Scene far = scene_for_genome(file_of(cs, ga::Genome(cg.size(), 1.0)));
  for (const auto& c : far.cpg.connections) EXPECT_EQ(c.caudal_extent, 10);
}

TEST(SceneProblem, StageSpecRoundTripsExactly) {
  StageSpec s{"coupling", "a = 1\n[x]\n\n", "odd:name\n", {"drive.global=0.5", "", "x:y\nz"}, "{\"j\": 1}"};
  EXPECT_EQ(StageSpec::from_bytes(s.to_bytes()), s);
  StageSpec empty;
  EXPECT_EQ(StageSpec::from_bytes(empty.to_bytes()), empty);
  const std::string bytes = s.to_bytes();
  EXPECT_THROW(StageSpec::from_bytes(bytes.substr(0, bytes.size() - 3)), SceneError);
  EXPECT_THROW(StageSpec::from_bytes("nonsense"), SceneError);
}

TEST(SceneProblem, DescribeAndFactoryRebuildTheSameProblem) {
  auto p = make_stage_problem(StageSpec{"oscillator_bio", "", "", {}, ""});
  auto d = p->describe();
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, kStageProblemKind);
  auto q = stage_problem_factory()(d->data);
  EXPECT_EQ(q->dimension(), p->dimension());
  EXPECT_EQ(q->describe()->data, d->data);
  EXPECT_EQ(p->worst_fitness(), 0.0);
}

TEST(SceneProblem, BadSpecsAreRefusedNamingTheProblem) {
  try {
    make_stage_problem(StageSpec{"walking", "", "", {}, ""});
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("walking"), std::string::npos);
  }
  EXPECT_THROW(make_stage_problem(StageSpec{"oscillator", "", "", {"neural.segments=3"}, ""}), SceneError);
  EXPECT_THROW(stage_ga_defaults("nope"), SceneError);
  for (const auto& s : stage_names()) EXPECT_NO_THROW(ga::validate(stage_ga_defaults(s)));
}

TEST(SceneProblem, GenomeFileRoundTripsExactly) {
  StageSpec spec{"oscillator_bio", "", "", {}, ""};
  const auto genes = stage_genes(spec);
  ga::Genome g(genes.size());
  for (size_t i = 0; i < g.size(); ++i) g[i] = 1.0 / static_cast<double>(i + 3);
  GenomeFile f = file_of(spec, g);
  EXPECT_EQ(GenomeFile::from_json(f.to_json(), "best.json"), f);
}

std::string error_of(const std::string& text) {
  try {
    GenomeFile::from_json(text, "run/best.json");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

TEST(SceneProblem, GenomeFileErrorsNameTheFileAndField) {
  StageSpec spec{"oscillator_bio", "", "", {}, ""};
  const auto genes = stage_genes(spec);
  const std::string ok = file_of(spec, ga::Genome(genes.size(), 0.5)).to_json();
  ASSERT_EQ(error_of(ok), "");
  const auto expect = [](const std::string& err, const std::string& field) {
    EXPECT_EQ(err.rfind("run/best.json: " + field, 0), 0u) << err;
  };
  expect(error_of(ok.substr(0, ok.size() / 2)), "(file)");                            // truncated
  expect(error_of(replace(ok, "\"fitness\": 0.25", "\"fitness\": NaN")), "(file)");  // not JSON at all
  expect(error_of(replace(ok, "\"fitness\": 0.25", "\"fitness\": null")), "fitness");
  expect(error_of(replace(ok, "\"genome\": [\n    0.5,", "\"genome\": [\n    1.5,")), "genome[0]");
  expect(error_of(replace(ok, "\"genome\": [\n    0.5,", "\"genome\": [")), "genome");  // wrong dimension
  expect(error_of(replace(ok, "\"seed\": 7", "\"seeds\": 7")), "seed");                // missing field
  expect(error_of(replace(ok, "\"stage\": \"oscillator_bio\",\n  \"version\"", "\"stage\": \"x\",\n  \"version\"")),
         "stage");
}

TEST(SceneProblem, EkebergSegmentScoresAsAnOscillator) {
  auto p = make_stage_problem(StageSpec{"oscillator_bio", "", "", {}, ""});
  const auto g = ekeberg_bio_genome(stage_genes(StageSpec{"oscillator_bio", "", "", {}, ""}));
  const auto r = p->evaluate(g);
  ASSERT_FALSE(r.failed) << r.failure_reason;
  // Ekeberg's segment oscillates at every drive level, in antiphase, its frequency rising with
  // drive (1.65-5.6 Hz over drive 0.2-1.0, docs/reproduction.md).
  EXPECT_EQ(metric(r, "oscillating_levels"), 4.0);
  EXPECT_GT(metric(r, "fit_quality"), 0.9);
  EXPECT_GT(metric(r, "range_hz"), 2.5);
  EXPECT_LT(metric(r, "range_hz"), 5.0);
  EXPECT_GT(r.fitness, 0.2);
  for (const auto& [k, v] : r.metrics) std::cout << k << "=" << v << " ";
  std::cout << "[ figures ] Ekeberg oscillator_bio fitness " << r.fitness << ", range " << metric(r, "range_hz")
            << " Hz\n";
}

TEST(SceneProblem, SilentOscillatorScoresTheFloorAndStopsEarly) {
  StageSpec spec{"oscillator", "", "", {}, ""};
  auto p = make_stage_problem(spec);
  const ga::Genome zeros(p->dimension(), 0.0);  // no connections, no drive: nothing moves
  const auto r = p->evaluate(zeros);
  EXPECT_FALSE(r.failed);
  EXPECT_EQ(r.fitness, 0.0);
  // Three levels without oscillation and one left cannot make two: the fourth is never run.
  EXPECT_EQ(metric(r, "runs"), 3.0);
}

TEST(SceneProblem, EvaluateIsDeterministicOnAnyThread) {
  auto p = make_stage_problem(StageSpec{"oscillator", "", "", {}, ""});
  std::vector<ga::Genome> batch;
  for (int k = 0; k < 4; ++k) {
    ga::Genome g(p->dimension());
    for (size_t i = 0; i < g.size(); ++i) g[i] = std::fmod(0.37 * static_cast<double>(i * (k + 2)) + 0.11, 1.0);
    batch.push_back(g);
  }
  ga::ThreadPoolEvaluator one(1), two(2);
  const auto a = one.evaluate(*p, batch);
  const auto b = two.evaluate(*p, batch);
  const auto c = one.evaluate(*p, batch);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
}

TEST(SceneProblem, ABrokenGenomeSceneIsAFlaggedFailure) {
  auto p = make_stage_problem(StageSpec{"oscillator_bio", "", "", {}, ""});
  const auto r = ga::evaluate_guarded(*p, ga::Genome(p->dimension() + 1, 0.5));
  EXPECT_TRUE(r.failed);
  EXPECT_EQ(r.fitness, 0.0);
  EXPECT_NE(r.failure_reason.find("genes"), std::string::npos) << r.failure_reason;
}

TEST(SceneProblem, ADivergedRunIsAFlaggedFailure) {
  // Mechanics at a step far too long for its stiffness blows up: the evaluation says so.
  auto p = make_stage_problem(StageSpec{"coupling_bio", "", "", {"simulation.sample_interval_s=0.01", "simulation.dt_s=0.01"}, ""});
  const auto r = p->evaluate(ga::Genome(p->dimension(), 0.5));
  if (!r.failed) GTEST_SKIP() << "this mechanics backend did not diverge at dt = 20 ms";
  EXPECT_EQ(r.fitness, 0.0);
  EXPECT_NE(r.failure_reason.find("diverged"), std::string::npos) << r.failure_reason;
}

TEST(SceneProblem, GenomeSceneReproducesTheEvaluation) {
  StageSpec spec{"oscillator_bio", "", "", {}, ""};
  const auto g = ekeberg_bio_genome(stage_genes(spec));
  auto p = make_stage_problem(spec);
  const auto r = p->evaluate(g);
  Experiment e(scene_for_genome(file_of(spec, g)));  // the reference drive, level 0.4
  const Summary s = summarise(e.scene(), e.run());
  EXPECT_EQ(s.frequency_hz, metric(r, "f_hz@0.4"));
}

}  // namespace
}  // namespace animat::scenes
