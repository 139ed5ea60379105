#pragma once
// Small problems for the GA's tests and benchmark: standard library and animat_ga only.
#include <atomic>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "animat/ga/problem.hpp"

namespace animat::ga::test_problems {

// −Σ (x_k − c_k)², the sphere with its optimum 0 at c_k = 0.2 + 0.6 k / (n − 1), away from the
// bounds and different for every gene. Metrics: the distance to the optimum.
class SphereProblem : public Problem {
 public:
  explicit SphereProblem(std::size_t n) : n_(n) {}
  std::size_t dimension() const override { return n_; }
  double centre(std::size_t k) const {
    return n_ == 1 ? 0.5 : 0.2 + 0.6 * static_cast<double>(k) / static_cast<double>(n_ - 1);
  }
  EvaluationResult evaluate(std::span<const double> x) const override {
    double s = 0.0;
    for (std::size_t k = 0; k < n_; ++k) s += (x[k] - centre(k)) * (x[k] - centre(k));
    return {-s, {{"distance", std::sqrt(s)}}, false, ""};
  }
  double worst_fitness() const override { return -static_cast<double>(n_); }

 private:
  std::size_t n_;
};

// The Rastrigin function on x ∈ [−5.12, 5.12]^n, genes mapped linearly (x = 10.24 g − 5.12):
// fitness −(10 n + Σ (x_k² − 10 cos 2π x_k)), optimum 0 at g = 0.5, with a local optimum at
// every integer x.
class RastriginProblem : public Problem {
 public:
  explicit RastriginProblem(std::size_t n) : n_(n) {}
  std::size_t dimension() const override { return n_; }
  EvaluationResult evaluate(std::span<const double> g) const override {
    double s = 10.0 * static_cast<double>(n_);
    for (std::size_t k = 0; k < n_; ++k) {
      const double x = 10.24 * g[k] - 5.12;
      s += x * x - 10.0 * std::cos(2.0 * std::numbers::pi * x);
    }
    return {-s, {}, false, ""};
  }
  double worst_fitness() const override { return -100.0 * static_cast<double>(n_); }

 private:
  std::size_t n_;
};

// The sphere, except that a genome whose first gene is below `threshold` throws, one whose
// second gene is below it returns NaN, and one whose third is below it reports a failure.
class FaultyProblem : public SphereProblem {
 public:
  explicit FaultyProblem(double threshold) : SphereProblem(4), threshold_(threshold) {}
  EvaluationResult evaluate(std::span<const double> x) const override {
    if (x[0] < threshold_) throw std::runtime_error("first gene " + std::to_string(x[0]) + " too small");
    if (x[1] < threshold_) return {std::nan(""), {}, false, ""};
    if (x[2] < threshold_) return {0.5, {{"partial", 1.0}}, true, "run diverged"};
    return SphereProblem::evaluate(x);
  }

 private:
  double threshold_;
};

// The sphere, declared unsafe to evaluate concurrently; counts how many evaluations ever overlapped.
class SerialOnlyProblem : public SphereProblem {
 public:
  SerialOnlyProblem() : SphereProblem(3) {}
  bool thread_safe() const override { return false; }
  EvaluationResult evaluate(std::span<const double> x) const override {
    const int now = ++in_flight_;
    int seen = max_in_flight_.load();
    while (now > seen && !max_in_flight_.compare_exchange_weak(seen, now)) {
    }
    EvaluationResult r = SphereProblem::evaluate(x);
    --in_flight_;
    return r;
  }
  int max_in_flight() const { return max_in_flight_.load(); }

 private:
  mutable std::atomic<int> in_flight_{0};
  mutable std::atomic<int> max_in_flight_{0};
};

}  // namespace animat::ga::test_problems
