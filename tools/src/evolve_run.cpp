#include "evolve_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "animat/ga/algorithm.hpp"
#include "animat/ga/evaluator.hpp"
#include "animat/ga/parallel.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/tools/plot.hpp"
#include "command.hpp"
#include "swim_strip.hpp"
#ifdef ANIMAT_HAVE_MPI
#include "animat/ga/mpi/evaluator.hpp"
#endif

namespace animat::tools::evolve {
namespace fs = std::filesystem;
namespace {

// The signal that asked the job to stop (0: none). Set by the handler, read between evaluations.
std::atomic<int> g_stop{0};

extern "C" void on_stop_signal(int signo) { g_stop.store(signo); }

// Thrown out of a generation abandoned because of a signal; the last checkpoint is intact.
struct Interrupted {
  int signal;
};

void check_stop() {
  if (const int s = g_stop.load()) throw Interrupted{s};
}

// ---- the evaluator -----------------------------------------------------------------------------

// ga::ThreadPoolEvaluator's contract (results in input order through parallel_for, one thread for
// a problem that is not thread-safe), plus a stop check before every evaluation so a signal
// abandons the generation within one evaluation's time instead of finishing it.
class StoppableThreadEvaluator final : public ga::Evaluator {
 public:
  explicit StoppableThreadEvaluator(std::size_t threads) : threads_(threads) {}
  std::vector<ga::EvaluationResult> evaluate(const ga::Problem& problem,
                                             std::span<const ga::Genome> genomes) override {
    std::vector<ga::EvaluationResult> results(genomes.size());
    ga::parallel_for(genomes.size(), problem.thread_safe() ? threads_ : 1, [&](std::size_t i) {
      check_stop();
      results[i] = ga::evaluate_guarded(problem, genomes[i]);
    });
    return results;
  }
  std::string description() const override {
    return std::to_string(threads_) + (threads_ == 1 ? " thread" : " threads");
  }

 private:
  std::size_t threads_;
};

// ---- checkpoint envelope -------------------------------------------------------------------

constexpr const char* kCheckpointMagic = "animat-evolve-checkpoint 1";

// FNV-1a, 64 bits: the envelope's own check (the GA's text inside carries its own).
std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

void append_blob(std::string& out, const char* name, const std::string& bytes) {
  out += name;
  out += ' ' + std::to_string(bytes.size()) + '\n';
  out += bytes;
  out += '\n';
}

// ---- run state -------------------------------------------------------------------------------

struct Run {
  std::uint64_t seed = 0;
  fs::path dir;
  scenes::StageSpec spec;
  std::string spec_bytes;                // spec.to_bytes(), as the checkpoint holds it
  std::vector<scenes::GeneSpec> genes;
  std::shared_ptr<const ga::Problem> problem;  // shared by the runs of one spec
  std::optional<ga::GeneticAlgorithm> ga;
  std::string log;
  bool was_finished = false;
};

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

scenes::GenomeFile genome_file(const Run& r) {
  const ga::Individual& b = r.ga->best();
  scenes::GenomeFile f;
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

// Commits log.jsonl, best.json and checkpoint of a run together (scenes::commit_together): all
// three written to temporaries first, then renamed, so after a kill the directory holds one
// generation's files, never a mix that could not be resumed.
void commit_run(const Run& r) {
  scenes::PendingFile log(r.dir / "log.jsonl", r.log);
  scenes::PendingFile best(r.dir / "best.json", genome_file(r).to_json());
  scenes::PendingFile ck(r.dir / "checkpoint",
                         checkpoint_text({r.spec.stage, r.spec_bytes, r.log, r.ga->checkpoint()}));
  scenes::commit_together({&log, &best, &ck});
}

std::string read_whole(const fs::path& p, const std::string& what) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw UserError(what + " " + p.string() + ": cannot be read");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto t = static_cast<long long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

// The settings a resumed run must keep: the flag given and the checkpoint's value differ.
template <class T>
void check_same(const std::optional<T>& given, const T& stored, const char* flag, const fs::path& file) {
  if (given && !(*given == stored)) {
    std::ostringstream os;
    os << file.string() << ": --resume with " << flag << ' ' << *given << " but the run was made with " << stored
       << "; resume with the run's own settings (or drop " << flag << ")";
    throw UserError(os.str());
  }
}

// The stop signals' handlers for the job's lifetime. A signal the job was started ignoring stays
// ignored (nohup's SIGHUP, SIGINT of a background job in a non-interactive shell), as is the
// convention for programs that catch them.
struct SignalGuard {
  static constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction old[3] {};
  SignalGuard() {
    g_stop.store(0);
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    for (int k = 0; k < 3; ++k) {
      sigaction(kSignals[k], nullptr, &old[k]);
      if (old[k].sa_handler != SIG_IGN) sigaction(kSignals[k], &sa, nullptr);
    }
  }
  ~SignalGuard() {
    for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &old[k], nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;
};

const char* signal_name(int s) {
  switch (s) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

std::string run_name(const Run& r) { return "run_" + std::to_string(r.seed); }

// fitness.png always; best_strip.png when the stage's controller has a body to draw.
void render_run(const Run& r) {
  plot_fitness(r.dir / "log.jsonl", r.dir / "fitness.png");
  const scenes::Scene scene = scenes::scene_for_genome(genome_file(r));
  if (scene.closed_loop()) {
    render_scene_strip(scene, r.dir / "best_strip.png");
    std::fprintf(stderr, "%s: wrote fitness.png and best_strip.png\n", run_name(r).c_str());
  } else {
    std::fprintf(stderr, "%s: wrote fitness.png; stage %s evolves a network without a body, so no best_strip.png\n",
                 run_name(r).c_str(), r.spec.stage.c_str());
  }
}

// The stage spec of the command line: the files it names read now, so the spec (and with it every
// checkpoint) holds their text and a resumed run rebuilds exactly the problem it started with.
scenes::StageSpec spec_of(const JobOptions& o) {
  std::optional<engine::Backend> backend;
  if (o.backend) backend = *o.backend == "reference" ? engine::Backend::Reference : engine::Backend::Ode;
  try {
    return scenes::stage_spec_from_files(*o.stage, o.scene, o.sets, o.from, backend);
  } catch (const scenes::SceneError& e) {
    throw UserError(e.what());
  }
}

// Every run of the job, fresh or read back from its checkpoint, checked before any evaluation.
std::vector<Run> prepare_runs(const JobOptions& o) {
  if (o.runs < 1) throw UserError("--runs must be at least 1");
  if (o.threads < 1) throw UserError("--threads must be at least 1");
  if (!o.seed) throw UserError("--seed N is required");
  std::optional<scenes::StageSpec> fresh_spec;
  if (o.stage) fresh_spec = spec_of(o);
  const std::optional<std::string> fresh_bytes = fresh_spec ? std::optional(fresh_spec->to_bytes()) : std::nullopt;

  // The settings of a fresh run: the stage's defaults, then every flag given.
  auto fresh_parameters = [&](const std::string& stage, std::uint64_t seed) {
    ga::GaParameters p = scenes::stage_ga_defaults(stage);
    if (o.generations) p.generations = *o.generations;
    if (o.population) p.population = *o.population;
    if (o.children) p.children = *o.children;
    if (o.p_xover) p.p_xover = *o.p_xover;
    if (o.p_mut) p.p_mut = *o.p_mut;
    if (o.mutation_range) p.mutation_range = *o.mutation_range;
    p.seed = seed;
    try {
      ga::validate(p);
    } catch (const ga::GaError& e) {
      throw UserError(e.what());
    }
    return p;
  };
  // One problem per distinct spec: building one may run simulations (the feedback stage measures
  // the controller without feedback first).
  std::map<std::string, std::pair<std::shared_ptr<const ga::Problem>, std::vector<scenes::GeneSpec>>> problems;
  auto problem_of = [&](Run& r) {
    auto it = problems.find(r.spec_bytes);
    if (it == problems.end())
      it = problems.emplace(r.spec_bytes, std::pair{std::shared_ptr<const ga::Problem>(scenes::make_stage_problem(r.spec)),
                                                    scenes::stage_genes(r.spec)})
               .first;
    r.problem = it->second.first;
    r.genes = it->second.second;
  };

  scenes::ensure_directory(o.out);
  std::vector<Run> runs;
  for (std::size_t k = 0; k < o.runs; ++k) {
    Run r;
    r.seed = *o.seed + k;
    r.dir = o.out / ("run_" + std::to_string(r.seed));
    const fs::path ck = r.dir / "checkpoint";
    if (fs::exists(ck)) {
      if (!o.resume)
        throw UserError(ck.string() + " exists: add --resume to continue that run, or choose another --out");
      const RunCheckpoint c = parse_checkpoint(read_whole(ck, "checkpoint"), ck);
      if (o.stage && *o.stage != c.stage)
        throw UserError(ck.string() + ": --resume with --stage " + *o.stage + " but the run is stage " + c.stage);
      if (fresh_bytes && *fresh_bytes != c.spec)
        throw UserError(ck.string() + ": --resume with --from/--scene/--set (or files they name) other than the "
                        "run's own; resume with the same ones (or give --resume without --stage and them)");
      try {
        r.spec = scenes::StageSpec::from_bytes(c.spec);
      } catch (const std::exception& e) {
        throw UserError(ck.string() + ": its stage spec: " + e.what());
      }
      if (r.spec.stage != c.stage) throw UserError(ck.string() + ": the stage line and the spec disagree");
      r.spec_bytes = c.spec;
      r.log = c.log;
      try {
        r.ga.emplace(ga::GeneticAlgorithm::from_checkpoint(c.ga));
      } catch (const ga::CheckpointError& e) {
        throw UserError(ck.string() + ": " + e.what());
      }
      const ga::GaParameters& p = r.ga->parameters();
      check_same(o.population, p.population, "--population", ck);
      check_same(o.children, p.children, "--children", ck);
      check_same(o.p_xover, p.p_xover, "--p-xover", ck);
      check_same(o.p_mut, p.p_mut, "--p-mut", ck);
      check_same(o.mutation_range, p.mutation_range, "--mutation-range", ck);
      if (p.seed != r.seed)
        throw UserError(ck.string() + ": the checkpoint is of seed " + std::to_string(p.seed) + ", not " +
                        std::to_string(r.seed));
      // --generations alone may change: a run extended from G to G' generations is the run made
      // with G' from the start (ga::GeneticAlgorithm::set_generations).
      if (o.generations && *o.generations != p.generations) {
        try {
          r.ga->set_generations(*o.generations);
        } catch (const ga::GaError& e) {
          throw UserError(ck.string() + ": --generations: " + e.what());
        }
      }
      problem_of(r);
      if (r.ga->dimension() != r.problem->dimension())
        throw UserError(ck.string() + ": genomes of " + std::to_string(r.ga->dimension()) + " genes, the stage has " +
                        std::to_string(r.problem->dimension()));
      r.was_finished = r.ga->finished();
    } else {
      if (!o.stage) throw UserError("--stage is required to start " + r.dir.string() + " (it has no checkpoint)");
      r.spec = *fresh_spec;
      r.spec_bytes = *fresh_bytes;
      problem_of(r);
      r.ga.emplace(fresh_parameters(r.spec.stage, r.seed));
      scenes::ensure_directory(r.dir);
    }
    runs.push_back(std::move(r));
  }
  return runs;
}

// The generations of every run until all are finished or a signal stops the job.
int evolve_runs(const JobOptions& o, std::vector<Run>& runs, ga::Evaluator& evaluator) {
  const std::string who = evaluator.description();
  const bool tty = ::isatty(STDERR_FILENO) == 1;
  std::fprintf(stderr, "evolve: %zu run%s of stage %s, evaluated on %s, output %s\n", runs.size(),
               runs.size() == 1 ? "" : "s", runs.front().spec.stage.c_str(), who.c_str(), o.out.string().c_str());
  for (const Run& r : runs) {
    if (r.was_finished) {
      std::fprintf(stderr, "%s: finished at generation %zu, nothing to do\n", run_name(r).c_str(), r.ga->generation());
      // A kill between the last checkpoint and the end of rendering leaves the pictures missing.
      if (o.render && !fs::exists(r.dir / "fitness.png")) render_run(r);
    } else if (r.ga->initialised()) {
      std::fprintf(stderr, "%s: resumed after generation %zu of %zu\n", run_name(r).c_str(), r.ga->generation(),
                   r.ga->parameters().generations);
    }
  }

  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t evals_total = 0;
  std::size_t steps_left = 0;
  for (const Run& r : runs)
    steps_left += r.ga->parameters().generations + (r.ga->initialised() ? 0 : 1) - r.ga->generation();
  bool progress_shown = false;
  try {
    // Generations of the R runs in turn, each evaluated as one batch on every thread (or rank):
    // the cores stay busy for any R, and each run's result is that of the run made alone.
    for (bool any = true; any;) {
      any = false;
      for (std::size_t k = 0; k < runs.size(); ++k) {
        Run& r = runs[k];
        if (r.ga->finished()) continue;
        any = true;
        check_stop();
        const auto g0 = std::chrono::steady_clock::now();
        ga::GenerationStats s;
        try {
          s = r.ga->initialised() ? r.ga->step_generation(*r.problem, evaluator) : r.ga->init(*r.problem, evaluator);
        } catch (const Interrupted&) {
          throw;
        } catch (const std::exception&) {
          // An evaluator stopped by the signal (the MPI one throws its own error); the GA is
          // unchanged and the last checkpoint is the last.
          check_stop();
          throw;
        }
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - g0).count();
        r.log += log_line(s, wall, who);
        commit_run(r);
        evals_total += s.evaluations;
        --steps_left;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = elapsed > 0 ? static_cast<double>(evals_total) / elapsed : 0.0;
        const double per_step = evals_total > 0 ? elapsed / static_cast<double>(evals_total) * static_cast<double>(s.evaluations) : 0.0;
        const std::string left = duration_text(per_step * static_cast<double>(steps_left));
        if (tty) {
          std::fprintf(stderr, "\r\033[Krun %zu/%zu (seed %llu)  generation %zu/%zu  best %.6g  %.2f eval/s  left %s",
                       k + 1, runs.size(), static_cast<unsigned long long>(r.seed), s.generation,
                       r.ga->parameters().generations, s.best_fitness, rate, left.c_str());
          progress_shown = true;
        } else {
          std::fprintf(stderr,
                       "%s generation %zu/%zu best %.9g mean %.9g worst %.9g evaluations %zu failures %zu %.2f eval/s "
                       "left %s\n",
                       run_name(r).c_str(), s.generation, r.ga->parameters().generations, s.best_fitness,
                       s.mean_fitness, s.worst_fitness, s.evaluations, s.failures, rate, left.c_str());
        }
        if (r.ga->finished()) {
          if (progress_shown) std::fputc('\n', stderr), progress_shown = false;
          std::fprintf(stderr, "%s: finished, best fitness %.9g (%s)\n", run_name(r).c_str(),
                       r.ga->best().result.fitness, (r.dir / "best.json").string().c_str());
          check_stop();
          if (o.render) render_run(r);
        }
      }
    }
  } catch (const Interrupted& e) {
    if (progress_shown) std::fputc('\n', stderr);
    std::fprintf(stderr,
                 "animat evolve: interrupted by %s; every run keeps its last checkpoint (continue with --resume)\n",
                 signal_name(e.signal));
    return 128 + e.signal;
  }
  if (progress_shown) std::fputc('\n', stderr);
  return 0;
}

#ifdef ANIMAT_HAVE_MPI
// Under mpirun/srun: rank 0 runs the job on an MpiEvaluator; every other rank evaluates until
// rank 0 says stop. A rank that cannot go on ends the whole job (MPI jobs are not fault tolerant).
int run_job_mpi(const JobOptions& o) {
  ga::mpi::Session session;
  if (session.rank() != 0) {
    ga::mpi::serve(session, {{scenes::kStageProblemKind, scenes::stage_problem_factory()}}, o.threads);
    return 0;
  }
  int status = 0;
  try {
    SignalGuard guard;
    std::vector<Run> runs = prepare_runs(o);
    ga::mpi::MpiEvaluator evaluator(session, o.threads);
    evaluator.set_interrupt_check([] { return g_stop.load() != 0; });
    status = evolve_runs(o, runs, evaluator);
    if (status == 0) return 0;  // the evaluator tells the workers to stop; Session finalises
  } catch (const std::exception& e) {
    std::fprintf(stderr, "animat evolve: rank 0: %s\n", e.what());
    if (session.size() > 1) session.abort(1);
    return 1;
  }
  // Interrupted: the launcher is ending the job (it signals every rank), so no worker is left to
  // say goodbye to; the checkpoint is in place.
  std::fflush(stderr);
  std::_Exit(status);
}
#endif

}  // namespace

std::string checkpoint_text(const RunCheckpoint& c) {
  std::string b = std::string(kCheckpointMagic) + '\n';
  b += "stage " + c.stage + '\n';
  append_blob(b, "spec", c.spec);
  append_blob(b, "log", c.log);
  append_blob(b, "ga", c.ga);
  b += "end " + std::to_string(b.size()) + ' ' + hex64(fnv1a64(b)) + '\n';
  return b;
}

RunCheckpoint parse_checkpoint(const std::string& text, const fs::path& file) {
  const std::string f = file.string();
  auto bad = [&](const std::string& why) -> UserError {
    return UserError(f + ": not a checkpoint that can be resumed (" + why +
                     "); it is kept as it is: move it away to start that run again");
  };
  if (text.rfind(std::string(kCheckpointMagic) + '\n', 0) != 0) {
    if (text.empty()) throw bad("empty file");
    throw bad("it does not start with '" + std::string(kCheckpointMagic) + "'");
  }
  // The last line: end <bytes> <checksum> over everything before it.
  if (text.back() != '\n') throw bad("truncated: no final line");
  const auto last = text.rfind('\n', text.size() - 2);
  const std::string tail = text.substr(last + 1, text.size() - last - 2);
  const std::string body = text.substr(0, last + 1);
  unsigned long long bytes = 0;
  char sum[17] = {};
  if (std::sscanf(tail.c_str(), "end %llu %16s", &bytes, sum) != 2)
    throw bad("truncated: the last line is not 'end <bytes> <checksum>'");
  if (bytes != body.size())
    throw bad("truncated or extended: " + std::to_string(body.size()) + " bytes before the end line, which says " +
              std::to_string(bytes));
  if (hex64(fnv1a64(body)) != sum) throw bad("corrupted: checksum " + hex64(fnv1a64(body)) + ", end line says " + sum);

  RunCheckpoint c;
  std::size_t at = std::string(kCheckpointMagic).size() + 1;
  auto line = [&]() {
    const auto nl = body.find('\n', at);
    if (nl == std::string::npos) throw bad("a line is cut off");
    std::string l = body.substr(at, nl - at);
    at = nl + 1;
    return l;
  };
  auto blob = [&](const std::string& name) {
    const std::string head = line();
    if (head.rfind(name + ' ', 0) != 0) throw bad("expected '" + name + " <bytes>', found '" + head + "'");
    std::size_t n = 0;
    try {
      n = static_cast<std::size_t>(std::stoull(head.substr(name.size() + 1)));
    } catch (const std::exception&) {
      throw bad("bad byte count in '" + head + "'");
    }
    if (at + n + 1 > body.size() || body[at + n] != '\n') throw bad("section '" + name + "' is cut off");
    std::string v = body.substr(at, n);
    at += n + 1;
    return v;
  };
  const std::string stage = line();
  if (stage.rfind("stage ", 0) != 0) throw bad("expected 'stage <name>', found '" + stage + "'");
  c.stage = stage.substr(6);
  c.spec = blob("spec");
  c.log = blob("log");
  c.ga = blob("ga");
  if (at != body.size()) throw bad("unexpected text after the ga section");
  return c;
}


int run_job(const JobOptions& o) {
#ifdef ANIMAT_HAVE_MPI
  if (ga::mpi::launched_by_mpi_launcher()) return run_job_mpi(o);
#endif
  SignalGuard guard;
  std::vector<Run> runs = prepare_runs(o);
  StoppableThreadEvaluator evaluator(o.threads);
  return evolve_runs(o, runs, evaluator);
}

}  // namespace animat::tools::evolve
