// The batch runner (jobs.hpp): plan and check every run, lock the job directory, then the
// generations of all runs in turn, each committed with its log line, best.json and checkpoint.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "animat/scenes/interrupt.hpp"
#include "animat/scenes/jobs.hpp"
#include "animat/scenes/output.hpp"
#include "animat/ga/hash.hpp"
#include "animat/scenes/io/read_file.hpp"

namespace animat::scenes::jobs {
namespace fs = std::filesystem;
using ga::fnv1a64;
using ga::hex64;

namespace {
// A file named by a flag, read whole within `max_bytes`; its errors name the flag and the file.
std::string read_input(const fs::path& file, const std::string& flag, std::uintmax_t max_bytes, std::string_view what) {
  try {
    return io::read_file(file, max_bytes, what);
  } catch (const io::ReadError& e) {
    throw JobError(flag.empty() ? std::string(e.what()) : flag + ": " + e.what());
  }
}
}  // namespace

std::vector<std::uint64_t> run_seeds(std::uint64_t first, std::size_t runs) {
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  if (runs == 0) throw JobError("--runs must be at least 1");
  if (first > kMax - (runs - 1))
    throw JobError("--seed " + std::to_string(first) + " with " + std::to_string(runs) + " runs: run seeds " +
                   "--seed .. --seed + " + std::to_string(runs - 1) + " must stay within 0 .. 2^64 - 1, so --seed " +
                   "must be at most 2^64 - " + std::to_string(runs) + " (" + std::to_string(kMax - (runs - 1)) + ")");
  std::vector<std::uint64_t> seeds(runs);
  for (std::size_t k = 0; k < runs; ++k) seeds[k] = first + k;
  return seeds;
}

std::vector<std::uint64_t> run_directories(const fs::path& out, const std::string& file) {
  std::vector<std::uint64_t> seeds;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("run_", 0) != 0 || n.size() == 4 || (n.size() > 5 && n[4] == '0')) continue;
    std::uint64_t seed = 0;
    const auto r = std::from_chars(n.data() + 4, n.data() + n.size(), seed);
    // Any kind of entry: a FIFO or a directory as best.json is then refused by its reader, naming it,
    // rather than the run passed over in silence.
    if (r.ec == std::errc() && r.ptr == n.data() + n.size() && fs::exists(fs::symlink_status(e.path() / file, ec)))
      seeds.push_back(seed);
  }
  std::sort(seeds.begin(), seeds.end());
  return seeds;
}

namespace {

// One line of log.jsonl is a few hundred bytes; a checkpoint vouching for more per generation is
// not one this runner wrote.
constexpr std::uint64_t kMaxLogLineBytes = 4096;

// The files a run directory gets; any of them is an earlier result.
constexpr const char* kRunFiles[] = {"log.jsonl", "best.json", "checkpoint", "fitness.png", "best_strip.png"};

struct Run {
  std::uint64_t seed = 0;
  std::string name;
  std::string label;  // name, or "<job>/<name>" in a named job: what the messages call the run
  fs::path dir;
  StageSpec spec;
  std::string spec_bytes;
  std::vector<GeneSpec> genes;
  std::shared_ptr<const ga::Problem> problem;
  std::optional<ga::GeneticAlgorithm> ga;
  std::string log;
  bool was_finished = false;
  bool resumed = false;
  bool log_cut = false;  // log.jsonl on disk is ahead of the checkpoint: rewritten at once
  bool create_dir = false;
};

std::string run_name(std::uint64_t seed) { return "run_" + std::to_string(seed); }

std::string log_line(const ga::GenerationStats& s, double wall_s, const std::string& evaluator) {
  nlohmann::ordered_json j;
  j["generation"] = s.generation;
  j["best_fitness"] = s.best_fitness;
  j["mean_fitness"] = s.mean_fitness;
  j["worst_fitness"] = s.worst_fitness;
  j["evaluations"] = s.evaluations;
  j["total_evaluations"] = s.total_evaluations;
  j["failures"] = s.failures;
  j["wall_time_s"] = wall_s;
  j["evaluator"] = evaluator;
  return j.dump() + "\n";
}

GenomeFile genome_file(const Run& r) {
  const ga::Individual& b = r.ga->best();
  GenomeFile f;
  f.stage = r.spec.stage;
  f.genes = r.genes;
  f.genome = b.genome;
  f.fitness = b.result.fitness;
  f.metrics = b.result.metrics;
  f.failed = b.result.failed;
  f.failure = b.result.failure_reason;
  f.spec = r.spec;
  f.seed = r.seed;
  f.generation = r.ga->generation();
  return f;
}

// log.jsonl, best.json and the checkpoint together (commit_together), in that order: a kill
// between the renames leaves the log at most one generation ahead of the checkpoint, which the
// resume cuts back.
void commit_run(const Run& r) {
  PendingFile log(r.dir / "log.jsonl", r.log);
  PendingFile best(r.dir / "best.json", genome_file(r).to_json());
  PendingFile ck(r.dir / "checkpoint",
                 checkpoint_text({r.spec.stage, r.spec_bytes, r.log.size(), fnv1a64(r.log), r.ga->checkpoint()}));
  commit_together({&log, &best, &ck});
}

template <class T>
void check_same(const std::optional<T>& given, const T& stored, const char* flag, const fs::path& file) {
  if (given && !(*given == stored)) {
    std::ostringstream os;
    os << file.string() << ": resumed with " << flag << ' ' << *given << " but the run was made with " << stored
       << "; resume with the run's own settings (or drop " << flag << ")";
    throw JobError(os.str());
  }
}

// The earlier results in a run directory, "" when there are none.
std::string earlier_result(const fs::path& dir) {
  std::error_code ec;
  for (const char* f : kRunFiles)
    if (fs::exists(fs::symlink_status(dir / f, ec))) return f;
  return "";
}

// The genes' midpoints: a genome whose scene has the evaluation's duration and time step, and
// whose best.json holds the run's spec and genes; with its numbers and its result at their
// longest, every best.json of the run must read back (kMaxGenomeFileBytes).
void check_bounds(const Run& r, double max_steps) {
  GenomeFile f;
  f.stage = r.spec.stage;
  f.genes = r.genes;
  f.genome.assign(r.problem->dimension(), 0.5);
  f.spec = r.spec;
  check_step_budget(scene_for_genome(f), max_steps, "--max-steps");
  constexpr std::uint64_t kNumberBytes = 32;  // a number's JSON text, at most 24 bytes
  // JSON escapes a byte in at most 6; a metric's object around its name and value is under 96.
  const std::uint64_t most = f.to_json().size() + f.genome.size() * 2 * kNumberBytes + kNumberBytes +
                             ga::kMaxMetrics * (96 + 6 * ga::kMaxMetricNameBytes + kNumberBytes) +
                             6 * ga::kMaxFailureReasonBytes;
  if (most > kMaxGenomeFileBytes)
    throw JobError(r.dir.string() + ": its best.json could reach " + std::to_string(most) +
                   " bytes, more than a genome file may hold (" + io::byte_limit_text(kMaxGenomeFileBytes) +
                   "); a smaller scene, fewer --set overrides or a smaller --from genome");
}

class Planner {
 public:
  explicit Planner(const Job& job) : job_(job) {}

  std::vector<Run> plan() {
    std::vector<RunPlan> plans = job_.runs;
    if (plans.empty()) {
      if (!job_.resume) throw JobError("a job needs at least one run");
      for (std::uint64_t seed : run_directories(job_.out, "checkpoint")) plans.push_back({seed, std::nullopt});
      if (plans.empty())
        throw JobError(job_.out.string() + ": no run directory (run_<seed>/) with a checkpoint to resume");
    }
    std::vector<Run> runs;
    for (const RunPlan& p : plans) runs.push_back(prepare(p));
    return runs;
  }

 private:
  Run prepare(const RunPlan& p) {
    Run r;
    r.seed = p.seed;
    r.name = run_name(p.seed);
    r.label = job_.name.empty() ? r.name : job_.name + "/" + r.name;
    r.dir = job_.out / r.name;
    std::error_code ec;
    if (fs::exists(fs::symlink_status(r.dir, ec)) && !fs::is_directory(r.dir, ec))
      throw JobError(r.dir.string() + ": exists and is not a directory");
    if (fs::is_directory(r.dir, ec)) remove_stale_temporaries(r.dir);
    const fs::path ck = r.dir / "checkpoint";
    const std::string earlier = earlier_result(r.dir);
    if (fs::exists(fs::symlink_status(ck, ec))) {
      if (!job_.resume)
        throw JobError(ck.string() + " exists: add --resume to continue that run, or choose another " + job_.out_flag);
      resume(r, p, ck);
    } else if (!earlier.empty()) {
      throw JobError((r.dir / earlier).string() + ": an earlier result without a checkpoint to resume it from; " +
                     "it is not overwritten: move " + r.dir.string() + " away or choose another " + job_.out_flag);
    } else {
      if (!p.fresh) throw JobError("--stage is required to start " + r.dir.string() + " (it has no checkpoint)");
      r.spec = resolve_stage_spec(p.fresh->spec);  // self-contained from its first commit on
      r.spec_bytes = r.spec.to_bytes();
      problem_of(r);
      ga::GaParameters params = p.fresh->parameters;
      params.seed = r.seed;
      try {
        r.ga.emplace(params);
      } catch (const ga::GaError& e) {
        throw JobError(e.what());
      }
      r.create_dir = !fs::is_directory(r.dir, ec);
    }
    check_bounds(r, job_.max_steps);
    return r;
  }

  void resume(Run& r, const RunPlan& p, const fs::path& ck) {
    const RunCheckpoint c = read_checkpoint(ck);
    if (p.fresh && p.fresh->spec.stage != c.stage)
      throw JobError(ck.string() + ": resumed with --stage " + p.fresh->spec.stage + " but the run is stage " +
                     c.stage);
    if (p.fresh && resolve_stage_spec(p.fresh->spec).to_bytes() != c.spec)
      throw JobError(ck.string() + ": resumed with a stage spec (" + job_.spec_flags +
                     ", or the files they name) other than the run's own; resume with the run's own" +
                     (job_.command == "evolve" ? " (or give --resume without --stage and them)" : ""));
    try {
      r.spec = StageSpec::from_bytes(c.spec);
    } catch (const std::exception& e) {
      throw JobError(ck.string() + ": its stage spec: " + e.what());
    }
    if (r.spec.stage != c.stage) throw JobError(ck.string() + ": the stage line and the spec disagree");
    r.spec_bytes = c.spec;
    try {
      r.ga.emplace(ga::GeneticAlgorithm::from_checkpoint(c.ga));
    } catch (const ga::CheckpointError& e) {
      throw JobError(ck.string() + ": " + e.what());
    }
    const ga::GaParameters& params = r.ga->parameters();
    const GivenSettings& g = job_.given;
    check_same(g.population, params.population, "--population", ck);
    check_same(g.children, params.children, "--children", ck);
    check_same(g.p_xover, params.p_xover, "--p-xover", ck);
    check_same(g.p_mut, params.p_mut, "--p-mut", ck);
    check_same(g.mutation_range, params.mutation_range, "--mutation-range", ck);
    if (params.seed != r.seed)
      throw JobError(ck.string() + ": the checkpoint is of seed " + std::to_string(params.seed) + ", not " +
                     std::to_string(r.seed));
    // --generations alone may change: a run extended from G to G' generations is the run made
    // with G' from the start (ga::GeneticAlgorithm::set_generations).
    if (g.generations && *g.generations != params.generations &&
        !(g.generations_never_shorten && *g.generations < params.generations)) {
      try {
        r.ga->set_generations(std::max(*g.generations, g.generations_never_shorten ? r.ga->generation() : 0));
      } catch (const ga::GaError& e) {
        throw JobError(ck.string() + ": --generations: " + e.what());
      }
    }
    problem_of(r);
    if (r.ga->dimension() != r.problem->dimension())
      throw JobError(ck.string() + ": genomes of " + std::to_string(r.ga->dimension()) + " genes, the stage has " +
                     std::to_string(r.problem->dimension()));
    // The log as committed with the checkpoint: its first log_bytes bytes, checked, and no more
    // (a kill between the renames of a commit leaves it one generation ahead).
    const fs::path log = r.dir / "log.jsonl";
    if (c.log_bytes > (static_cast<std::uint64_t>(r.ga->generation()) + 1) * kMaxLogLineBytes)
      throw JobError(ck.string() + ": not a checkpoint that can be resumed (its log length " +
                     std::to_string(c.log_bytes) + " is beyond " + std::to_string(kMaxLogLineBytes) +
                     " bytes a generation)");
    std::error_code ec;
    const bool log_is_file = fs::is_regular_file(log, ec);
    const std::uintmax_t on_disk = log_is_file ? fs::file_size(log, ec) : 0;
    if (!log_is_file || ec || on_disk < c.log_bytes)
      throw JobError(log.string() + ": " + (log_is_file ? std::to_string(on_disk) + " bytes" : std::string("missing")) +
                     ", the checkpoint was committed with " + std::to_string(c.log_bytes) +
                     "; the run's log is lost, so the run cannot be resumed: move " + r.dir.string() + " away");
    r.log = read_input(log, "", c.log_bytes + kMaxLogLineBytes * 2, "log").substr(0, c.log_bytes);
    if (fnv1a64(r.log) != c.log_checksum)
      throw JobError(log.string() + ": its first " + std::to_string(c.log_bytes) +
                     " bytes are not the log the checkpoint was committed with (checksum " + hex64(fnv1a64(r.log)) +
                     ", the checkpoint says " + hex64(c.log_checksum) + "); move " + r.dir.string() + " away");
    r.log_cut = on_disk != c.log_bytes;
    r.resumed = true;
    r.was_finished = r.ga->finished();
  }

  // One problem per distinct spec: building one may run simulations (the feedback stage measures
  // the controller without feedback first).
  void problem_of(Run& r) {
    auto it = problems_.find(r.spec_bytes);
    if (it == problems_.end())
      it = problems_
               .emplace(r.spec_bytes,
                        std::pair{std::shared_ptr<const ga::Problem>(make_stage_problem(r.spec)), stage_genes(r.spec)})
               .first;
    r.problem = it->second.first;
    r.genes = it->second.second;
  }

  const Job& job_;
  std::map<std::string, std::pair<std::shared_ptr<const ga::Problem>, std::vector<GeneSpec>>> problems_;
};

// A job directory made for a job that was then refused is removed again, as are the run
// directories it made, when they are still empty.
class CreatedDirectories {
 public:
  void add(const fs::path& dir) { dirs_.push_back(dir); }
  void keep() { dirs_.clear(); }
  // Deepest first, so a parent is empty once its children are gone.
  ~CreatedDirectories() {
    std::sort(dirs_.begin(), dirs_.end(),
              [](const fs::path& a, const fs::path& b) { return a.native().size() > b.native().size(); });
    for (const fs::path& d : dirs_) {
      std::error_code ec;
      if (fs::is_empty(d, ec)) fs::remove(d, ec);
    }
  }

 private:
  std::vector<fs::path> dirs_;
};

// Gives the evaluator's results only when no signal arrived during the batch: the evaluations a
// signal stopped at their next step are failed results that must not enter the population.
class StopOnSignal final : public ga::Evaluator {
 public:
  explicit StopOnSignal(ga::Evaluator& inner) : inner_(inner) {}
  std::vector<ga::EvaluationResult> evaluate(const ga::Problem& problem, std::span<const ga::Genome> genomes) override {
    check_interrupt();
    std::vector<ga::EvaluationResult> results;
    try {
      results = inner_.evaluate(problem, genomes);
    } catch (const std::exception&) {
      check_interrupt();  // an evaluator stopped by the signal (the MPI one) throws its own error
      throw;
    }
    check_interrupt();
    return results;
  }
  std::string description() const override { return inner_.description(); }

 private:
  ga::Evaluator& inner_;
};

void say(const JobHooks& h, const std::string& line) {
  if (h.say) h.say(line);
}

// The generations of every run until all are finished.
void evolve_runs(const Job& job, std::vector<Run>& runs, ga::Evaluator& evaluator, const JobHooks& hooks) {
  StopOnSignal stoppable(evaluator);
  const std::string who = evaluator.description();
  say(hooks, job.command + ": " + std::to_string(runs.size()) + " run" + (runs.size() == 1 ? "" : "s") + " of stage " +
                 runs.front().spec.stage + ", evaluated on " + who + ", output " + job.out.string());
  for (const Run& r : runs) {
    if (r.log_cut)
      say(hooks, r.label + ": log.jsonl cut back to the checkpoint's generation " + std::to_string(r.ga->generation()));
    if (r.was_finished) {
      say(hooks, r.label + ": finished at generation " + std::to_string(r.ga->generation()) + ", nothing to do");
      if (hooks.finished) {
        hooks.finished({r.label, r.dir, genome_file(r), true});
        check_interrupt();
      }
    } else if (r.resumed) {
      say(hooks, r.label + ": resumed after generation " + std::to_string(r.ga->generation()) + " of " +
                     std::to_string(r.ga->parameters().generations));
    }
  }

  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t evals_total = 0;
  std::size_t steps_left = 0;
  for (const Run& r : runs)
    steps_left += r.ga->parameters().generations + (r.ga->initialised() ? 0 : 1) - r.ga->generation();
  // Generations of the R runs in turn, each evaluated as one batch on every thread (or rank):
  // the cores stay busy for any R, and each run's result is that of the run made alone.
  for (bool any = true; any;) {
    any = false;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      Run& r = runs[k];
      if (r.ga->finished()) continue;
      any = true;
      check_interrupt();
      const auto g0 = std::chrono::steady_clock::now();
      const ga::GenerationStats s =
          r.ga->initialised() ? r.ga->step_generation(*r.problem, stoppable) : r.ga->init(*r.problem, stoppable);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - g0).count();
      r.log += log_line(s, wall, who);
      commit_run(r);
      evals_total += s.evaluations;
      --steps_left;
      if (hooks.generation) {
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        GenerationReport g;
        g.job = job.name;
        g.run = r.name;
        g.index = k;
        g.runs = runs.size();
        g.seed = r.seed;
        g.stats = s;
        g.generations = r.ga->parameters().generations;
        g.evaluations_per_s = elapsed > 0 ? static_cast<double>(evals_total) / elapsed : 0.0;
        g.seconds_left = evals_total > 0 ? elapsed / static_cast<double>(evals_total) *
                                               static_cast<double>(s.evaluations) * static_cast<double>(steps_left)
                                         : std::nan("");
        hooks.generation(g);
      }
      if (r.ga->finished()) {
        char best[64];
        std::snprintf(best, sizeof best, "%.9g", r.ga->best().result.fitness);
        say(hooks, r.label + ": finished, best fitness " + best + " (" + (r.dir / "best.json").string() + ")");
        check_interrupt();
        if (hooks.finished) hooks.finished({r.label, r.dir, genome_file(r), false});
        check_interrupt();
      }
    }
  }
}

}  // namespace

int run_job(const Job& job, ga::Evaluator& evaluator, const JobHooks& hooks) {
  if (job.out.empty()) throw JobError(job.out_flag + " is empty: give the job directory");
  CreatedDirectories created;
  std::error_code ec;
  for (fs::path p = fs::absolute(job.out).lexically_normal(); !p.empty() && !fs::exists(fs::symlink_status(p, ec));
       p = p.parent_path()) {
    created.add(p);
    if (p == p.parent_path()) break;
  }
  ensure_directory(job.out);
  const DirectoryLock lock(job.out);
  remove_stale_temporaries(job.out);
  std::vector<Run> runs = Planner(job).plan();
  for (Run& r : runs) {
    if (!r.create_dir) continue;
    ensure_directory(r.dir);
    created.add(fs::absolute(r.dir).lexically_normal());
  }
  // A log ahead of its checkpoint is cut back now, with the checkpoint's best.json, so the
  // directory is one generation's set again even if this job stops before its next commit.
  for (Run& r : runs) {
    if (!r.log_cut) continue;
    PendingFile log(r.dir / "log.jsonl", r.log), best(r.dir / "best.json", genome_file(r).to_json());
    commit_together({&log, &best});
  }
  created.keep();
  auto interrupted = [&](int sig) {
    say(hooks, "animat " + job.command + ": interrupted by " + signal_name(sig) +
                   "; every run keeps its last committed generation (continue with " + job.resume_hint + ")");
    return interrupt_exit_status(sig);
  };
  try {
    evolve_runs(job, runs, evaluator, hooks);
  } catch (const Interrupted& e) {
    return interrupted(e.signal);
  } catch (const std::exception&) {
    if (const int sig = interrupt_signal()) return interrupted(sig);
    throw;
  }
  return 0;
}

}  // namespace animat::scenes::jobs
