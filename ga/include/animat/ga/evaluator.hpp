#pragma once
// How a batch of genomes gets scored. The GA hands the evaluator a whole generation and gets the
// results back in input order; it draws all its random numbers itself, so which evaluator ran the
// batch, on how many threads or processes, cannot change the run. A thread pool lives here; an
// evaluator that spreads the batch over processes (MPI) is its own target implementing the same
// interface, and the GA never includes it.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "animat/ga/problem.hpp"

namespace animat::ga {

class Evaluator {
 public:
  virtual ~Evaluator() = default;

  // One result per genome, results[i] for genomes[i]. A failing evaluation is a failed result
  // (evaluate_guarded), never an exception; an exception means the evaluator itself broke (a
  // lost worker) and ends the run.
  virtual std::vector<EvaluationResult> evaluate(const Problem& problem, std::span<const Genome> genomes) = 0;

  // Who evaluates, for the log: e.g. "2 threads", "2 threads × 8 lanes".
  virtual std::string description() const = 0;
};

// Evaluates on `threads` threads of this process through parallel_for; one thread when the
// problem is not thread_safe(). With `lanes` K > 1 each thread evaluates K genomes at a time
// (Problem::evaluate_lanes, through evaluate_guarded), a lane that frees up taking the batch's next
// genome from the queue the threads share; the results are the same for every K.
class ThreadPoolEvaluator final : public Evaluator {
 public:
  // threads ≥ 1 and lanes ≥ 1, else std::invalid_argument
  explicit ThreadPoolEvaluator(std::size_t threads, std::size_t lanes = 1);

  std::vector<EvaluationResult> evaluate(const Problem& problem, std::span<const Genome> genomes) override;
  std::string description() const override;
  std::size_t threads() const { return threads_; }
  std::size_t lanes() const { return lanes_; }

 private:
  std::size_t threads_;
  std::size_t lanes_;
};

}  // namespace animat::ga
