#pragma once
// What `animat evolve` and `animat table1` hand the batch runner (scenes/jobs.hpp) from the
// command-line layer: the evaluator (threads, or under an MPI launcher every rank), the progress
// display and the end-of-run pictures. docs/evolution.md, section 3; MPI: docs/cluster.md.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "animat/ga/evaluator.hpp"
#include "animat/scenes/jobs.hpp"

namespace animat::tools::evolve {

// Runs `job` evaluating on `threads` threads (under mpirun/srun: rank 0 runs it, every rank
// evaluates on `threads` threads, and ranks other than 0 return 0 when it ends), each taking
// `lanes` genomes at a time evaluated together (--lanes; the results do not depend on it). `render`: at the
// end of each run fitness.png, and best_strip.png for a stage with a body. Returns the runner's
// status (0, or 128 + signal); `worker` (if given) is set on the MPI ranks that only evaluated.
int run_job(const scenes::jobs::Job& job, std::size_t threads, std::size_t lanes, bool render, bool* worker = nullptr);

// What runs on the evaluator: one job (run_job), or several in turn (animat reproduce). `ranks`
// is the number of processes evaluating (1 without an MPI launcher).
using Body = std::function<int(ga::Evaluator& evaluator, const scenes::jobs::JobHooks& hooks, std::size_t ranks)>;
// run_job's evaluator, display and pictures around any body: under mpirun/srun `body` runs on rank
// 0 and every other rank evaluates until it ends (and returns 0 with `worker` set). `command`
// names the command in rank 0's error line.
int run_on_evaluator(const std::string& command, std::size_t threads, std::size_t lanes, bool render, const Body& body,
                     bool* worker = nullptr);

// The options of `animat evolve` (and of the Python module's animat.evolve), as given.
struct EvolveOptions {
  std::optional<std::string> stage;
  std::string from, scene;
  std::vector<std::string> sets;
  std::vector<std::string> settings;   // --setting NAME=VALUE: the stage's settings (StageSpec::stage_settings)
  std::optional<std::string> backend;  // "ode" or "reference"; unset: the stage's default
  std::optional<std::uint64_t> seed;
  std::size_t runs = 1;
  bool runs_given = false;
  scenes::jobs::GivenSettings given;
  std::size_t threads = 1;
  std::size_t lanes = 1;  // genomes a thread evaluates together (ga::ThreadPoolEvaluator)
  double max_steps = scenes::kDefaultMaxSteps;
  std::string out;
  bool resume = false;
  bool render = true;  // fitness.png and best_strip.png at the end of each run
};

// The job of those options run by run_job. Throws UserError for options that make no job.
int run_evolve(const EvolveOptions& o);

}  // namespace animat::tools::evolve
