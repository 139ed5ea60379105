// The stage problems (scenes/problem.hpp): gene mapping, StageSpec and best.json round trips and
// validation, the fitness of known controllers, early stops, failures, determinism.
#include <limits>
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "animat/ga/evaluator.hpp"
#include "animat/ga/random.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/fitness.hpp"
#include "animat/scenes/evolution_stage.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/summary.hpp"
#include "paths.hpp"

namespace animat::scenes {
namespace {

double metric(const ga::EvaluationResult& r, const std::string& name) {
  for (const auto& [k, v] : r.metrics)
    if (k == name) return v;
  ADD_FAILURE() << "no metric " << name;
  return std::nan("");
}

GenomeFile file_of(const StageSpec& spec, const ga::Genome& genome) {
  GenomeFile f;
  f.stage = spec.stage;
  f.spec = resolve_stage_spec(spec);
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
    const auto genes = stage_genes(stage_spec(stage));
    EXPECT_FALSE(genes.empty()) << stage;
    for (const auto& x : genes) EXPECT_LT(x.min, x.max) << stage << " " << x.name;
  }
  EXPECT_EQ(stage_genes(stage_spec("oscillator")).size(), 24u + 3u + 4u);
  EXPECT_EQ(stage_genes(stage_spec("oscillator_bio")).size(), 9u + 4u);
  EXPECT_EQ(stage_genes(stage_spec("coupling")).size(), 18u);
  EXPECT_EQ(stage_genes(stage_spec("coupling_bio")).size(), 6u);
  EXPECT_EQ(stage_genes(stage_spec("feedback")).size(), 8u);  // EC → 4 types × ipsi/contra
}

TEST(SceneProblem, BoundsGiveTheRangeEndsInTheScene) {
  StageSpec spec = stage_spec("oscillator_bio");
  const auto genes = stage_genes(spec);
  ga::Genome ones(genes.size(), 1.0), zeros(genes.size(), 0.0);
  Scene hi = scene_for_genome(file_of(spec, ones));
  Scene lo = scene_for_genome(file_of(spec, zeros));
  for (const auto& c : hi.cpg.connections) EXPECT_EQ(std::abs(c.weight), genes[0].max);
  for (const auto& c : lo.cpg.connections) EXPECT_EQ(c.weight, 0.0);
  EXPECT_EQ(hi.cpg.drive_weight[0], genes[9].max);
  EXPECT_EQ(lo.cpg.drive_weight[0], 0.0);
  StageSpec cs = stage_spec("coupling");
  const auto cg = stage_genes(cs);
  Scene far = scene_for_genome(file_of(cs, ga::Genome(cg.size(), 1.0)));
  for (const auto& c : far.cpg.connections) EXPECT_EQ(c.caudal_extent, 10);
}

TEST(SceneProblem, StageSpecRoundTripsExactly) {
  StageSpec s{.stage = "coupling",
              .scene_toml = "a = 1\n[x]\n\n",
              .scene_name = "odd:name\n",
              .scene_file = "lamprey_swim.toml",
              .overrides = {"drive.global=0.5", "", "x:y\nz"},
              .from_genome_json = "{\"j\": 1}",
              .backend = engine::Backend::Reference,
              .levels = {0.1, 1.0 / 3.0, 0.7},
              .ranges = {std::nextafter(5.0, 6.0), 0.1 + 0.2},
              .fitness = {0.05, 1e-300, 0.3, 0.4},
              .stage_settings = {{"flow_factor", 0.1 + 0.2}, {"x y", -1e-300}}};
  EXPECT_EQ(StageSpec::from_bytes(s.to_bytes()), s);
  s.backend.reset();
  EXPECT_EQ(StageSpec::from_bytes(s.to_bytes()), s);
  // The spec of a problem is self-contained: the stage's scene text is in it, its bases merged.
  const StageSpec resolved = resolve_stage_spec(stage_spec("coupling"));
  EXPECT_EQ(resolved.scene_file, "lamprey_swim.toml");
  EXPECT_EQ(resolved.scene_toml.find("base"), std::string::npos);
  EXPECT_EQ(resolved.backend, engine::Backend::Ode);
  EXPECT_EQ(StageSpec::from_bytes(resolved.to_bytes()), resolved);
  EXPECT_EQ(resolve_stage_spec(resolved), resolved);
  StageSpec empty;
  EXPECT_EQ(StageSpec::from_bytes(empty.to_bytes()), empty);
  const std::string bytes = s.to_bytes();
  EXPECT_THROW(StageSpec::from_bytes(bytes.substr(0, bytes.size() - 3)), SceneError);
  EXPECT_THROW(StageSpec::from_bytes("nonsense"), SceneError);
}

TEST(SceneProblem, AResolvedSpecHoldsEveryStageSetting) {
  for (const auto& stage : stage_names()) {
    const StageSpec r = resolve_stage_spec(stage_spec(stage));
    const auto settings = stage_settings(stage);
    EXPECT_EQ(r.stage_settings.size(), settings.size()) << stage;
    for (const auto& x : settings) {
      EXPECT_EQ(stage_setting(r, x.name), x.default_value) << stage << " " << x.name;
      EXPECT_LE(x.min, x.default_value) << x.name;
      EXPECT_GE(x.max, x.default_value) << x.name;
    }
  }
  // One given keeps its value, the rest get the defaults; the spec reads back with them.
  StageSpec spec = stage_spec("oscillator");
  spec.stage_settings["interneuron_type_factor"] = 0.7;
  const StageSpec r = resolve_stage_spec(spec);
  EXPECT_EQ(stage_setting(r, "interneuron_type_factor"), 0.7);
  EXPECT_EQ(stage_setting(r, "range_full_hz"), fitness::kFullRangeHz);
  EXPECT_EQ(StageSpec::from_bytes(r.to_bytes()), r);
  EXPECT_THROW(stage_setting(r, "flow_factor"), SceneError);
  // A spec written without settings (before the stages had any) reads as the defaults.
  std::string bytes = resolve_stage_spec(stage_spec("oscillator")).to_bytes();
  const auto at = bytes.find(",\"stage\":{");
  ASSERT_NE(at, std::string::npos);
  bytes.erase(at, bytes.find('}', at) + 1 - at);
  EXPECT_TRUE(StageSpec::from_bytes(bytes).stage_settings.empty());
  EXPECT_EQ(resolve_stage_spec(StageSpec::from_bytes(bytes)), resolve_stage_spec(stage_spec("oscillator")));
}

TEST(SceneProblem, OscillatorSettingsChangeTheScore) {
  // Ekeberg's segment (9 connections, all three types, 1.65-5.46 Hz): each setting moves the
  // factor it names and nothing else.
  const auto g = ekeberg_genome(stage_spec("oscillator"));
  const auto with = [&](const std::string& name, double v) {
    StageSpec spec = stage_spec("oscillator");
    spec.stage_settings[name] = v;
    return make_stage_problem(spec)->evaluate(g);
  };
  const auto base = make_stage_problem(stage_spec("oscillator"))->evaluate(g);
  const double few = 1.0 - 9.0 / 48.0;
  EXPECT_DOUBLE_EQ(metric(base, "fit_few"), few);
  EXPECT_DOUBLE_EQ(metric(with("interneuron_type_factor", 0.5), "fit_few"), few * 0.125);  // 3 types
  EXPECT_DOUBLE_EQ(metric(with("few_at_all", 0.1), "fit_few"), 1.0 - 0.9 * 9.0 / 24.0);
  EXPECT_EQ(metric(with("range_full_hz", 1.0), "fit_range"), 1.0);  // 3.81 Hz > 1 Hz
  // Bounded at 5 Hz, the level at 1.0 (5.46 Hz) no longer counts: the range is 1.65-4.31 Hz.
  const auto bounded = with("max_frequency_hz", 5.0);
  EXPECT_EQ(metric(bounded, "oscillating_levels"), 3.0);
  EXPECT_NEAR(metric(bounded, "range_hz"), metric(base, "f_hz@0.7") - metric(base, "f_hz@0.2"), 1e-12);
}

TEST(SceneProblem, AWiredInterneuronThatNeverFiresIsNotActive) {
  // The winner of `animat evolve --stage oscillator --seed 105 --population 100 --children 100
  // --generations 30` (docs/reproduction.md §10.1): its LINs are wired in (driven by the EINs,
  // projecting to the CINs) but never fire, so four interneurons of six are active.
  const ga::Genome g{0.1041477095141459,
                     0.7239593924225836,
                     0.8011584971610765,
                     0.09661748775472408,
                     0.40345980961957173,
                     0.241937978731666,
                     0.22527267118429775,
                     0.969621550015221,
                     0.3622314602456251,
                     0.9647517233521894,
                     0.7863791912605115,
                     0.6221531201746636,
                     0.5856113750981538,
                     0.59223382526382,
                     0.22854344723472714,
                     0.0,
                     0.16815959322892748,
                     0.1567565323189535,
                     1.0,
                     0.593976326938507,
                     0.21092279034213857,
                     0.6263476086913291,
                     0.13087829625365138,
                     0.6206263336307969,
                     0.24923246872626043,
                     0.20757537954176525,
                     0.5597526431199306,
                     0.58400161479752,
                     0.8617027190884619,
                     0.03218154346150001,
                     0.7777089680230029};
  const auto r = make_stage_problem(stage_spec("oscillator"))->evaluate(g);
  ASSERT_FALSE(r.failed) << r.failure_reason;
  EXPECT_EQ(metric(r, "oscillating_levels"), 4.0);
  EXPECT_EQ(metric(r, "interneurons"), 6.0);
  EXPECT_EQ(metric(r, "active_interneurons"), 4.0);
  // The economy factor counts the two active types: 0.8² against Ekeberg's 0.8³.
  StageSpec spec = stage_spec("oscillator");
  spec.stage_settings["interneuron_type_factor"] = 0.8;
  EXPECT_DOUBLE_EQ(metric(make_stage_problem(spec)->evaluate(g), "fit_few"), metric(r, "fit_few") * 0.64);
}

TEST(SceneProblem, DescribeAndFactoryRebuildTheSameProblem) {
  auto p = make_stage_problem(stage_spec("oscillator_bio"));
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
    make_stage_problem(stage_spec("running"));
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("running"), std::string::npos);
  }
  EXPECT_THROW(make_stage_problem(stage_spec("oscillator", {"neural.segments=3"})), SceneError);
  EXPECT_THROW(stage_ga_defaults("nope"), SceneError);
  // A setting the stage lacks, or one outside its range, is named with what is allowed.
  const auto refused = [](const std::string& stage, const std::string& name, double v) {
    StageSpec spec = stage_spec(stage);
    spec.stage_settings[name] = v;
    try {
      resolve_stage_spec(spec);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refused("oscillator_bio", "few_at_all", 0.5).find("setting few_at_all: unknown; allowed: range_full_hz"),
            std::string::npos);
  EXPECT_NE(refused("coupling", "flow_factor", 1.0).find("the stage has none"), std::string::npos);
  EXPECT_NE(refused("oscillator", "range_full_hz", 0.0).find("range_full_hz = 0: allowed 1 to 100 Hz"),
            std::string::npos);
  EXPECT_NE(refused("feedback", "flow_feedback_share", 1.5).find("flow_feedback_share"), std::string::npos);
  EXPECT_EQ(refused("oscillator", "interneuron_type_factor", 0.5), "");
  for (const auto& s : stage_names()) EXPECT_NO_THROW(ga::validate(stage_ga_defaults(s)));
}

// A spec beyond kMaxStageSpecBytes is refused where it is made and where it is read, naming the
// bound, so every spec a job writes reads back.
TEST(SceneProblem, ASpecBeyondItsBoundIsRefused) {
  const std::vector<std::string> overrides(45, "neural.segments=" + std::string(1u << 20, '1'));
  try {
    resolve_stage_spec(stage_spec("oscillator", overrides));
    ADD_FAILURE() << "a 45 MiB spec is refused";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("bytes; at most 46137344 bytes (44 MiB)"), std::string::npos) << e.what();
  }
  try {
    StageSpec::from_bytes(std::string(kMaxStageSpecBytes + 1, ' '));
    ADD_FAILURE() << "a 44 MiB + 1 spec is refused";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), "stage spec: 46137345 bytes; at most 46137344 bytes (44 MiB)");
  }
}

TEST(SceneProblem, GenomeFileRoundTripsExactly) {
  StageSpec spec = stage_spec("oscillator_bio");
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

// A coupling run whose segment does not oscillate has no lag: that metric is NaN, written as
// "nan" (infinities as "inf", "-inf"), and the file must still read back (simulate --genome,
// evolve --from, --resume take it).
TEST(SceneProblem, AnUnmeasuredMetricRoundTripsExactly) {
  StageSpec spec = stage_spec("oscillator_bio");
  GenomeFile f = file_of(spec, ga::Genome(stage_genes(spec).size(), 0.5));
  const double inf = std::numeric_limits<double>::infinity();
  f.metrics = {{"g0.lag", std::numeric_limits<double>::quiet_NaN()}, {"g0.frequency_hz", 3.5}, {"a", inf}, {"b", -inf}};
  const std::string text = f.to_json();
  EXPECT_NE(text.find("\"value\": \"nan\""), std::string::npos) << text;
  const GenomeFile back = GenomeFile::from_json(text, "best.json");
  ASSERT_EQ(back.metrics.size(), 4u);
  EXPECT_EQ(back.metrics[0].first, "g0.lag");
  EXPECT_TRUE(std::isnan(back.metrics[0].second));
  EXPECT_EQ(back.metrics[1].second, 3.5);
  EXPECT_EQ(back.metrics[2].second, inf);
  EXPECT_EQ(back.metrics[3].second, -inf);
  EXPECT_EQ(back.to_json(), text);
  EXPECT_NE(error_of(replace(text, "\"value\": \"nan\"", "\"value\": \"nonsense\"")).find("metrics[0].value"),
            std::string::npos);
}

TEST(SceneProblem, GenomeFileErrorsNameTheFileAndField) {
  StageSpec spec = stage_spec("oscillator_bio");
  const auto genes = stage_genes(spec);
  const std::string ok = file_of(spec, ga::Genome(genes.size(), 0.5)).to_json();
  ASSERT_EQ(error_of(ok), "");
  const auto expect = [](const std::string& err, const std::string& field) {
    EXPECT_EQ(err.rfind("run/best.json: " + field, 0), 0u) << err;
  };
  expect(error_of(ok.substr(0, ok.size() / 2)), "(file)");                           // truncated
  expect(error_of(replace(ok, "\"fitness\": 0.25", "\"fitness\": NaN")), "(file)");  // not JSON at all
  expect(error_of(replace(ok, "\"fitness\": 0.25", "\"fitness\": null")), "fitness");
  expect(error_of(replace(ok, "\"genome\": [\n    0.5,", "\"genome\": [\n    1.5,")), "genome[0]");
  expect(error_of(replace(ok, "\"genome\": [\n    0.5,", "\"genome\": [")), "genome");  // wrong dimension
  expect(error_of(replace(ok, "\"seed\": 7", "\"seeds\": 7")), "seed");                 // missing field
  expect(
      error_of(replace(ok, "\"version\": 2,\n  \"stage\": \"oscillator_bio\"", "\"version\": 2,\n  \"stage\": \"x\"")),
      "stage");
  expect(error_of(replace(ok, "\"version\": 2,", "\"version\": 1,")), "version");
  expect(error_of(replace(ok, "\"backend\": \"ode\"", "\"backend\": \"odd\"")), "spec.backend");
}

TEST(SceneProblem, EkebergSegmentScoresAsAnOscillator) {
  auto p = make_stage_problem(stage_spec("oscillator_bio"));
  const auto g = ekeberg_genome(stage_spec("oscillator_bio"));
  const auto r = p->evaluate(g);
  ASSERT_FALSE(r.failed) << r.failure_reason;
  // Ekeberg's segment oscillates at every drive level, in antiphase, its frequency rising with
  // drive (1.65-5.6 Hz over drive 0.2-1.0, docs/reproduction.md).
  EXPECT_EQ(metric(r, "oscillating_levels"), 4.0);
  EXPECT_GT(metric(r, "fit_antiphase"), 0.9);
  EXPECT_EQ(metric(r, "interneurons"), 6.0);         // EIN, CIN and LIN on both sides, wired in
  EXPECT_EQ(metric(r, "active_interneurons"), 6.0);  // ... and every one of them fires
  EXPECT_GT(metric(r, "range_hz"), 2.5);
  EXPECT_LT(metric(r, "range_hz"), 5.0);
  EXPECT_GT(r.fitness, 0.2);
  for (const auto& [k, v] : r.metrics) std::cout << k << "=" << v << " ";
  std::cout << "[ figures ] Ekeberg oscillator_bio fitness " << r.fitness << ", range " << metric(r, "range_hz")
            << " Hz\n";
}

TEST(SceneProblem, SilentOscillatorScoresTheFloorAndStopsEarly) {
  StageSpec spec = stage_spec("oscillator");
  auto p = make_stage_problem(spec);
  const ga::Genome zeros(p->dimension(), 0.0);  // no connections, no drive: nothing moves
  const auto r = p->evaluate(zeros);
  EXPECT_FALSE(r.failed);
  EXPECT_EQ(r.fitness, 0.0);
  // Three levels without oscillation and one left cannot make two: the fourth is never run, and
  // each of the three stops at the check time, before the end of its run.
  EXPECT_EQ(metric(r, "runs"), 3.0);
  EXPECT_EQ(metric(r, "stopped_early"), 3.0);
}

TEST(SceneProblem, EvaluateIsDeterministicOnAnyThread) {
  auto p = make_stage_problem(stage_spec("oscillator"));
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
  auto p = make_stage_problem(stage_spec("oscillator_bio"));
  const auto r = ga::evaluate_guarded(*p, ga::Genome(p->dimension() + 1, 0.5));
  EXPECT_TRUE(r.failed);
  EXPECT_EQ(r.fitness, 0.0);
  EXPECT_NE(r.failure_reason.find("genes"), std::string::npos) << r.failure_reason;
}

TEST(SceneProblem, ADivergedRunIsAFlaggedFailure) {
  // The mechanics call a run diverged when a link moves faster than mechanics.max_speed_m_s: at
  // 1 µm/s the swimming body's first strokes cross it, on either backend, every time.
  for (const auto backend : {engine::Backend::Ode, engine::Backend::Reference}) {
    StageSpec spec = stage_spec("coupling_bio", {"mechanics.max_speed_m_s=1e-6"});
    spec.backend = backend;
    auto p = make_stage_problem(spec);
    const auto r = p->evaluate(ga::Genome(p->dimension(), 0.5));
    EXPECT_TRUE(r.failed) << engine::to_string(backend);
    EXPECT_EQ(r.fitness, 0.0);
    EXPECT_NE(r.failure_reason.find("diverged"), std::string::npos) << r.failure_reason;
  }
}

TEST(SceneProblem, GenomeSceneReproducesTheEvaluation) {
  StageSpec spec = stage_spec("oscillator_bio");
  const auto g = ekeberg_genome(spec);
  auto p = make_stage_problem(spec);
  const auto r = p->evaluate(g);
  Experiment e(scene_for_genome(file_of(spec, g)));  // the reference drive, level 0.4
  const Summary s = summarise(e.scene(), e.run());
  EXPECT_EQ(s.frequency_hz, metric(r, "f_hz@0.4"));
}

}  // namespace
}  // namespace animat::scenes

namespace animat::scenes {
namespace {

TEST(SceneProblem, EkebergChainSwimsAtEveryCouplingGridPoint) {
  auto p = make_stage_problem(stage_spec("coupling_bio"));
  const auto r = p->evaluate(ekeberg_genome(stage_spec("coupling_bio")));
  ASSERT_FALSE(r.failed) << r.failure_reason;
  for (const auto& [k, v] : r.metrics) std::cout << k << "=" << v << " ";
  std::cout << "\n";
  // Three runs, none stopped: a head-to-tail wave over the analysed segments at every point
  // (docs/reproduction.md §2-4: lag 0.59-1.24 %/segment, 0.07-0.19 m/s head first).
  EXPECT_EQ(metric(r, "runs"), 3.0);
  EXPECT_EQ(metric(r, "stopped_early"), 0.0);
  for (const char* k : {"g0.wave", "g1.wave", "g2.wave"}) EXPECT_GT(metric(r, k), 0.9) << k;
  for (const char* k : {"g0.speed_m_s", "g1.speed_m_s", "g2.speed_m_s"}) EXPECT_GT(metric(r, k), 0.03) << k;
  EXPECT_GT(r.fitness, 0.0);
  EXPECT_LT(metric(r, "v_max_m_s"), 0.3);  // far below the paper's evolved 0.6X m/s
}

}  // namespace
}  // namespace animat::scenes

namespace animat::scenes {
namespace {

TEST(SceneProblem, FeedbackStageRunsTheBarrierAtItsOwnSpeed) {
  auto p = make_stage_problem(stage_spec("feedback"));
  ASSERT_EQ(p->dimension(), 8u);
  // Gene 0.5 is weight 0: the controller without feedback, the same as the one whose open-water
  // speed sets the flow.
  const auto none = p->evaluate(ga::Genome(8, 0.5));
  ASSERT_FALSE(none.failed) << none.failure_reason;
  for (const auto& [k, v] : none.metrics) std::cout << k << "=" << v << " ";
  std::cout << "\n";
  EXPECT_EQ(metric(none, "v_open_feedback_m_s"), metric(none, "v_open_no_feedback_m_s"));
  EXPECT_EQ(metric(none, "fit_speed"), 1.0);
  EXPECT_NEAR(metric(none, "flow_m_s"), fitness::kFlowFactor * metric(none, "v_open_no_feedback_m_s"), 1e-12);
  // Flowing 20 % faster than it swims, the controller without feedback does not get through.
  EXPECT_EQ(metric(none, "crossed"), 0.0);
  EXPECT_LT(metric(none, "progress"), 1.0);
  // ... it turns away (paper section 3.3: until it swims perpendicular to its first heading).
  EXPECT_GT(std::abs(metric(none, "heading_change_rad")), 1.0);
  // The scene's hand-picked weights (SR-E → EIN, MN +1; SR-I → contralateral CIN −1).
  // Genes in the order EIN, CIN, LIN, MN × ipsi, contra; 0.5 is weight 0.
  ga::Genome w(8, 0.5);
  w[0] = w[6] = 4.0 / 6.0;                               // EIN ipsi, MN ipsi: +1
  w[3] = 2.0 / 6.0;                                      // CIN contra: −1
  EXPECT_EQ(ekeberg_genome(stage_spec("feedback")), w);  // the stage's encode of its own scene
  const auto shipped = p->evaluate(w);
  ASSERT_FALSE(shipped.failed) << shipped.failure_reason;
  for (const auto& [k, v] : shipped.metrics) std::cout << k << "=" << v << " ";
  std::cout << "\n";
  // They cross, straight on, but by swimming more than twice as fast in open water: the speed
  // factor is at its floor (docs/evolution.md section 2.3).
  EXPECT_EQ(metric(shipped, "crossed"), 1.0);
  EXPECT_LT(std::abs(metric(shipped, "heading_change_rad")), 0.3);
  EXPECT_GT(metric(shipped, "v_open_feedback_m_s"), 2.0 * metric(shipped, "v_open_no_feedback_m_s"));
  EXPECT_EQ(metric(shipped, "fit_speed"), fitness::kFitnessFloor);
  // Set from the genome's own speed with feedback, the flow is 1.2 times that.
  StageSpec own = stage_spec("feedback");
  own.stage_settings["flow_feedback_share"] = 1.0;
  const auto at_own = make_stage_problem(own)->evaluate(w);
  ASSERT_FALSE(at_own.failed) << at_own.failure_reason;
  EXPECT_EQ(metric(at_own, "v_open_feedback_m_s"), metric(shipped, "v_open_feedback_m_s"));
  EXPECT_NEAR(metric(at_own, "flow_m_s"), fitness::kFlowFactor * metric(at_own, "v_open_feedback_m_s"), 1e-12);
}

}  // namespace
}  // namespace animat::scenes

namespace animat::scenes {
namespace {

TEST(SceneProblem, EkebergSegmentAsAnOscillatorGenomeFeedsTheCouplingStage) {
  const StageSpec osc = stage_spec("oscillator");
  const ga::Genome g = ekeberg_genome(osc);
  const GenomeFile file = file_of(osc, g);
  const Scene seg = scene_for_genome(file);
  EXPECT_EQ(seg.cpg.connections.size(), neural::CpgParams::ekeberg_connections().size());
  const auto r = make_stage_problem(osc)->evaluate(g);
  const auto bio =
      make_stage_problem(stage_spec("oscillator_bio"))->evaluate(ekeberg_genome(stage_spec("oscillator_bio")));
  // The same network, so the same frequencies (the weights pass through different gene maps, so
  // equal to round-off, not bit for bit).
  EXPECT_NEAR(metric(r, "f_hz@0.4"), metric(bio, "f_hz@0.4"), 1e-6);
  EXPECT_NEAR(metric(r, "range_hz"), metric(bio, "range_hz"), 1e-6);
  EXPECT_EQ(metric(r, "connections"), 9.0);
  // The oscillator stage charges for connections; the bio stage does not.
  EXPECT_LT(metric(r, "fit_few"), 1.0);
  // Its best.json as the coupling stage's input: 9 connections × (rostral, caudal) extents, on
  // the 100-segment swimming chain.
  const StageSpec cpl = stage_spec("coupling", {}, file.to_json());
  EXPECT_EQ(stage_genes(cpl).size(), 18u);
  const auto p = make_stage_problem(cpl);
  EXPECT_EQ(p->dimension(), 18u);
  // An input that is not a best.json is refused.
  EXPECT_THROW(make_stage_problem(stage_spec("coupling", {}, "{not json")), SceneError);
}

}  // namespace
}  // namespace animat::scenes

namespace animat::scenes {
namespace {

TEST(SceneProblem, ApplyGenomeReplacesTheNetworkAndKeepsTheRest) {
  const StageSpec spec = stage_spec("coupling_bio");
  ga::Genome g(stage_genes(spec).size(), 0.3);  // every extent 3 segments
  const GenomeFile f = file_of(spec, g);
  Scene user = load_scene((test::source_dir() / "scenes") / "lamprey_swim.toml",
                          {"simulation.duration_s=3", "drive.global=0.6"});
  apply_genome(user, f);
  for (const auto& c : user.cpg.connections) {
    EXPECT_EQ(c.rostral_extent, 3);
    EXPECT_EQ(c.caudal_extent, 3);
  }
  EXPECT_EQ(user.simulation.duration_s, 3.0);  // the user's run, not the stage's
  EXPECT_EQ(user.drive.global, 0.6);
  EXPECT_EQ(user.backend, engine::Backend::Ode);  // the scene's backend stays
  // A one-segment scene cannot hold a chain's extents; a scene without edge cells cannot hold
  // a feedback genome.
  Scene segment = load_scene((test::source_dir() / "scenes") / "ekeberg_segment.toml", {});
  EXPECT_THROW(apply_genome(segment, f), SceneError);
  const StageSpec fb = stage_spec("feedback");
  Scene swim = load_scene((test::source_dir() / "scenes") / "lamprey_swim.toml", {});
  EXPECT_THROW(apply_genome(swim, file_of(fb, ga::Genome(stage_genes(fb).size(), 0.7))), SceneError);
}

}  // namespace
}  // namespace animat::scenes

namespace animat::scenes {
namespace {

// A genome written as a scene file (`animat simulate --genome --save-scene`) reads back as the
// genome's own network: connections with their extents, drive weights, edge cells.
TEST(SceneProblem, GenomeSceneFileReadsBackAsTheGenomesNetwork) {
  auto check = [](const StageSpec& spec, double gene) {
    const GenomeFile f = file_of(spec, ga::Genome(stage_genes(spec).size(), gene));
    const Scene evolved = scene_for_genome(f);
    const std::string text = genome_scene_toml(f, "best.json");
    const Scene back = parse_scene(text, (test::source_dir() / "scenes" / "genomes" / "x.toml").string());
    ASSERT_EQ(back.cpg.connections.size(), evolved.cpg.connections.size()) << spec.stage;
    for (std::size_t i = 0; i < back.cpg.connections.size(); ++i) {
      const auto &a = back.cpg.connections[i], &b = evolved.cpg.connections[i];
      EXPECT_EQ(a.from, b.from);
      EXPECT_EQ(a.to, b.to);
      EXPECT_EQ(a.contralateral, b.contralateral);
      EXPECT_EQ(a.weight, b.weight) << spec.stage << " connection " << i;  // exact: %.17g
      EXPECT_EQ(a.rostral_extent, b.rostral_extent);
      EXPECT_EQ(a.caudal_extent, b.caudal_extent);
    }
    EXPECT_EQ(back.cpg.drive_weight, evolved.cpg.drive_weight) << spec.stage;
    ASSERT_EQ(back.cpg.edge_cell_connections.size(), evolved.cpg.edge_cell_connections.size());
    for (std::size_t i = 0; i < back.cpg.edge_cell_connections.size(); ++i)
      EXPECT_EQ(back.cpg.edge_cell_connections[i].weight, evolved.cpg.edge_cell_connections[i].weight);
    EXPECT_EQ(back.cpg.segments, evolved.cpg.segments) << "the stage's own scene is the base";
  };
  check(stage_spec("oscillator_bio"), 0.37);
  check(stage_spec("coupling_bio"), 0.3);
  check(stage_spec("feedback"), 0.7);
  // Evolved with --set overrides: they are keys of the scene, read back with their values and types.
  const StageSpec stiff = stage_spec("coupling_bio", {"muscle.trunk.alpha=0.0099", "muscle.trunk.gamma=50",
                                                      "mechanics.backend=reference", "drive.extra=.25"});
  check(stiff, 0.3);
  const GenomeFile f = file_of(stiff, ga::Genome(stage_genes(stiff).size(), 0.3));
  const Scene back =
      parse_scene(genome_scene_toml(f, "best.json"), (test::source_dir() / "scenes" / "genomes" / "x.toml").string());
  EXPECT_EQ(back.body.trunk_muscle.alpha_nm, 0.0099);
  EXPECT_EQ(back.body.trunk_muscle.gamma, 50.0);
  EXPECT_EQ(back.backend, engine::Backend::Reference);
  EXPECT_EQ(back.drive.extra, 0.25);
  // Overrides of the network itself, or of a table entry, cannot sit beside the evolved network.
  for (const char* o : {"neural.segments=1", "neural.connections[0].weight=0.5"})
    EXPECT_THROW(genome_scene_toml(file_of(stage_spec("oscillator_bio", {o}), ga::Genome(13, 0.5)), "best.json"),
                 SceneError)
        << o;
}

}  // namespace
}  // namespace animat::scenes

namespace animat::scenes {
namespace {

// The GA's default mechanics (ODE) and the reference mechanics score a batch of genomes alike:
// every fitness and metric within 1e-9 relative (measured: 6e-15 for the swimming stages, 1.3e-10
// for a walking speed), on short runs of each stage with a body.
TEST(SceneProblem, OdeAndReferenceMechanicsScoreABatchAlike) {
  const std::string swimmer =
      test::read_file(test::source_dir() / "scenes" / "genomes" / "swimming_coupling.best.json");
  const std::vector<std::string> shorter{"simulation.duration_s=5", "analysis.settle_s=1.5"};
  const std::vector<StageSpec> specs{stage_spec("coupling", shorter), stage_spec("coupling_bio", shorter),
                                     stage_spec("feedback", {"simulation.duration_s=8"}, swimmer),
                                     stage_spec("walking", {"simulation.duration_s=2.5", "analysis.settle_s=0.5"})};
  const auto rel = [](double a, double b) {
    return a == b ? 0.0 : std::abs(a - b) / std::max(std::abs(a), std::abs(b));
  };
  for (StageSpec spec : specs) {
    spec.backend = engine::Backend::Ode;
    const auto ode = make_stage_problem(spec);
    spec.backend = engine::Backend::Reference;
    const auto ref = make_stage_problem(spec);
    ga::Random rng(99);
    for (int k = 0; k < 3; ++k) {
      ga::Genome g(ode->dimension());
      for (double& x : g) x = rng.uniform();
      const auto a = ode->evaluate(g), b = ref->evaluate(g);
      ASSERT_EQ(a.failed, b.failed) << spec.stage;
      EXPECT_LE(rel(a.fitness, b.fitness), 1e-9) << spec.stage << " " << a.fitness << " " << b.fitness;
      ASSERT_EQ(a.metrics.size(), b.metrics.size()) << spec.stage;
      for (std::size_t i = 0; i < a.metrics.size(); ++i)
        if (std::isfinite(a.metrics[i].second) || std::isfinite(b.metrics[i].second)) {
          EXPECT_LE(rel(a.metrics[i].second, b.metrics[i].second), 1e-9) << spec.stage << " " << a.metrics[i].first;
        }
    }
  }
}

}  // namespace
}  // namespace animat::scenes
