#include "animat/ga/algorithm.hpp"
#include "animat/ga/number_text.hpp"

#include <cmath>
#include <utility>

namespace animat::ga {
namespace {

constexpr std::size_t kMaxPopulation = 1000000;
constexpr std::size_t kMaxChildren = 1000000;
constexpr std::size_t kMaxGenerations = 1000000;
// Beyond 2 a mutation's step already spans the whole gene range; more would only pile genes on
// the bounds.
constexpr double kMaxMutationRange = 2.0;

[[noreturn]] void bad(const char* name, const std::string& value, const char* range) {
  throw GaError(std::string("GA parameter ") + name + " = " + value + ": must be in " + range);
}

void check_count(const char* name, std::size_t v, std::size_t lo, std::size_t hi, const char* range) {
  if (v < lo || v > hi) bad(name, std::to_string(v), range);
}

void check_real(const char* name, double v, double lo, double hi, const char* range) {
  if (!(v >= lo && v <= hi)) bad(name, exact_text(v), range);
}

// A failure reason kept to its first kMaxFailureReasonBytes bytes, cut before a UTF-8
// continuation byte so that it stays text.
void cut_reason(std::string& reason) {
  if (reason.size() <= kMaxFailureReasonBytes) return;
  std::size_t n = kMaxFailureReasonBytes;
  while (n > 0 && (static_cast<unsigned char>(reason[n]) & 0xC0) == 0x80) --n;
  reason.resize(n);
}

}  // namespace

void validate(const GaParameters& p) {
  check_count("population", p.population, 2, kMaxPopulation, "[2, 1000000]");
  check_count("children", p.children, 1, kMaxChildren, "[1, 1000000]");
  check_real("p_xover", p.p_xover, 0.0, 1.0, "[0, 1]");
  check_real("p_mut", p.p_mut, 0.0, 1.0, "[0, 1]");
  check_real("mutation_range", p.mutation_range, 0.0, kMaxMutationRange, "[0, 2]");
  check_count("generations", p.generations, 1, kMaxGenerations, "[1, 1000000]");
  check_real("selection_pressure", p.selection_pressure, 1.0, 2.0, "[1, 2]");
}

GeneticAlgorithm::GeneticAlgorithm(const GaParameters& params) : params_(params), rng_(params.seed) {
  validate(params_);
}

void GeneticAlgorithm::set_generations(std::size_t generations) {
  GaParameters p = params_;
  p.generations = generations;
  validate(p);
  if (generations < generation_)
    throw GaError("GA parameter generations = " + std::to_string(generations) + ": the run is already at generation " +
                  std::to_string(generation_));
  params_ = p;
}

const Individual& GeneticAlgorithm::best() const {
  if (population_.empty()) throw GaError("GA: no population yet (call init first)");
  return population_.front();
}

void GeneticAlgorithm::check_problem(const Problem& problem) const {
  if (problem.dimension() != dimension_)
    throw GaError("GA: the problem has " + std::to_string(problem.dimension()) + " genes, the population " +
                  std::to_string(dimension_));
}

std::vector<Individual> GeneticAlgorithm::evaluate(const Problem& problem, Evaluator& evaluator,
                                                   std::vector<Genome> genomes, std::size_t& failures) {
  const double worst = problem.worst_fitness();
  if (!std::isfinite(worst))
    throw GaError("GA: the problem's worst_fitness() is " + exact_text(worst) + ", not finite");
  std::vector<EvaluationResult> results = evaluator.evaluate(problem, genomes);
  if (results.size() != genomes.size())
    throw GaError("GA: evaluator '" + evaluator.description() + "' returned " + std::to_string(results.size()) +
                  " results for " + std::to_string(genomes.size()) + " genomes");
  std::vector<Individual> out(genomes.size());
  failures = 0;
  for (std::size_t i = 0; i < genomes.size(); ++i) {
    EvaluationResult& r = results[i];
    // The same rules as evaluate_guarded, again here, so an evaluator that skipped them cannot
    // put a NaN into the ranking.
    if (!r.failed && !std::isfinite(r.fitness)) {
      r.failed = true;
      r.failure_reason = "fitness is not finite (" + exact_text(r.fitness) + ")";
    }
    if (r.metrics.size() > kMaxMetrics) {
      r.failed = true;
      r.failure_reason = "the problem gave " + std::to_string(r.metrics.size()) + " metrics; a result holds at most " +
                         std::to_string(kMaxMetrics);
      r.metrics.clear();
    }
    for (const auto& m : r.metrics)
      if (m.first.size() > kMaxMetricNameBytes) {
        r.failed = true;
        r.failure_reason = "the problem named a metric in " + std::to_string(m.first.size()) +
                           " bytes; a metric name has at most " + std::to_string(kMaxMetricNameBytes);
        r.metrics.clear();
        break;
      }
    if (r.failed) {
      if (r.failure_reason.empty()) r.failure_reason = "failed without a reason";
      cut_reason(r.failure_reason);
      r.fitness = worst;
      ++failures;
    }
    out[i].genome = std::move(genomes[i]);
    out[i].result = std::move(r);
    out[i].id = evaluations_ + i;
  }
  return out;
}

GenerationStats GeneticAlgorithm::finish_generation(std::size_t evaluations, std::size_t failures) const {
  GenerationStats s;
  s.generation = generation_;
  s.best_fitness = population_.front().result.fitness;
  s.worst_fitness = population_.back().result.fitness;
  double sum = 0.0;
  for (const auto& m : population_) sum += m.result.fitness;
  s.mean_fitness = sum / static_cast<double>(population_.size());
  s.evaluations = evaluations;
  s.total_evaluations = evaluations_;
  s.failures = failures;
  return s;
}

GenerationStats GeneticAlgorithm::init(const Problem& problem, Evaluator& evaluator) {
  if (initialised_) throw GaError("GA: init called twice");
  const std::size_t n = problem.dimension();
  if (n == 0) throw GaError("GA: the problem has no genes (dimension 0)");
  if (n > kMaxDimension)
    throw GaError("GA: the problem has " + std::to_string(n) + " genes; a genome has at most " +
                  std::to_string(kMaxDimension));
  // Drawn on a copy of the stream, committed with the population: if the evaluator throws, the
  // GA is left as it was and the call can be repeated with the same result.
  Random rng = rng_;
  std::vector<Genome> genomes(params_.population, Genome(n));
  for (auto& g : genomes)
    for (double& x : g) x = rng.uniform();
  std::size_t failures = 0;
  std::vector<Individual> population = evaluate(problem, evaluator, std::move(genomes), failures);
  truncate(population, params_.population);
  population_ = std::move(population);
  rng_ = rng;
  dimension_ = n;
  evaluations_ = params_.population;
  initialised_ = true;
  generation_ = 0;
  return finish_generation(params_.population, failures);
}

GenerationStats GeneticAlgorithm::step_generation(const Problem& problem, Evaluator& evaluator) {
  if (!initialised_) throw GaError("GA: step_generation before init");
  if (finished()) throw GaError("GA: all " + std::to_string(params_.generations) + " generations are done");
  check_problem(problem);

  // Every random number of the generation, in a fixed order, before anything is evaluated; on a
  // copy of the stream, committed with the new population, so that an evaluator that throws
  // leaves the GA as it was.
  Random rng = rng_;
  const std::vector<double> probabilities = rank_probabilities(population_.size(), params_.selection_pressure);
  std::vector<Genome> children;
  children.reserve(params_.children + 1);
  while (children.size() < params_.children) {
    const Couple c = select_couple(probabilities, rng);
    Genome a = population_[c.first].genome;
    Genome b = population_[c.second].genome;
    if (rng.uniform() < params_.p_xover) two_point_crossover(a, b, draw_cut_points(dimension_, rng));
    mutate(a, params_.p_mut, params_.mutation_range, rng);
    children.push_back(std::move(a));
    // An odd number of children: the last couple's second child is not made (nor mutated).
    if (children.size() < params_.children) {
      mutate(b, params_.p_mut, params_.mutation_range, rng);
      children.push_back(std::move(b));
    }
  }

  std::size_t failures = 0;
  std::vector<Individual> born = evaluate(problem, evaluator, std::move(children), failures);
  std::vector<Individual> pool = population_;
  pool.reserve(pool.size() + born.size());
  for (auto& b : born) pool.push_back(std::move(b));
  truncate(pool, params_.population);
  population_ = std::move(pool);
  rng_ = rng;
  evaluations_ += params_.children;
  ++generation_;
  return finish_generation(params_.children, failures);
}

void GeneticAlgorithm::run(
    const Problem& problem, Evaluator& evaluator,
    const std::function<void(const GeneticAlgorithm&, const GenerationStats&)>& after_generation) {
  if (!initialised_) {
    const GenerationStats s = init(problem, evaluator);
    if (after_generation) after_generation(*this, s);
  }
  while (!finished()) {
    const GenerationStats s = step_generation(problem, evaluator);
    if (after_generation) after_generation(*this, s);
  }
}

}  // namespace animat::ga
