// The GA as a whole: parameter validation, reaching known optima, the same result for any
// evaluator and thread count, failing evaluations, and the bookkeeping of a run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "animat/ga/algorithm.hpp"
#include "ga_test_problems.hpp"

namespace {

using namespace animat::ga;
using animat::ga::test_problems::FaultyProblem;
using animat::ga::test_problems::RastriginProblem;
using animat::ga::test_problems::SerialOnlyProblem;
using animat::ga::test_problems::SphereProblem;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const GaError& e) {
    return e.what();
  }
  return "";
}

GaParameters small(std::uint64_t seed = 1) {
  GaParameters p;
  p.population = 20;
  p.children = 20;
  p.generations = 15;
  p.seed = seed;
  return p;
}

TEST(GaParameters, DefaultsAreValid) {
  EXPECT_NO_THROW(validate(GaParameters{}));
  EXPECT_EQ(GaParameters{}.population, 100u);
  EXPECT_EQ(GaParameters{}.generations, 100u);
}

TEST(GaParameters, EachOutOfRangeValueIsNamedWithItsRange) {
  struct Case {
    std::function<void(GaParameters&)> set;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](GaParameters& p) { p.population = 1; }, "GA parameter population = 1: must be in [2, 1000000]"},
      {[](GaParameters& p) { p.population = 1000001; }, "population = 1000001: must be in [2, 1000000]"},
      {[](GaParameters& p) { p.children = 0; }, "children = 0: must be in [1, 1000000]"},
      {[](GaParameters& p) { p.p_xover = -0.1; }, "p_xover = -0.10000000000000001: must be in [0, 1]"},
      {[](GaParameters& p) { p.p_xover = 1.5; }, "p_xover = 1.5: must be in [0, 1]"},
      {[](GaParameters& p) { p.p_mut = std::nan(""); }, "p_mut = nan: must be in [0, 1]"},
      {[](GaParameters& p) { p.p_mut = 2; }, "p_mut = 2: must be in [0, 1]"},
      {[](GaParameters& p) { p.mutation_range = -1; }, "mutation_range = -1: must be in [0, 2]"},
      {[](GaParameters& p) { p.mutation_range = 2.5; }, "mutation_range = 2.5: must be in [0, 2]"},
      {[](GaParameters& p) { p.generations = 0; }, "generations = 0: must be in [1, 1000000]"},
      {[](GaParameters& p) { p.selection_pressure = 0.5; }, "selection_pressure = 0.5: must be in [1, 2]"},
      {[](GaParameters& p) { p.selection_pressure = 2.1; },
       "selection_pressure = 2.1000000000000001: must be in [1, 2]"},
  };
  for (const auto& c : cases) {
    GaParameters p;
    c.set(p);
    const std::string e = error_of([&] { validate(p); });
    EXPECT_NE(e.find(c.message), std::string::npos) << e;
    EXPECT_EQ(error_of([&] { GeneticAlgorithm ga(p); }), e);  // the constructor validates too
  }
  // The bounds themselves are allowed.
  GaParameters edge;
  edge.population = 2;
  edge.children = 1;
  edge.p_xover = 1;
  edge.p_mut = 0;
  edge.mutation_range = 2;
  edge.generations = 1;
  edge.selection_pressure = 2;
  EXPECT_NO_THROW(validate(edge));
}

// The sphere in 6 dimensions: within 10 050 evaluations (50 + 200 generations of 50) every seed
// gets within 0.0032 of the optimum (fitness above −1e-5); the initial population's best is
// around −0.1.
TEST(GaAlgorithm, ReachesTheSphereOptimum) {
  SphereProblem sphere(6);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    GaParameters p;
    p.population = 50;
    p.children = 50;
    p.generations = 200;
    p.seed = seed;
    GeneticAlgorithm ga(p);
    ThreadPoolEvaluator ev(1);
    const GenerationStats first = ga.init(sphere, ev);
    EXPECT_LT(first.best_fitness, -1e-3) << seed;  // not solved by luck
    ga.run(sphere, ev);
    EXPECT_EQ(ga.evaluations(), 10050u);
    EXPECT_GT(ga.best().result.fitness, -1e-5) << "seed " << seed;
    for (std::size_t k = 0; k < 6; ++k) EXPECT_NEAR(ga.best().genome[k], sphere.centre(k), 0.0032) << seed;
  }
}

// Rastrigin in 4 dimensions, a local optimum at every integer point: with Mut_Range 0.2 the GA
// finds the global basin (fitness above −0.01; the nearest local optimum scores −0.995) within
// 20 100 evaluations for every seed.
TEST(GaAlgorithm, ReachesTheRastriginOptimum) {
  RastriginProblem rastrigin(4);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    GaParameters p;
    p.population = 100;
    p.children = 100;
    p.generations = 200;
    p.mutation_range = 0.2;
    p.seed = seed;
    GeneticAlgorithm ga(p);
    ThreadPoolEvaluator ev(1);
    ga.run(rastrigin, ev);
    EXPECT_GT(ga.best().result.fitness, -0.01) << "seed " << seed;
  }
}

// Evaluates back to front, one at a time: a different order than any thread pool uses.
class BackwardsEvaluator final : public Evaluator {
 public:
  std::vector<EvaluationResult> evaluate(const Problem& problem, std::span<const Genome> genomes) override {
    std::vector<EvaluationResult> r(genomes.size());
    for (std::size_t i = genomes.size(); i-- > 0;) r[i] = evaluate_guarded(problem, genomes[i]);
    return r;
  }
  std::string description() const override { return "backwards"; }
};

std::vector<GenerationStats> run_with(Evaluator& ev, const Problem& problem, const GaParameters& p,
                                      std::vector<Individual>& final_population) {
  GeneticAlgorithm ga(p);
  std::vector<GenerationStats> log;
  ga.run(problem, ev, [&](const GeneticAlgorithm&, const GenerationStats& s) { log.push_back(s); });
  final_population = ga.population();
  return log;
}

TEST(GaAlgorithm, TheSameResultForAnyThreadCountAndEvaluator) {
  SphereProblem sphere(8);
  const GaParameters p = small(99);
  ThreadPoolEvaluator one(1), two(2), three(3);
  BackwardsEvaluator backwards;
  std::vector<Individual> pop1, pop2, pop3, popb;
  const auto log1 = run_with(one, sphere, p, pop1);
  EXPECT_EQ(run_with(two, sphere, p, pop2), log1);
  EXPECT_EQ(run_with(three, sphere, p, pop3), log1);
  EXPECT_EQ(run_with(backwards, sphere, p, popb), log1);
  EXPECT_EQ(pop2, pop1);  // genes, fitness, metrics and ids, compared exactly
  EXPECT_EQ(pop3, pop1);
  EXPECT_EQ(popb, pop1);
  // And another seed gives another run.
  std::vector<Individual> other;
  run_with(one, sphere, small(100), other);
  EXPECT_NE(other, pop1);
}

TEST(GaAlgorithm, AProblemThatIsNotThreadSafeIsEvaluatedSerially) {
  SerialOnlyProblem problem;
  ThreadPoolEvaluator two(2);
  GeneticAlgorithm ga(small());
  ga.run(problem, two);
  EXPECT_EQ(problem.max_in_flight(), 1);
}

// Throwing, NaN and reported failures all become failed members at the problem's worst fitness,
// counted in the statistics; the run goes on and they are bred out.
TEST(GaAlgorithm, FailedEvaluationsGetTheWorstFitnessAndTheRunGoesOn) {
  FaultyProblem problem(0.2);
  GaParameters p = small(3);
  p.population = 40;
  p.children = 40;
  GeneticAlgorithm ga(p);
  ThreadPoolEvaluator ev(2);
  const GenerationStats g0 = ga.init(problem, ev);
  EXPECT_GT(g0.failures, 0u);
  EXPECT_EQ(g0.worst_fitness, problem.worst_fitness());
  bool threw = false, nan = false, reported = false;
  for (const auto& m : ga.population()) {
    if (!m.result.failed) continue;
    EXPECT_EQ(m.result.fitness, problem.worst_fitness());
    threw = threw || m.result.failure_reason.find("exception: first gene") == 0;
    nan = nan || m.result.failure_reason == "fitness is not finite (nan)";
    if (m.result.failure_reason == "run diverged") {
      reported = true;
      EXPECT_EQ(m.result.metrics.size(), 1u);  // a failed evaluation keeps its metrics for the log
    }
  }
  EXPECT_TRUE(threw);
  EXPECT_TRUE(nan);
  EXPECT_TRUE(reported);
  std::size_t failures = g0.failures;
  ga.run(problem, ev, [&](const GeneticAlgorithm&, const GenerationStats& s) { failures += s.failures; });
  EXPECT_TRUE(ga.finished());
  EXPECT_GT(failures, g0.failures);  // children kept failing now and then
  for (const auto& m : ga.population()) EXPECT_FALSE(m.result.failed);
}

TEST(GaAlgorithm, StatisticsAndBookkeeping) {
  SphereProblem sphere(5);
  GaParameters p = small(5);
  p.children = 7;  // odd: the last couple gives one child
  GeneticAlgorithm ga(p);
  ThreadPoolEvaluator ev(1);
  std::vector<GenerationStats> log;
  ga.run(sphere, ev, [&](const GeneticAlgorithm& g, const GenerationStats& s) {
    log.push_back(s);
    EXPECT_EQ(g.generation(), s.generation);
  });
  ASSERT_EQ(log.size(), p.generations + 1);
  for (std::size_t g = 0; g < log.size(); ++g) {
    const auto& s = log[g];
    EXPECT_EQ(s.generation, g);
    EXPECT_EQ(s.evaluations, g == 0 ? p.population : p.children);
    EXPECT_EQ(s.total_evaluations, p.population + g * p.children);
    EXPECT_LE(s.worst_fitness, s.mean_fitness);
    EXPECT_LE(s.mean_fitness, s.best_fitness);
    if (g > 0) {
      EXPECT_GE(s.best_fitness, log[g - 1].best_fitness);  // (μ + λ) never loses its best
      EXPECT_GE(s.worst_fitness, log[g - 1].worst_fitness);
    }
  }
  const auto& pop = ga.population();
  ASSERT_EQ(pop.size(), p.population);
  EXPECT_TRUE(std::is_sorted(pop.begin(), pop.end(), fitter));
  double sum = 0.0;
  for (const auto& m : pop) {
    sum += m.result.fitness;
    EXPECT_EQ(m.result, sphere.evaluate(m.genome));  // each member's stored result is its genome's
    EXPECT_LT(m.id, ga.evaluations());
    for (const double x : m.genome) {
      EXPECT_GE(x, 0.0);
      EXPECT_LE(x, 1.0);
    }
  }
  EXPECT_EQ(log.back().mean_fitness, sum / static_cast<double>(p.population));
  EXPECT_EQ(log.back().best_fitness, ga.best().result.fitness);
}

TEST(GaAlgorithm, CallsOutOfOrderAreRefused) {
  SphereProblem sphere(3), other(4);
  ThreadPoolEvaluator ev(1);
  GaParameters p = small();
  p.generations = 1;
  GeneticAlgorithm ga(p);
  EXPECT_NE(error_of([&] { ga.step_generation(sphere, ev); }).find("before init"), std::string::npos);
  EXPECT_NE(error_of([&] { ga.best(); }).find("no population"), std::string::npos);
  EXPECT_NE(error_of([&] { ga.checkpoint(); }).find("before init"), std::string::npos);
  ga.init(sphere, ev);
  EXPECT_NE(error_of([&] { ga.init(sphere, ev); }).find("init called twice"), std::string::npos);
  EXPECT_NE(error_of([&] { ga.step_generation(other, ev); }).find("the problem has 4 genes, the population 3"),
            std::string::npos);
  ga.step_generation(sphere, ev);
  EXPECT_TRUE(ga.finished());
  EXPECT_NE(error_of([&] { ga.step_generation(sphere, ev); }).find("all 1 generations are done"), std::string::npos);
}

// Breaks (like a lost worker) on its `break_on`-th batch, then works again.
class FlakyEvaluator final : public Evaluator {
 public:
  explicit FlakyEvaluator(int break_on) : break_on_(break_on) {}
  std::vector<EvaluationResult> evaluate(const Problem& problem, std::span<const Genome> genomes) override {
    if (++calls_ == break_on_) throw std::runtime_error("worker lost");
    return inner_.evaluate(problem, genomes);
  }
  std::string description() const override { return "flaky"; }

 private:
  int break_on_;
  int calls_ = 0;
  ThreadPoolEvaluator inner_{1};
};

// A step that throws leaves the GA untouched, so repeating it gives the uninterrupted run.
TEST(GaAlgorithm, AStepThatThrowsChangesNothing) {
  SphereProblem sphere(4);
  ThreadPoolEvaluator ev(1);
  GeneticAlgorithm whole(small(8));
  whole.run(sphere, ev);
  for (const int break_on : {1, 2, 5}) {
    FlakyEvaluator flaky(break_on);
    GeneticAlgorithm ga(small(8));
    while (!ga.finished()) {
      const GeneticAlgorithm before = ga;
      try {
        if (ga.initialised())
          ga.step_generation(sphere, flaky);
        else
          ga.init(sphere, flaky);
      } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "worker lost");
        EXPECT_EQ(ga, before) << "break on batch " << break_on;
      }
    }
    EXPECT_EQ(ga, whole) << "break on batch " << break_on;
  }
}

class ShortEvaluator final : public Evaluator {
 public:
  std::vector<EvaluationResult> evaluate(const Problem&, std::span<const Genome> genomes) override {
    return std::vector<EvaluationResult>(genomes.size() - 1);
  }
  std::string description() const override { return "short"; }
};

class NoFloorProblem final : public SphereProblem {
 public:
  NoFloorProblem() : SphereProblem(2) {}
  double worst_fitness() const override { return -INFINITY; }
};

TEST(GaAlgorithm, BrokenEvaluatorsAndProblemsAreRefused) {
  SphereProblem sphere(3);
  ShortEvaluator short_ev;
  GeneticAlgorithm ga(small());
  EXPECT_NE(error_of([&] { ga.init(sphere, short_ev); }).find("evaluator 'short' returned 19 results for 20 genomes"),
            std::string::npos);
  NoFloorProblem no_floor;
  ThreadPoolEvaluator ev(1);
  GeneticAlgorithm gb(small());
  EXPECT_NE(error_of([&] { gb.init(no_floor, ev); }).find("worst_fitness() is -inf, not finite"), std::string::npos);
}

}  // namespace
