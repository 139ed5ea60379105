#pragma once
// The batch runner behind `animat evolve`: R runs of the GA (seeds N, N+1, ...) sharing one
// evaluator, each run directory committed after every generation (log.jsonl, best.json and the
// checkpoint together), resumable after a kill, and stopped cleanly by SIGINT/SIGTERM/SIGHUP.
// The run directory layout and resume semantics: docs/evolution.md, "Batch jobs".
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "animat/ga/algorithm.hpp"
#include "animat/ga/evaluator.hpp"
#include "animat/ga/problem.hpp"

namespace animat::tools::evolve {

// The stages `--stage` accepts.
std::vector<std::string> stage_names();

// What a stage's problem is built from, as bytes that make_problem reads back (stored in every
// checkpoint, so a resumed run rebuilds exactly the problem it started with). Throws UserError
// for an unknown stage, a --from/--scene the stage does not take, or a bad --set.
std::string make_spec(const std::string& stage, const std::string& from, const std::string& scene,
                      const std::vector<std::string>& sets);
std::unique_ptr<ga::Problem> make_problem(const std::string& stage, const std::string& spec);

// The GA settings of a stage when the command line gives none.
ga::GaParameters stage_defaults(const std::string& stage);

// The one place that chooses who evaluates (threads now; MPI ranks later). The evaluator stops
// handing out evaluations once a stop signal has arrived (throws Interrupted).
std::unique_ptr<ga::Evaluator> make_evaluator(std::size_t threads);

// Thrown out of a generation abandoned because of a signal; the last checkpoint is intact.
struct Interrupted : std::runtime_error {
  explicit Interrupted(int signo);
  int signal;
};

// The command line of `animat evolve` as the runner needs it. Optionals are the flags given.
struct JobOptions {
  std::optional<std::string> stage;
  std::string from, scene;
  std::vector<std::string> sets;
  std::optional<std::uint64_t> seed;
  std::size_t runs = 1;
  std::optional<std::size_t> generations, population, children;
  std::optional<double> p_xover, p_mut, mutation_range;
  std::size_t threads = 1;
  std::filesystem::path out;
  bool resume = false;
  bool render = true;  // fitness.png and best_strip.png at the end of each run
};

// Runs (or resumes) the job; returns the exit status (0, or 128 + signal when interrupted).
// Bad input throws UserError; a checkpoint that cannot be resumed throws UserError naming it.
int run_job(const JobOptions& options);

// The run directory's checkpoint file: the envelope around the GA's own checkpoint.
struct RunCheckpoint {
  std::string stage;
  std::string spec;
  std::string log;  // log.jsonl as committed with this checkpoint
  std::string ga;   // ga::GeneticAlgorithm::checkpoint()
};
std::string checkpoint_text(const RunCheckpoint& c);
// Throws UserError naming `file` for a truncated, corrupted or foreign checkpoint.
RunCheckpoint parse_checkpoint(const std::string& text, const std::filesystem::path& file);

}  // namespace animat::tools::evolve
