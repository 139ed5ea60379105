// Genomes evaluated together in lanes (ga::Problem::evaluate_lanes; the oscillator stages step
// their one-segment networks side by side): every result bit for bit the one the genome gets
// alone, for genomes that stop early and genomes that run every level, every lane width and
// every update kernel the CPU has.
#include <gtest/gtest.h>

#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "animat/ga/evaluator.hpp"
#include "animat/ga/random.hpp"
#include "animat/neural/network.hpp"
#include "animat/scenes/evolution_stage.hpp"
#include "animat/scenes/problem.hpp"

using namespace animat;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Everything of the result, the doubles bit for bit.
::testing::AssertionResult same_result(const ga::EvaluationResult& a, const ga::EvaluationResult& b) {
  if (!same_bits(a.fitness, b.fitness) || a.failed != b.failed || a.failure_reason != b.failure_reason ||
      a.metrics.size() != b.metrics.size())
    return ::testing::AssertionFailure() << "fitness " << a.fitness << " vs " << b.fitness << ", failed " << a.failed
                                         << " vs " << b.failed;
  for (std::size_t m = 0; m < a.metrics.size(); ++m)
    if (a.metrics[m].first != b.metrics[m].first || !same_bits(a.metrics[m].second, b.metrics[m].second))
      return ::testing::AssertionFailure()
             << "metric " << a.metrics[m].first << ": " << a.metrics[m].second << " vs " << b.metrics[m].second;
  return ::testing::AssertionSuccess();
}

// The genomes of a batch in order, every result kept; a genome taken twice or a result for one not
// taken fails the test.
class TestQueue final : public ga::LaneQueue {
 public:
  explicit TestQueue(std::size_t n) : results(n), put_count(n, 0) {}
  std::optional<std::size_t> next() override {
    if (next_ == results.size()) return std::nullopt;
    return next_++;
  }
  void put(std::size_t i, ga::EvaluationResult r) override {
    EXPECT_LT(i, next_) << "a result for a genome not taken";
    ++put_count.at(i);
    results.at(i) = std::move(r);
  }
  std::vector<ga::EvaluationResult> results;
  std::vector<int> put_count;

 private:
  std::size_t next_ = 0;
};

// Every genome of the batch through evaluate_lanes directly, not through evaluate_guarded: a lanes
// path that threw would otherwise be replaced by the one-at-a-time path unnoticed.
std::vector<ga::EvaluationResult> in_lanes(const ga::Problem& p, const std::vector<ga::Genome>& genomes,
                                           std::size_t lanes) {
  TestQueue q(genomes.size());
  p.evaluate_lanes(genomes, lanes, q);
  for (std::size_t i = 0; i < genomes.size(); ++i) EXPECT_EQ(q.put_count[i], 1) << "genome " << i;
  return q.results;
}

double metric(const ga::EvaluationResult& r, const std::string& name) {
  for (const auto& [n, v] : r.metrics)
    if (n == name) return v;
  return -1.0;
}

// The stage's problem on shorter runs (3 s; the check time, 2.53 s, still before the end) and
// 17 genomes: Ekeberg's (every level runs to the end), random ones (many stop early) and one
// a gene short (a failed result).
struct Batch {
  std::unique_ptr<ga::Problem> problem;
  std::vector<ga::Genome> genomes;
};

Batch batch(const std::string& stage) {
  Batch b;
  const auto spec = scenes::stage_spec(stage, {"simulation.duration_s=3", "analysis.settle_s=0.5"});
  b.problem = scenes::make_stage_problem(spec);
  b.genomes.push_back(scenes::ekeberg_genome(spec));
  ga::Random rng(20);
  while (b.genomes.size() < 16) {
    ga::Genome g(b.problem->dimension());
    for (double& x : g) x = rng.uniform();
    b.genomes.push_back(std::move(g));
  }
  b.genomes.push_back(b.genomes[0]);
  b.genomes.back().pop_back();  // a gene short: the scene cannot be built
  return b;
}

}  // namespace

class Lanes : public ::testing::TestWithParam<const char*> {};

TEST_P(Lanes, EveryGenomeGetsItsResultAloneForEveryWidthAndKernel) {
  const Batch b = batch(GetParam());
  const std::string_view best = neural::update_kernel_name();
  std::vector<ga::EvaluationResult> first_kernel;
  for (std::string_view kernel : neural::available_update_kernels()) {
    neural::force_update_kernel(kernel);
    std::vector<ga::EvaluationResult> alone;
    for (const auto& g : b.genomes) alone.push_back(b.problem->evaluate(g));
    if (first_kernel.empty()) {
      first_kernel = alone;
      int early = 0, whole = 0;
      for (const auto& r : alone) {
        early += metric(r, "stopped_early") > 0 ? 1 : 0;
        whole += metric(r, "stopped_early") == 0 && metric(r, "runs") == 4 ? 1 : 0;
      }
      EXPECT_GE(early, 3) << "too few genomes stop early for the test to say much";
      EXPECT_GE(whole, 1) << "no genome runs every level to the end";
      EXPECT_TRUE(alone.back().failed);
    }
    for (std::size_t i = 0; i < alone.size(); ++i)
      EXPECT_TRUE(same_result(alone[i], first_kernel[i])) << "kernel " << kernel << ", genome " << i;
    for (std::size_t lanes : {1, 2, 3, 8, 16}) {
      const auto together = in_lanes(*b.problem, b.genomes, lanes);
      for (std::size_t i = 0; i < together.size(); ++i)
        EXPECT_TRUE(same_result(together[i], alone[i]))
            << "kernel " << kernel << ", " << lanes << " lanes, genome " << i;
    }
  }
  neural::force_update_kernel(best);
}

TEST_P(Lanes, TheThreadedEvaluatorGivesTheSameResultsForAnyLanesAndThreads) {
  const Batch b = batch(GetParam());
  const auto one = ga::ThreadPoolEvaluator(1).evaluate(*b.problem, b.genomes);
  const auto lanes = ga::ThreadPoolEvaluator(2, 5).evaluate(*b.problem, b.genomes);
  const auto guarded = ga::evaluate_guarded(*b.problem, b.genomes, 16);
  ASSERT_EQ(guarded.size(), one.size());
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_TRUE(same_result(guarded[i], one[i])) << "genome " << i;
  ASSERT_EQ(lanes.size(), one.size());
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_TRUE(same_result(lanes[i], one[i])) << "genome " << i;
}

INSTANTIATE_TEST_SUITE_P(OscillatorStages, Lanes, ::testing::Values("oscillator", "oscillator_bio"));

// A stage without a lanes path of its own evaluates its genomes one after the other.
TEST(LanesDefault, AStageWithoutLanesEvaluatesOneAfterTheOther) {
  const auto spec = scenes::stage_spec("coupling", {"simulation.duration_s=0.3", "analysis.settle_s=0.1"});
  const auto problem = scenes::make_stage_problem(spec);
  const std::vector<ga::Genome> genomes(2, scenes::ekeberg_genome(spec));
  const auto together = in_lanes(*problem, genomes, 2);
  ASSERT_EQ(together.size(), 2u);
  EXPECT_TRUE(same_result(together[0], problem->evaluate(genomes[0])));
  EXPECT_TRUE(same_result(together[1], together[0]));
}
