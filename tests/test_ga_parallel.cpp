// The shared work loop and the thread-pool evaluator: every index once, results in input order,
// failures reported the same way for any thread count.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "animat/ga/evaluator.hpp"
#include "animat/ga/parallel.hpp"
#include "ga_test_problems.hpp"

namespace {

using namespace animat::ga;

TEST(GaParallel, EveryIndexRunsExactlyOnce) {
  for (const std::size_t threads : {1u, 2u, 3u, 64u}) {
    for (const std::size_t n : {0u, 1u, 2u, 5u, 1000u}) {
      std::vector<std::atomic<int>> hits(n);
      parallel_for(n, threads, [&](std::size_t i) { ++hits[i]; });
      for (std::size_t i = 0; i < n; ++i)
        ASSERT_EQ(hits[i].load(), 1) << "n " << n << " threads " << threads << " i " << i;
    }
  }
  EXPECT_THROW(parallel_for(3, 0, [](std::size_t) {}), std::invalid_argument);
}

// Items 5 and 9 throw; whichever thread meets which first, the error of item 5 is the one
// rethrown, and every item below 5 has run.
TEST(GaParallel, TheLowestFailingIndexIsRethrown) {
  for (const std::size_t threads : {1u, 2u, 3u}) {
    std::vector<std::atomic<int>> hits(20);
    try {
      parallel_for(20, threads, [&](std::size_t i) {
        ++hits[i];
        if (i == 5 || i == 9) throw std::runtime_error("item " + std::to_string(i));
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "item 5") << threads;
    }
    for (std::size_t i = 0; i <= 5; ++i) EXPECT_EQ(hits[i].load(), 1) << i;
  }
}

TEST(GaParallel, ThreadPoolResultsAreInInputOrder) {
  test_problems::SphereProblem sphere(2);
  std::vector<Genome> genomes;
  for (int i = 0; i < 50; ++i) genomes.push_back({i / 50.0, 1.0 - i / 50.0});
  for (const std::size_t threads : {1u, 2u, 4u}) {
    ThreadPoolEvaluator ev(threads);
    const auto results = ev.evaluate(sphere, genomes);
    ASSERT_EQ(results.size(), genomes.size());
    for (std::size_t i = 0; i < genomes.size(); ++i) EXPECT_EQ(results[i], sphere.evaluate(genomes[i])) << i;
  }
  EXPECT_EQ(ThreadPoolEvaluator(1).description(), "1 thread");
  EXPECT_EQ(ThreadPoolEvaluator(2).description(), "2 threads");
  EXPECT_THROW(ThreadPoolEvaluator(0), std::invalid_argument);
}

class ThrowsAnything final : public test_problems::SphereProblem {
 public:
  ThrowsAnything() : SphereProblem(1) {}
  EvaluationResult evaluate(std::span<const double> x) const override {
    if (x[0] < 0.5) throw 42;
    return {1.0, {}, true, ""};
  }
};

// An evaluation that throws is a failed result carrying the reason; the batch goes on.
TEST(GaParallel, ExceptionsBecomeFailedResults) {
  test_problems::FaultyProblem faulty(0.5);
  const std::vector<Genome> genomes = {
      {0.1, 0.9, 0.9, 0.9}, {0.9, 0.9, 0.9, 0.9}, {0.9, 0.1, 0.9, 0.9}, {0.9, 0.9, 0.1, 0.9}};
  ThreadPoolEvaluator ev(2);
  const auto r = ev.evaluate(faulty, genomes);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_TRUE(r[0].failed);
  EXPECT_EQ(r[0].failure_reason, "exception: first gene 0.100000 too small");
  EXPECT_FALSE(r[1].failed);
  EXPECT_TRUE(r[2].failed);
  EXPECT_EQ(r[2].failure_reason, "fitness is not finite (nan)");
  EXPECT_TRUE(r[3].failed);
  EXPECT_EQ(r[3].failure_reason, "run diverged");
  ThrowsAnything odd;
  const auto s = ev.evaluate(odd, std::vector<Genome>{{0.1}, {0.9}});
  EXPECT_EQ(s[0].failure_reason, "exception of a type that is not std::exception");
  EXPECT_EQ(s[1].failure_reason, "failed without a reason");
}

}  // namespace

namespace {

// A problem with lanes of its own: it takes up to `lanes` genomes before putting any result (as a
// lane kernel does), remembers the most it held, and throws once it has taken the genome whose
// first gene is `poison` (the one-at-a-time fallback must then give every result).
class LanesProblem final : public Problem {
 public:
  explicit LanesProblem(double poison = -1.0) : poison_(poison) {}
  std::size_t dimension() const override { return 2; }
  EvaluationResult evaluate(std::span<const double> g) const override {
    if (g[0] == poison_) return {0.0, {}, true, "poisoned"};
    return {g[0] + 2.0 * g[1], {{"g0", g[0]}}, false, ""};
  }
  void evaluate_lanes(std::span<const Genome> genomes, std::size_t lanes, LaneQueue& queue) const override {
    std::vector<std::size_t> held;
    for (;;) {
      while (held.size() < lanes) {
        const auto i = queue.next();
        if (!i) break;
        if (genomes[*i][0] == poison_) throw std::runtime_error("a lane broke");
        held.push_back(*i);
      }
      std::size_t most = most_held_.load();
      while (held.size() > most && !most_held_.compare_exchange_weak(most, held.size())) {
      }
      if (held.empty()) return;
      for (const std::size_t i : held) queue.put(i, evaluate(genomes[i]));
      held.clear();
    }
  }
  std::size_t most_held() const { return most_held_.load(); }

 private:
  double poison_;
  mutable std::atomic<std::size_t> most_held_{0};
};

}  // namespace

TEST(GaParallel, LanesGiveTheResultsOfOneAtATime) {
  std::vector<Genome> genomes;
  for (int i = 0; i < 37; ++i) genomes.push_back({i / 37.0, 1.0 - i / 37.0});
  for (const double poison : {-1.0, 20 / 37.0}) {
    const LanesProblem p(poison);
    const auto one = ThreadPoolEvaluator(1).evaluate(p, genomes);
    for (const std::size_t threads : {1u, 2u, 3u})
      for (const std::size_t lanes : {2u, 5u, 16u, 64u}) {
        const LanesProblem q(poison);
        const auto r = ThreadPoolEvaluator(threads, lanes).evaluate(q, genomes);
        EXPECT_EQ(r, one) << threads << " threads, " << lanes << " lanes, poison " << poison;
        if (poison < 0) {
          EXPECT_LE(q.most_held(), lanes);
          if (lanes < 16) {
            EXPECT_EQ(q.most_held(), lanes) << "the lanes were never full";
          }
        }
      }
    EXPECT_EQ(one[20].failed, poison > 0);
  }
  EXPECT_EQ(ThreadPoolEvaluator(2, 8).description(), "2 threads × 8 lanes");
  EXPECT_THROW(ThreadPoolEvaluator(1, 0), std::invalid_argument);
}
