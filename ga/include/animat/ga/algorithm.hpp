#pragma once
// The real-coded GA of Ijspeert, Hallam & Willshaw (1998), section 4.2 ("Genetic Algorithm"):
// a random initial population in [0, 1]; each generation a fixed number of children from couples
// of parents chosen by rank, two-point crossover or copying, per-gene mutation; the children
// pooled with the population and the worst discarded. Formulas, defaults and the order of the
// random draws: docs/evolution.md.
//
// The GA is steppable (init, then step_generation until finished) so its caller can checkpoint
// after every generation; checkpoint() is its whole state, and a GA rebuilt by from_checkpoint
// continues exactly as the uninterrupted one would have.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "animat/ga/evaluator.hpp"
#include "animat/ga/operators.hpp"
#include "animat/ga/problem.hpp"
#include "animat/ga/random.hpp"

namespace animat::ga {

// A parameter out of range, a GA used out of order, an evaluator that broke its contract.
class GaError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A checkpoint that cannot be resumed from: truncated, corrupted, another format or version, or
// inconsistent. The message says which, and where.
class CheckpointError : public GaError {
 public:
  using GaError::GaError;
};

// Defaults: docs/evolution.md says where each comes from ([P]: the paper's digits are illegible
// in the text and the value is the likeliest reading; [I]: our choice).
struct GaParameters {
  std::size_t population = 100;     // μ, members kept each generation, [2, 10^6]; [P] section 3.1
  std::size_t children = 100;       // λ, children made each generation, [1, 10^6]; [I] λ = μ
  double p_xover = 0.5;             // probability a couple is crossed rather than copied, [0, 1]; [P] section 4.2
  double p_mut = 0.1;               // probability each gene of a child mutates, [0, 1]; [I]
  double mutation_range = 0.1;      // Mut_Range: a mutation adds range · U[−0.5, 0.5), [0, 2]; [I]
  std::size_t generations = 100;    // generations after the initial population, [1, 10^6]; [P] section 3.1
  double selection_pressure = 1.5;  // s of the linear ranking, [1, 2]; [I]
  std::uint64_t seed = 1;           // any value; the whole run follows from it

  friend bool operator==(const GaParameters&, const GaParameters&) = default;
};

// Throws GaError naming the first parameter out of range, its value and the allowed range.
void validate(const GaParameters& params);

// The most genes a genome may have (a problem of more is refused by init and by a checkpoint).
inline constexpr std::size_t kMaxDimension = 1000000;
// What one member's result may hold, so that a checkpoint's size follows from its population and
// dimension alone (checkpoint_size_bound): a failure reason is kept to its first
// kMaxFailureReasonBytes bytes, and a result of more than kMaxMetrics metrics, or with a metric
// name longer than kMaxMetricNameBytes, is a failed one (the problem broke its contract). The
// paper's stages report at most a dozen metrics, each named in under 32 bytes.
inline constexpr std::size_t kMaxMetrics = 256;
inline constexpr std::size_t kMaxMetricNameBytes = 64;
inline constexpr std::size_t kMaxFailureReasonBytes = 1024;

// The most bytes checkpoint() writes for a GA of these parameters and genome dimension.
std::uint64_t checkpoint_size_bound(const GaParameters& params, std::size_t dimension);
// A checkpoint's parameter and dimension lines (ahead of the members) fit in its first
// kCheckpointHeadBytes bytes.
inline constexpr std::size_t kCheckpointHeadBytes = 4096;
// The bound above for the checkpoint text that starts with `head` (its first kCheckpointHeadBytes
// bytes, or all of it if shorter), read from its own parameter and dimension lines. Throws
// CheckpointError when `head` is not the start of a checkpoint whose parameters are in range.
std::uint64_t checkpoint_size_bound(std::string_view head);

// One generation's line of the run's log. Fitness figures are over the population after the
// generation's truncation (failed members count at the problem's worst fitness).
struct GenerationStats {
  std::size_t generation = 0;  // 0 = the initial population
  double best_fitness = 0.0;
  double mean_fitness = 0.0;
  double worst_fitness = 0.0;
  std::size_t evaluations = 0;          // made in this generation
  std::uint64_t total_evaluations = 0;  // made in the run so far
  std::size_t failures = 0;             // of this generation's evaluations, how many failed

  friend bool operator==(const GenerationStats&, const GenerationStats&) = default;
};

class GeneticAlgorithm {
 public:
  explicit GeneticAlgorithm(const GaParameters& params);  // validates

  // Draws and evaluates the random initial population: generation 0. Once only.
  GenerationStats init(const Problem& problem, Evaluator& evaluator);

  // One generation: children made (every random number drawn here, before any evaluation),
  // evaluated as one batch, pooled and truncated. Needs init (or a checkpoint) first and a
  // problem of the same dimension; throws GaError when finished().
  // init and step_generation change nothing when they throw (an evaluator that lost a worker):
  // repeating the call, or resuming from the last checkpoint, gives the same run.
  GenerationStats step_generation(const Problem& problem, Evaluator& evaluator);

  // init if needed, then step_generation until finished(), calling after_generation after each
  // (including generation 0), e.g. to log and checkpoint.
  void run(const Problem& problem, Evaluator& evaluator,
           const std::function<void(const GeneticAlgorithm&, const GenerationStats&)>& after_generation = {});

  // Changes the number of generations of a run, e.g. to continue a finished one from its
  // checkpoint. Nothing else depends on it: a run extended from G to G' generations is the run
  // made with G' from the start. Throws GaError outside [max(1, generation()), 10^6].
  void set_generations(std::size_t generations);

  bool initialised() const { return initialised_; }
  bool finished() const { return initialised_ && generation_ >= params_.generations; }
  std::size_t generation() const { return generation_; }
  std::uint64_t evaluations() const { return evaluations_; }
  const GaParameters& parameters() const { return params_; }
  const Random& random() const { return rng_; }
  std::size_t dimension() const { return dimension_; }

  // Best first. Empty before init.
  const std::vector<Individual>& population() const { return population_; }
  const Individual& best() const;

  // The whole state as text (docs/evolution.md, "Checkpoint format"): parameters, generator
  // state, generation, evaluation count, every member with genes, fitness, metrics and failure.
  // Exact: doubles in the shortest form that reads back to the same bits. Ends with a line
  // holding the byte count and a checksum of everything before it.
  std::string checkpoint() const;

  // The GA a checkpoint() text describes. Throws CheckpointError for a truncated or corrupted
  // text, another format or version, or values out of range, naming what is wrong and the line.
  static GeneticAlgorithm from_checkpoint(std::string_view text);

  friend bool operator==(const GeneticAlgorithm&, const GeneticAlgorithm&) = default;

 private:
  GenerationStats finish_generation(std::size_t evaluations, std::size_t failures) const;
  std::vector<Individual> evaluate(const Problem& problem, Evaluator& evaluator, std::vector<Genome> genomes,
                                   std::size_t& failures);
  void check_problem(const Problem& problem) const;

  GaParameters params_;
  Random rng_;
  bool initialised_ = false;
  std::size_t dimension_ = 0;
  std::size_t generation_ = 0;
  std::uint64_t evaluations_ = 0;
  std::vector<Individual> population_;
};

}  // namespace animat::ga
