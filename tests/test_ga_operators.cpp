// Each GA operator against its formula (docs/evolution.md): rank probabilities, couple
// selection, cut points and the swapped segment, mutation and its clipping, truncation.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include "animat/ga/operators.hpp"

namespace {

using namespace animat::ga;

// Five standard errors of a frequency estimated from `n` draws of an event of probability p.
double five_sigma(double p, int n) { return 5.0 * std::sqrt(p * (1.0 - p) / n); }

TEST(GaOperators, RankProbabilitiesFollowTheLinearRankingFormula) {
  for (const std::size_t n : {2u, 3u, 10u, 100u}) {
    for (const double s : {1.0, 1.2, 1.5, 2.0}) {
      const auto p = rank_probabilities(n, s);
      ASSERT_EQ(p.size(), n);
      double sum = 0.0;
      const double nn = static_cast<double>(n);
      for (std::size_t k = 0; k < n; ++k) {
        const double i = nn - 1.0 - static_cast<double>(k);  // rank: the best (k = 0) has n − 1
        EXPECT_NEAR(p[k], (2.0 - s) / nn + 2.0 * i * (s - 1.0) / (nn * (nn - 1.0)), 1e-15) << n << " " << s << " " << k;
        EXPECT_GE(p[k], 0.0);
        if (k > 0 && s > 1.0) {
          EXPECT_LT(p[k], p[k - 1]);  // the better, the likelier
        }
        sum += p[k];
      }
      EXPECT_NEAR(sum, 1.0, 1e-14);
      EXPECT_NEAR(p.front() * nn, s, 1e-12);  // the best is chosen s times as often as the average
      EXPECT_NEAR(p.back() * nn, 2.0 - s, 1e-12);
    }
  }
}

TEST(GaOperators, RankProbabilitiesRefuseBadArguments) {
  EXPECT_THROW(rank_probabilities(1, 1.5), std::invalid_argument);
  EXPECT_THROW(rank_probabilities(10, 0.99), std::invalid_argument);
  EXPECT_THROW(rank_probabilities(10, 2.01), std::invalid_argument);
  EXPECT_THROW(rank_probabilities(10, std::nan("")), std::invalid_argument);
}

// The first parent follows p; the second never repeats the first and follows p renormalised over
// the others: P(second = j) = Σ_{i ≠ j} p_i p_j / (1 − p_i).
TEST(GaOperators, CouplesFollowTheRankProbabilities) {
  const auto p = rank_probabilities(5, 2.0);
  Random rng(21);
  const int draws = 200000;
  std::vector<int> first(5, 0), second(5, 0);
  for (int d = 0; d < draws; ++d) {
    const Couple c = select_couple(p, rng);
    ASSERT_NE(c.first, c.second);
    ASSERT_LT(c.first, 5u);
    ASSERT_LT(c.second, 5u);
    ++first[c.first];
    ++second[c.second];
  }
  EXPECT_EQ(first[4], 0);  // s = 2: the worst is never the first parent
  for (std::size_t j = 0; j < 5; ++j) {
    double q = 0.0;
    for (std::size_t i = 0; i < 5; ++i)
      if (i != j) q += p[i] * p[j] / (1.0 - p[i]);
    EXPECT_NEAR(static_cast<double>(first[j]) / draws, p[j], five_sigma(p[j], draws) + 1e-12) << j;
    EXPECT_NEAR(static_cast<double>(second[j]) / draws, q, five_sigma(q, draws) + 1e-12) << j;
  }
}

TEST(GaOperators, ASelectionDrawsExactlyTwoUniforms) {
  const auto p = rank_probabilities(10, 1.5);
  Random a(4), b(4);
  select_couple(p, a);
  b.uniform();
  b.uniform();
  EXPECT_EQ(a, b);
}

// Two members at s = 2: the worst has no chance, yet a couple needs two members.
TEST(GaOperators, TwoMembersAlwaysMakeTheOnlyCouple) {
  const auto p = rank_probabilities(2, 2.0);
  Random rng(1);
  for (int d = 0; d < 100; ++d) {
    const Couple c = select_couple(p, rng);
    EXPECT_EQ(c.first, 0u);
    EXPECT_EQ(c.second, 1u);
  }
  EXPECT_THROW(select_couple(std::vector<double>{1.0}, rng), std::invalid_argument);
}

// Every one of the C(n + 1, 2) pairs of distinct boundaries is equally likely.
TEST(GaOperators, CutPointsAreUniformOverPairsOfBoundaries) {
  Random rng(8);
  const std::size_t n = 4;
  const int draws = 100000;
  std::map<std::pair<std::size_t, std::size_t>, int> seen;
  for (int d = 0; d < draws; ++d) {
    const CutPoints c = draw_cut_points(n, rng);
    ASSERT_LT(c.begin, c.end);
    ASSERT_LE(c.end, n);
    ++seen[{c.begin, c.end}];
  }
  ASSERT_EQ(seen.size(), 10u);
  for (const auto& [pair, count] : seen)
    EXPECT_NEAR(static_cast<double>(count) / draws, 0.1, five_sigma(0.1, draws)) << pair.first << "," << pair.second;
  // One gene: the only pair is the whole genome.
  const CutPoints one = draw_cut_points(1, rng);
  EXPECT_EQ(one.begin, 0u);
  EXPECT_EQ(one.end, 1u);
  EXPECT_THROW(draw_cut_points(0, rng), std::invalid_argument);
}

TEST(GaOperators, CrossoverSwapsExactlyTheSegmentBetweenTheCuts) {
  std::vector<double> a, b;
  for (int k = 0; k < 10; ++k) {
    a.push_back(k);
    b.push_back(10 + k);
  }
  two_point_crossover(a, b, {3, 7});
  EXPECT_EQ(a, (std::vector<double>{0, 1, 2, 13, 14, 15, 16, 7, 8, 9}));
  EXPECT_EQ(b, (std::vector<double>{10, 11, 12, 3, 4, 5, 6, 17, 18, 19}));
  two_point_crossover(a, b, {0, 10});  // the whole genome: the children trade places
  EXPECT_EQ(b, (std::vector<double>{0, 1, 2, 13, 14, 15, 16, 7, 8, 9}));
  std::vector<double> c(9);
  EXPECT_THROW(two_point_crossover(a, c, {0, 2}), std::invalid_argument);
  EXPECT_THROW(two_point_crossover(a, b, {2, 11}), std::invalid_argument);
}

TEST(GaOperators, MutatedGeneAddsRangeTimesAnOffsetAndClips) {
  EXPECT_EQ(mutated_gene(0.4, 0.2, 0.5), 0.4);
  EXPECT_DOUBLE_EQ(mutated_gene(0.4, 0.2, 0.0), 0.3);
  EXPECT_DOUBLE_EQ(mutated_gene(0.4, 0.2, 0.75), 0.45);
  EXPECT_EQ(mutated_gene(0.01, 0.1, 0.0), 0.0);            // 0.01 − 0.05 clipped at 0
  EXPECT_EQ(mutated_gene(0.99, 0.1, 1.0 - 0x1p-53), 1.0);  // ≈ 0.99 + 0.05 clipped at 1
  EXPECT_EQ(mutated_gene(0.7, 0.0, 0.1), 0.7);
}

// From the middle of the range with p_mut = 1 the change is range · U[−0.5, 0.5): mean 0,
// variance range² / 12, never beyond ±range / 2.
TEST(GaOperators, MutationDistributionHasTheUniformMoments) {
  const double range = 0.1;
  const int n = 400000;
  std::vector<double> g(n, 0.5);
  Random rng(17);
  EXPECT_EQ(mutate(g, 1.0, range, rng), static_cast<std::size_t>(n));
  double sum = 0.0, sum2 = 0.0;
  for (const double x : g) {
    const double d = x - 0.5;
    ASSERT_GE(d, -range / 2);
    ASSERT_LT(d, range / 2);
    sum += d;
    sum2 += d * d;
  }
  const double a = range / 2;  // the change is uniform on [−a, a)
  EXPECT_NEAR(sum / n, 0.0, 5.0 * std::sqrt(a * a / 3.0 / n));
  // Var(d²) = E d⁴ − (E d²)² = a⁴/5 − a⁴/9.
  EXPECT_NEAR(sum2 / n, range * range / 12.0, 5.0 * std::sqrt((a * a * a * a / 5.0 - a * a * a * a / 9.0) / n));
}

TEST(GaOperators, MutationProbabilityIsPerGene) {
  const int n = 200000;
  std::vector<double> g(n, 0.5);
  Random rng(2);
  const std::size_t mutated = mutate(g, 0.3, 0.1, rng);
  std::size_t changed = 0;
  for (const double x : g) changed += x != 0.5;
  EXPECT_NEAR(static_cast<double>(mutated) / n, 0.3, five_sigma(0.3, n));
  EXPECT_LE(changed, mutated);  // a draw of exactly u = 0.5 would leave a mutated gene in place
  EXPECT_GE(changed + 5, mutated);
  // p_mut = 0: nothing changes, and exactly one draw per gene is spent.
  std::vector<double> h(50, 0.25);
  Random a(3), b(3);
  EXPECT_EQ(mutate(h, 0.0, 0.5, a), 0u);
  for (const double x : h) EXPECT_EQ(x, 0.25);
  for (int k = 0; k < 50; ++k) b.uniform();
  EXPECT_EQ(a, b);
}

// At the bounds half the mutations would leave [0, 1]; they stop at the bound.
TEST(GaOperators, MutationClipsAtZeroAndOne) {
  const int n = 100000;
  for (const double start : {0.0, 1.0}) {
    std::vector<double> g(n, start);
    Random rng(5);
    mutate(g, 1.0, 1.0, rng);
    int at_bound = 0;
    for (const double x : g) {
      ASSERT_GE(x, 0.0);
      ASSERT_LE(x, 1.0);
      at_bound += x == start;
    }
    EXPECT_NEAR(static_cast<double>(at_bound) / n, 0.5, five_sigma(0.5, n)) << start;
  }
}

Individual member(double fitness, std::uint64_t id) {
  Individual m;
  m.genome = {static_cast<double>(id) / 100.0};
  m.result.fitness = fitness;
  m.id = id;
  return m;
}

TEST(GaOperators, TruncationKeepsTheBestAndPrefersTheOlderOnTies) {
  std::vector<Individual> pool = {member(1.0, 0),  member(3.0, 1), member(2.0, 2), member(3.0, 3),
                                  member(-1.0, 4), member(2.0, 5), member(3.0, 6), member(0.5, 7)};
  truncate(pool, 4);
  ASSERT_EQ(pool.size(), 4u);
  std::vector<std::uint64_t> ids;
  for (const auto& m : pool) ids.push_back(m.id);
  EXPECT_EQ(ids, (std::vector<std::uint64_t>{1, 3, 6, 2}));  // the three 3.0s by age, then the older 2.0
  truncate(pool, 10);                                        // asking for more than the pool keeps it whole
  EXPECT_EQ(pool.size(), 4u);
  EXPECT_TRUE(fitter(member(2.0, 9), member(1.0, 0)));
  EXPECT_TRUE(fitter(member(1.0, 0), member(1.0, 9)));
  EXPECT_FALSE(fitter(member(1.0, 9), member(1.0, 9)));
}

}  // namespace
