#pragma once
// The GA's operators as free functions, each drawing its random numbers from the stream it is
// given in a documented order (docs/evolution.md). The population they act on is sorted best
// first (fitter()), so a position is a rank.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "animat/ga/problem.hpp"
#include "animat/ga/random.hpp"

namespace animat::ga {

// A member of the population: its genes, its evaluation, and its id, the number of evaluations
// made before it in the run (so a smaller id is an older individual).
struct Individual {
  Genome genome;
  EvaluationResult result;  // result.fitness is the ranking fitness: the problem's worst for a failed one
  std::uint64_t id = 0;

  friend bool operator==(const Individual&, const Individual&) = default;
};

// The ranking order: higher fitness first; equal fitness, the older (smaller id) first, so ties
// are broken the same way on every run.
bool fitter(const Individual& a, const Individual& b);

// Linear ranking (Baker 1985) over a population of n ≥ 2 sorted best first: position k has rank
// i = n − 1 − k (the worst has rank 0) and probability
//   p_i = (2 − s) / n + 2 i (s − 1) / (n (n − 1)),
// which sums to 1. s ∈ [1, 2] is the selection pressure: the best is chosen s times as often as
// the average member, s = 1 is uniform, s = 2 gives the worst member no chance.
// Throws std::invalid_argument outside those ranges.
std::vector<double> rank_probabilities(std::size_t n, double pressure);

// Two distinct parents. The first by one uniform() over `probabilities`; the second by one more
// uniform() over the others, their probabilities renormalised (an individual never mates with
// itself; when no other member has a chance, as with two members at s = 2, the others are
// equally likely). Needs at least two members.
struct Couple {
  std::size_t first = 0;
  std::size_t second = 0;
};
Couple select_couple(std::span<const double> probabilities, Random& rng);

// The genes [begin, end) swapped between the two children of a two-point crossover.
struct CutPoints {
  std::size_t begin = 0;
  std::size_t end = 0;
};

// Two distinct cut points drawn uniformly among the n + 1 gene boundaries 0..n (n ≥ 1), as two
// uniform_int calls: a from n + 1 values, then b from the n others. Every unordered pair is
// equally likely; the segment between them is never empty.
CutPoints draw_cut_points(std::size_t n, Random& rng);

// Swaps genes [cut.begin, cut.end) of a and b (same size); the rest stays with its parent.
void two_point_crossover(std::span<double> a, std::span<double> b, CutPoints cut);

// The mutation of one gene: gene + range · (u − 0.5), u ∈ [0, 1) one uniform() draw, clipped to
// [kGeneMin, kGeneMax].
double mutated_gene(double gene, double range, double u);

// Per gene in order: one uniform(); when it is below p_mut, a second uniform() moves the gene
// (mutated_gene). Returns the number of genes mutated.
std::size_t mutate(std::span<double> genome, double p_mut, double range, Random& rng);

// (μ + λ) truncation: sorts the pool by fitter() and keeps its first n.
void truncate(std::vector<Individual>& pool, std::size_t n);

}  // namespace animat::ga
