#pragma once
// What the GA optimises (the pagmo-style split: the problem knows the fitness, the algorithm knows
// only genomes and numbers). Fitness functions live with the scenes, never in ga/.
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace animat::ga {

// Genes are real numbers in [0, 1] (Ijspeert, Hallam & Willshaw 1998, section 4.2: "a real
// number encoding"); each problem maps them linearly onto its own parameter ranges.
inline constexpr double kGeneMin = 0.0;
inline constexpr double kGeneMax = 1.0;

using Genome = std::vector<double>;

// The fitness a problem gives a failed evaluation unless it declares its own floor
// (Problem::worst_fitness). Finite, so sums and means of a population stay finite; −1e300 rather
// than the lowest double so that even a million of them add up without overflowing.
inline constexpr double kDefaultWorstFitness = -1.0e300;

struct EvaluationResult {
  double fitness = 0.0;                                 // higher is better
  std::vector<std::pair<std::string, double>> metrics;  // named quantities behind the fitness, in the problem's order
  bool failed = false;         // the evaluation could not score (build error, diverged run, exception)
  std::string failure_reason;  // why, for the log; empty unless failed

  friend bool operator==(const EvaluationResult&, const EvaluationResult&) = default;
};

// The plain data a remote worker (another process, another machine) needs to rebuild a problem:
// a kind naming the factory, and bytes that factory understands (for a scene problem: scene text,
// overrides, gene list, stage). The GA never reads it.
struct ProblemDescription {
  std::string kind;
  std::string data;
};

// Where a problem evaluating in lanes (Problem::evaluate_lanes) takes its genomes one at a time and
// puts their results: the evaluator's work queue.
class LaneQueue {
 public:
  virtual ~LaneQueue() = default;
  virtual std::optional<std::size_t> next() = 0;  // the index of the next genome, nullopt: none left
  virtual void put(std::size_t index, EvaluationResult result) = 0;
};

class Problem {
 public:
  virtual ~Problem() = default;

  // Number of genes of a genome.
  virtual std::size_t dimension() const = 0;

  // Scores one genome (dimension() genes, each in [kGeneMin, kGeneMax]). Must be a pure function
  // of the genome: no random numbers, no state carried between calls, so the result is the same
  // on any thread, in any order, in any process. May throw; evaluate_guarded turns that into a
  // failed result.
  virtual EvaluationResult evaluate(std::span<const double> genome) const = 0;

  // Scores genomes together in `lanes` lanes (SIMD lanes: a problem that steps several
  // evaluations in one vector kernel): a free lane takes the next genome from the queue
  // (queue.next(), an index into genomes) until it is empty, and every result goes to queue.put.
  // Each result must be bit for bit the one evaluate(genomes[i]) gives alone, whatever the other
  // lanes hold, so how a batch is spread over lanes cannot change a run. May throw; the guarded
  // form below then scores the genomes claimed and not put, and the rest, one at a time.
  // Default: each genome taken evaluated alone, one after the other.
  virtual void evaluate_lanes(std::span<const Genome> genomes, std::size_t lanes, LaneQueue& queue) const;

  // Whether evaluate may run on several threads at once. An evaluator evaluates a problem that
  // says no one genome at a time.
  virtual bool thread_safe() const { return true; }

  // The fitness given to failed evaluations: the worst the problem can score (for the paper's
  // fitnesses, products of non-negative factors, 0). Must be finite.
  virtual double worst_fitness() const { return kDefaultWorstFitness; }

  // The problem as plain data, for evaluators that rebuild it elsewhere; nullopt when it cannot be
  // sent (a problem that lives only in this process, such as a test function).
  virtual std::optional<ProblemDescription> describe() const { return std::nullopt; }
};

// Rebuilds a problem from ProblemDescription::data; registered by kind with the remote evaluator.
using ProblemFactory = std::function<std::unique_ptr<Problem>(const std::string& data)>;

// problem.evaluate(genome) with every way an evaluation can fail turned into a failed result:
// an exception (its what() as the reason), a non-finite fitness, a failed result without a
// reason. Never throws for a failing evaluation, so one bad genome never ends a run. Every
// evaluator calls this, on whichever thread or process it runs.
EvaluationResult evaluate_guarded(const Problem& problem, std::span<const double> genome);
// The same for genomes evaluated in lanes (Problem::evaluate_lanes on `queue`): every result
// checked as above before it is put; if evaluate_lanes throws, the genomes it took and did not put,
// and then the rest of the queue, are evaluated one at a time with evaluate_guarded, so a failing
// genome gets the failed result it gets alone. Never throws for a failing evaluation.
void evaluate_guarded(const Problem& problem, std::span<const Genome> genomes, std::size_t lanes, LaneQueue& queue);
// All of `genomes`, in that order, through the above: results[i] for genomes[i].
std::vector<EvaluationResult> evaluate_guarded(const Problem& problem, std::span<const Genome> genomes,
                                               std::size_t lanes);

}  // namespace animat::ga
