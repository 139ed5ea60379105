#pragma once
// The sum of the genes: as cheap as a problem can be, and not constant, so ranks and truncation
// work. The GA benchmarks time the GA's own cost on it (bench_ga.cpp), the MPI benchmark the
// evaluator's (mpi/bench_mpi.cpp), which also sends a metric per result, as a stage does, and
// rebuilds the problem on each rank from its description (data: the dimension).
#include <optional>
#include <span>
#include <string>

#include "animat/ga/problem.hpp"

namespace animat::bench {

class SumProblem final : public ga::Problem {
 public:
  // with_metric: each result carries the metric "sum" (the fitness again).
  explicit SumProblem(std::size_t n, bool with_metric = false) : n_(n), with_metric_(with_metric) {}
  std::size_t dimension() const override { return n_; }
  ga::EvaluationResult evaluate(std::span<const double> x) const override {
    double s = 0.0;
    for (const double v : x) s += v;
    if (with_metric_) return {s, {{"sum", s}}, false, ""};
    return {s, {}, false, ""};
  }
  std::optional<ga::ProblemDescription> describe() const override {
    return ga::ProblemDescription{"bench.sum", std::to_string(n_)};
  }

 private:
  std::size_t n_;
  bool with_metric_;
};

}  // namespace animat::bench
