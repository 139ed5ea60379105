#pragma once
// The one batch runner behind `animat evolve` and `animat table1`: R runs of the GA on stage
// problems (problem.hpp) sharing one evaluator, each run in DIR/run_<seed>/ committed after every
// generation (log.jsonl, best.json and the checkpoint envelope together), resumable after a kill,
// and stopped by the interrupt module's signals within one simulation step. The job directory is
// locked for the job's lifetime; no earlier result is overwritten unless the job resumes it.
// The commands hand in what lives above scenes (the evaluator, e.g. the MPI one; the end-of-run
// pictures) and print what it reports. Layout, envelope and resume rules: docs/evolution.md,
// section 3.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "animat/ga/algorithm.hpp"
#include "animat/ga/evaluator.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::scenes::jobs {

// A job that cannot start or resume: bad settings, a directory that holds an earlier result, a
// checkpoint that cannot be resumed. what() names the file or flag and what to do.
struct JobError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The seeds of `runs` runs from `first` on: first, first + 1, ...; JobError naming --seed and its
// allowed range when the last would pass 2^64 − 1.
std::vector<std::uint64_t> run_seeds(std::uint64_t first, std::size_t runs);

// The seeds of the run directories of `out` (run_<seed>/, the seed in decimal without leading
// zeros) that hold a regular file `file`, ascending.
std::vector<std::uint64_t> run_directories(const std::filesystem::path& out, const std::string& file);

// A run of the job: its seed names its directory, run_<seed>/.
struct RunPlan {
  std::uint64_t seed = 0;
  // What a fresh run starts from. Without it the run must have a checkpoint to resume.
  struct Fresh {
    StageSpec spec;
    ga::GaParameters parameters;  // its seed is the run's
  };
  std::optional<Fresh> fresh;
};

// Settings given by the user that a resumed run must share with its checkpoint (nullopt: not
// given, the checkpoint's count). A resumed run given a fresh spec must have been made with it.
struct GivenSettings {
  std::optional<std::size_t> population, children;
  std::optional<double> p_xover, p_mut, mutation_range;
  // A resumed run goes on to this many generations: the run made with them from the start.
  std::optional<std::size_t> generations;
  bool generations_never_shorten = false;  // a run already beyond `generations` keeps its own
};

struct Job {
  std::string command = "evolve";        // names the command in messages
  std::string name;                      // the job within a larger one (a campaign's node), for progress; "" alone
  std::string out_flag = "--out";        // the flag that gave `out`, for messages
  std::string resume_hint = "--resume";  // how the user continues an interrupted job, for messages
  std::string spec_flags = "--stage, --from, --scene, --set, --setting";  // the flags that make the spec, for messages
  std::filesystem::path out;
  std::vector<RunPlan> runs;  // empty with `resume`: every run_<seed>/ of `out` with a checkpoint
  bool resume = false;        // continue runs from their checkpoints
  GivenSettings given;
  double max_steps = kDefaultMaxSteps;  // bound on the steps of one evaluation's runs (--max-steps)
};

// One committed generation, for the command's progress display.
struct GenerationReport {
  std::string job;                  // Job::name
  std::string run;                  // "run_<seed>"
  std::size_t index = 0, runs = 0;  // this run's position in the job (0-based) and the job's runs
  std::uint64_t seed = 0;
  ga::GenerationStats stats;
  std::size_t generations = 0;     // of the run
  double evaluations_per_s = 0.0;  // of the job so far, this invocation
  double seconds_left = 0.0;       // estimate for the whole job; NaN when unknown
};

// A run whose last generation is committed (now, or before this invocation).
struct FinishedRun {
  std::string run;  // "run_<seed>", in a named job "<name>/run_<seed>"
  std::filesystem::path dir;
  GenomeFile best;
  bool earlier = false;  // finished before this invocation
};

struct JobHooks {
  std::function<void(const std::string&)> say;              // one message line, without newline
  std::function<void(const GenerationReport&)> generation;  // after each committed generation
  std::function<void(const FinishedRun&)> finished;         // e.g. the end-of-run pictures
};

// Runs (or resumes) the job on `evaluator` until every run is finished or a signal of the
// interrupt module arrives. Returns 0, or interrupt_exit_status(signal) after saying one line:
// the generation under way is abandoned (its evaluations stop at their next step and are not
// committed), every run keeps its last committed generation, and a resume continues exactly.
// Throws JobError (or SceneError for a bad spec) before any run directory is created or any
// earlier file is touched; a job directory created for a refused job is removed again.
int run_job(const Job& job, ga::Evaluator& evaluator, const JobHooks& hooks);

// ---- the checkpoint envelope of a run directory -------------------------------------------------

// DIR/run_<seed>/checkpoint: the GA's own checkpoint and the stage spec, and of log.jsonl only its
// length and a checksum, so a commit costs what one generation's state costs.
struct RunCheckpoint {
  std::string stage;
  std::string spec;                // StageSpec::to_bytes()
  std::uint64_t log_bytes = 0;     // log.jsonl's length when this checkpoint was committed
  std::uint64_t log_checksum = 0;  // FNV-1a 64 of those bytes
  std::string ga;                  // ga::GeneticAlgorithm::checkpoint()

  friend bool operator==(const RunCheckpoint&, const RunCheckpoint&) = default;
};
std::string checkpoint_text(const RunCheckpoint& c);
// Throws JobError naming `file` for a truncated, corrupted, foreign or older-format envelope.
// Every byte count is checked against the text before it is used.
RunCheckpoint parse_checkpoint(std::string_view text, const std::filesystem::path& file);
// The most bytes the envelope `file` may hold, from its own start: its spec section's count (at
// most kMaxStageSpecBytes) and the GA's population and dimension lines
// (ga::checkpoint_size_bound), read first within a few KiB. Throws JobError naming the file when
// that start is not an envelope's or its counts are beyond what a job writes.
std::uint64_t checkpoint_size_bound(const std::filesystem::path& file);
// parse_checkpoint of `file`, read within checkpoint_size_bound: a larger file is refused with a
// message naming the file and the bound. Throws JobError.
RunCheckpoint read_checkpoint(const std::filesystem::path& file);

}  // namespace animat::scenes::jobs
