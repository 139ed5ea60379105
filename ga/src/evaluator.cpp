#include "animat/ga/evaluator.hpp"

#include <algorithm>
#include <atomic>
#include <optional>
#include <utility>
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
  // One queue for every thread, each evaluating `lanes_` genomes at a time: a lane that frees up
  // takes the batch's next genome, whichever thread it is on.
  class SharedQueue final : public LaneQueue {
   public:
    explicit SharedQueue(std::vector<EvaluationResult>& out) : out_(out) {}
    std::optional<std::size_t> next() override {
      const std::size_t i = next_.fetch_add(1);
      if (i >= out_.size()) return std::nullopt;
      return i;
    }
    void put(std::size_t index, EvaluationResult result) override { out_[index] = std::move(result); }

   private:
    std::vector<EvaluationResult>& out_;
    std::atomic<std::size_t> next_{0};
  } queue(results);
  // A batch too small to fill every thread's lanes is shared out evenly instead.
  const std::size_t lanes = std::min(lanes_, (genomes.size() + threads - 1) / threads);
  parallel_for(std::min(threads, genomes.size()), threads,
               [&](std::size_t) { evaluate_guarded(problem, genomes, lanes, queue); });
  return results;
}

std::string ThreadPoolEvaluator::description() const {
  return std::to_string(threads_) + (threads_ == 1 ? " thread" : " threads") +
         (lanes_ == 1 ? "" : " × " + std::to_string(lanes_) + " lanes");
}

}  // namespace animat::ga
