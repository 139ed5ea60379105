#include "animat/ga/evaluator.hpp"

#include <stdexcept>

#include "animat/ga/parallel.hpp"

namespace animat::ga {

ThreadPoolEvaluator::ThreadPoolEvaluator(std::size_t threads) : threads_(threads) {
  if (threads == 0) throw std::invalid_argument("ThreadPoolEvaluator: threads must be at least 1");
}

std::vector<EvaluationResult> ThreadPoolEvaluator::evaluate(const Problem& problem, std::span<const Genome> genomes) {
  std::vector<EvaluationResult> results(genomes.size());
  const std::size_t threads = problem.thread_safe() ? threads_ : 1;
  parallel_for(genomes.size(), threads, [&](std::size_t i) { results[i] = evaluate_guarded(problem, genomes[i]); });
  return results;
}

std::string ThreadPoolEvaluator::description() const {
  return std::to_string(threads_) + (threads_ == 1 ? " thread" : " threads");
}

}  // namespace animat::ga
