#include "animat/ga/evaluator.hpp"

#include <algorithm>
#include <stdexcept>

#include "animat/ga/parallel.hpp"

namespace animat::ga {

ThreadPoolEvaluator::ThreadPoolEvaluator(std::size_t threads, std::size_t lanes) : threads_(threads), lanes_(lanes) {
  if (threads == 0) throw std::invalid_argument("ThreadPoolEvaluator: threads must be at least 1");
  if (lanes == 0) throw std::invalid_argument("ThreadPoolEvaluator: lanes must be at least 1");
}

std::vector<EvaluationResult> ThreadPoolEvaluator::evaluate(const Problem& problem, std::span<const Genome> genomes) {
  std::vector<EvaluationResult> results(genomes.size());
  const std::size_t threads = problem.thread_safe() ? threads_ : 1;
  if (lanes_ == 1) {
    parallel_for(genomes.size(), threads, [&](std::size_t i) { results[i] = evaluate_guarded(problem, genomes[i]); });
    return results;
  }
  const std::size_t chunks = (genomes.size() + lanes_ - 1) / lanes_;
  parallel_for(chunks, threads, [&](std::size_t c) {
    const std::size_t first = c * lanes_;
    auto r = evaluate_guarded(problem, genomes.subspan(first, std::min(lanes_, genomes.size() - first)));
    std::move(r.begin(), r.end(), results.begin() + static_cast<std::ptrdiff_t>(first));
  });
  return results;
}

std::string ThreadPoolEvaluator::description() const {
  return std::to_string(threads_) + (threads_ == 1 ? " thread" : " threads") +
         (lanes_ == 1 ? "" : " × " + std::to_string(lanes_) + " lanes");
}

}  // namespace animat::ga
