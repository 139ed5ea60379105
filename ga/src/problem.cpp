#include "animat/ga/problem.hpp"

#include <cmath>
#include <exception>
#include <string>

namespace animat::ga {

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
  if (!r.failed && !std::isfinite(r.fitness)) {
    r.failed = true;
    r.failure_reason = "fitness is not finite (" + std::to_string(r.fitness) + ")";
  }
  if (r.failed && r.failure_reason.empty()) r.failure_reason = "failed without a reason";
  return r;
}

}  // namespace animat::ga
