#include "animat/ga/problem.hpp"

#include <cmath>
#include <exception>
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

std::vector<EvaluationResult> Problem::evaluate_lanes(std::span<const Genome> genomes) const {
  std::vector<EvaluationResult> out;
  out.reserve(genomes.size());
  for (const auto& g : genomes) out.push_back(evaluate(g));
  return out;
}

std::vector<EvaluationResult> evaluate_guarded(const Problem& problem, std::span<const Genome> genomes) {
  std::vector<EvaluationResult> out;
  if (genomes.size() > 1) {
    try {
      out = problem.evaluate_lanes(genomes);
    } catch (...) {
      out.clear();
    }
  }
  if (out.size() == genomes.size() && !genomes.empty()) {
    for (auto& r : out) r = checked(std::move(r));
    return out;
  }
  out.clear();
  for (const auto& g : genomes) out.push_back(evaluate_guarded(problem, g));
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
