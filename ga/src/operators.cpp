#include "animat/ga/operators.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace animat::ga {
namespace {

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

// Roulette over `p` without index `skip`: the first k whose running sum exceeds u · total. The
// running sum repeats the additions of `total` in the same order, so it reaches exactly `total`;
// u · total can still round up to it, hence the fallback to the last member with a chance.
// When nobody but `skip` has a chance (two members at s = 2) the others are equally likely.
std::size_t roulette(std::span<const double> p, double u, std::size_t skip) {
  double total = 0.0;
  std::size_t candidates = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (k != skip) {
      total += p[k];
      ++candidates;
    }
  if (candidates == 0) throw std::invalid_argument("select_couple: a couple needs at least two members");
  if (!(total > 0.0)) {
    auto pick = std::min(static_cast<std::size_t>(u * static_cast<double>(candidates)), candidates - 1);
    for (std::size_t k = 0; k < p.size(); ++k)
      if (k != skip && pick-- == 0) return k;
  }
  const double target = u * total;
  double sum = 0.0;
  std::size_t last = kNone;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (k == skip || !(p[k] > 0.0)) continue;
    sum += p[k];
    last = k;
    if (target < sum) return k;
  }
  return last;
}

}  // namespace

bool fitter(const Individual& a, const Individual& b) {
  if (a.result.fitness != b.result.fitness) return a.result.fitness > b.result.fitness;
  return a.id < b.id;
}

std::vector<double> rank_probabilities(std::size_t n, double pressure) {
  if (n < 2)
    throw std::invalid_argument("rank_probabilities: the population must have at least 2 members, has " +
                                std::to_string(n));
  if (!(pressure >= 1.0 && pressure <= 2.0))
    throw std::invalid_argument("rank_probabilities: selection pressure " + std::to_string(pressure) +
                                " is outside [1, 2]");
  const double nn = static_cast<double>(n);
  const double base = (2.0 - pressure) / nn;
  const double slope = 2.0 * (pressure - 1.0) / (nn * (nn - 1.0));
  std::vector<double> p(n);
  for (std::size_t k = 0; k < n; ++k) p[k] = base + static_cast<double>(n - 1 - k) * slope;
  return p;
}

Couple select_couple(std::span<const double> probabilities, Random& rng) {
  Couple c;
  c.first = roulette(probabilities, rng.uniform(), kNone);
  c.second = roulette(probabilities, rng.uniform(), c.first);
  return c;
}

CutPoints draw_cut_points(std::size_t n, Random& rng) {
  if (n == 0) throw std::invalid_argument("draw_cut_points: a genome needs at least one gene");
  const auto a = static_cast<std::size_t>(rng.uniform_int(n + 1));
  auto b = static_cast<std::size_t>(rng.uniform_int(n));
  if (b >= a) ++b;
  return {std::min(a, b), std::max(a, b)};
}

void two_point_crossover(std::span<double> a, std::span<double> b, CutPoints cut) {
  if (a.size() != b.size() || cut.begin > cut.end || cut.end > a.size())
    throw std::invalid_argument("two_point_crossover: genomes of " + std::to_string(a.size()) + " and " +
                                std::to_string(b.size()) + " genes, cut [" + std::to_string(cut.begin) + ", " +
                                std::to_string(cut.end) + ")");
  for (std::size_t k = cut.begin; k < cut.end; ++k) std::swap(a[k], b[k]);
}

double mutated_gene(double gene, double range, double u) {
  return std::clamp(gene + range * (u - 0.5), kGeneMin, kGeneMax);
}

std::size_t mutate(std::span<double> genome, double p_mut, double range, Random& rng) {
  std::size_t mutated = 0;
  for (double& g : genome) {
    if (rng.uniform() < p_mut) {
      g = mutated_gene(g, range, rng.uniform());
      ++mutated;
    }
  }
  return mutated;
}

void truncate(std::vector<Individual>& pool, std::size_t n) {
  std::sort(pool.begin(), pool.end(), fitter);
  if (pool.size() > n) pool.resize(n);
}

}  // namespace animat::ga
