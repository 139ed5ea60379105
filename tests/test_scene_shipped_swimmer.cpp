// The shipped evolved swimmers (scenes/genomes/swimmer.*, swimmer_feedback.*; docs/reproduction.md,
// "The stiff trunk muscles at the paper's scale"): each scene file is its best.json's controller,
// the swimmer speeds up with the global drive at the extra drive it was evolved at, between the
// levels it was evolved on, and passes the paper's 0.6 m/s; its feedback controller crosses the
// stage's barrier, which the same controller without feedback does not.
#include <gtest/gtest.h>

#include <vector>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/report.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/summary.hpp"
#include "paths.hpp"

namespace animat::scenes {
namespace {

using report::metric;  // best.json's metric by name

std::filesystem::path genomes() { return test::source_dir() / "scenes" / "genomes"; }

// The text after the first comment lines: the comment names the file it was written from.
std::string body(const std::string& t) { return t.substr(t.find("\nbase = ")); }

TEST(ShippedSwimmer, EachSceneFileIsItsBestJsonsController) {
  for (const char* name : {"swimmer", "swimmer_feedback"}) {
    const GenomeFile g = GenomeFile::read(genomes() / (std::string(name) + ".best.json"));
    const std::string shipped = test::read_file(genomes() / (std::string(name) + ".toml"));
    EXPECT_EQ(body(genome_scene_toml(g, std::string(name) + ".best.json")), body(shipped)) << name;
    EXPECT_NE(shipped.find("muscle.trunk.gamma = 50"), std::string::npos) << "the stiff trunk muscles";
  }
  const GenomeFile feedback = GenomeFile::read(genomes() / "swimmer_feedback.best.json");
  EXPECT_EQ(feedback.spec.from_genome_json, test::read_file(genomes() / "swimmer.best.json"))
      << "the feedback was evolved on the shipped swimmer";
}

TEST(ShippedSwimmer, SpeedRisesWithTheGlobalDriveAndPassesThePapersTopSpeed) {
  const Scene base = load_scene(genomes() / "swimmer.toml");
  std::vector<double> speeds;
  for (const double global : {0.4, 0.5, 0.6, 0.7, 0.8}) {  // evolved at 0.4 and 0.8, extra 0.3
    Scene s = base;
    apply_overrides(s, {"drive.global=" + std::to_string(global), "drive.extra=0.3"});
    Experiment e(s);
    const Summary m = summarise(e.scene(), e.run());
    ASSERT_TRUE(m.speed_m_s.has_value()) << global;
    speeds.push_back(*m.speed_m_s);
  }
  for (std::size_t i = 1; i < speeds.size(); ++i) EXPECT_GT(speeds[i], speeds[i - 1]) << "global level " << i;
  EXPECT_GE(speeds.back(), 0.6) << "the paper's fastest evolved swimmer: 0.6# m/s";
}

TEST(ShippedSwimmer, ItsFeedbackCrossesTheBarrierThatItDoesNotCrossWithout) {
  const GenomeFile g = GenomeFile::read(genomes() / "swimmer_feedback.best.json");
  const auto problem = make_stage_problem(g.spec);
  const ga::EvaluationResult with = problem->evaluate(g.genome);
  EXPECT_EQ(with.fitness, g.fitness) << "the evaluation that made the run";
  EXPECT_EQ(metric(with.metrics, "crossed"), 1.0);
  // Every edge-cell weight 0 (the gene at the middle of [-3, 3]): the same flow, no crossing.
  const ga::EvaluationResult without = problem->evaluate(ga::Genome(g.genome.size(), 0.5));
  EXPECT_EQ(metric(without.metrics, "crossed"), 0.0);
  EXPECT_EQ(metric(without.metrics, "flow_m_s"), metric(with.metrics, "flow_m_s"));
}

}  // namespace
}  // namespace animat::scenes
