#include "animat/ga/problem.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace animat::ga {

namespace {

// What every evaluator accepts as a result: a finite fitness, a reason for every failure.
EvaluationResult checked(EvaluationResult r) {
  if (!r.failed && !std::isfinite(r.fitness)) {
    r.failed = true;
    r.failure_reason = "fitness is not finite (" + std::to_string(r.fitness) + ")";
  }
  if (r.failed && r.failure_reason.empty()) r.failure_reason = "failed without a reason";
  return r;
}

}  // namespace

void Problem::evaluate_lanes(std::span<const Genome> genomes, std::size_t lanes, LaneQueue& queue) const {
  (void)lanes;
  while (const auto i = queue.next()) queue.put(*i, evaluate(genomes[*i]));
}

namespace {

// The queue a problem's evaluate_lanes sees: every result checked; which genomes it took and has
// not put yet, for the one-at-a-time fallback.
class CheckedQueue final : public LaneQueue {
 public:
  explicit CheckedQueue(LaneQueue& inner) : inner_(inner) {}
  std::optional<std::size_t> next() override {
    const auto i = inner_.next();
    if (i) open_.push_back(*i);
    return i;
  }
  void put(std::size_t index, EvaluationResult result) override {
    const auto it = std::find(open_.begin(), open_.end(), index);
    if (it == open_.end()) throw std::logic_error("evaluate_lanes: a result for a genome it did not take");
    open_.erase(it);
    inner_.put(index, checked(std::move(result)));
  }
  const std::vector<std::size_t>& open() const { return open_; }

 private:
  LaneQueue& inner_;
  std::vector<std::size_t> open_;
};

// The genomes of a span in order, their results into a vector.
class SpanQueue final : public LaneQueue {
 public:
  explicit SpanQueue(std::vector<EvaluationResult>& out) : out_(out) {}
  std::optional<std::size_t> next() override {
    if (next_ == out_.size()) return std::nullopt;
    return next_++;
  }
  void put(std::size_t index, EvaluationResult result) override { out_[index] = std::move(result); }

 private:
  std::vector<EvaluationResult>& out_;
  std::size_t next_ = 0;
};

}  // namespace

void evaluate_guarded(const Problem& problem, std::span<const Genome> genomes, std::size_t lanes, LaneQueue& queue) {
  CheckedQueue checked_queue(queue);
  try {
    problem.evaluate_lanes(genomes, lanes, checked_queue);
    if (checked_queue.open().empty()) return;
  } catch (...) {
  }
  for (const std::size_t i : checked_queue.open()) queue.put(i, evaluate_guarded(problem, genomes[i]));
  while (const auto i = queue.next()) queue.put(*i, evaluate_guarded(problem, genomes[*i]));
}

std::vector<EvaluationResult> evaluate_guarded(const Problem& problem, std::span<const Genome> genomes,
                                               std::size_t lanes) {
  std::vector<EvaluationResult> out(genomes.size());
  SpanQueue queue(out);
  evaluate_guarded(problem, genomes, lanes, queue);
  return out;
}

EvaluationResult evaluate_guarded(const Problem& problem, std::span<const double> genome) {
  EvaluationResult r;
  try {
    r = problem.evaluate(genome);
  } catch (const std::exception& e) {
    r = EvaluationResult{};
    r.failed = true;
    r.failure_reason = std::string("exception: ") + e.what();
    return r;
  } catch (...) {
    r = EvaluationResult{};
    r.failed = true;
    r.failure_reason = "exception of a type that is not std::exception";
    return r;
  }
  return checked(std::move(r));
}

}  // namespace animat::ga
