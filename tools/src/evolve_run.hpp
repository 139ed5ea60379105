#pragma once
// The batch runner behind `animat evolve`: R runs of the GA (seeds N, N+1, ...) on one of the
// stage problems (scenes/problem.hpp) sharing one evaluator, each run directory committed after
// every generation (log.jsonl, best.json and the checkpoint together), resumable after a kill,
// and stopped cleanly by SIGINT/SIGTERM/SIGHUP. Under an MPI launcher rank 0 runs this and the
// other ranks evaluate. The run directory layout and resume semantics: docs/evolution.md,
// "Batch jobs"; MPI: docs/cluster.md.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace animat::tools::evolve {

// The command line of `animat evolve` as the runner needs it. Optionals are the flags given.
struct JobOptions {
  std::optional<std::string> stage;
  std::string from, scene;
  std::vector<std::string> sets;
  std::optional<std::string> backend;  // "ode" or "reference"; unset: the stage's default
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
// Launched by mpirun/srun: ranks other than 0 serve evaluations and return 0.
int run_job(const JobOptions& options);

// The run directory's checkpoint file: the envelope around the GA's own checkpoint.
struct RunCheckpoint {
  std::string stage;
  std::string spec;  // scenes::StageSpec::to_bytes()
  std::string log;   // log.jsonl as committed with this checkpoint
  std::string ga;    // ga::GeneticAlgorithm::checkpoint()
};
std::string checkpoint_text(const RunCheckpoint& c);
// Throws UserError naming `file` for a truncated, corrupted or foreign checkpoint.
RunCheckpoint parse_checkpoint(const std::string& text, const std::filesystem::path& file);

}  // namespace animat::tools::evolve
