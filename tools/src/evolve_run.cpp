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
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "animat/ga/parallel.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/text.hpp"
#include "animat/tools/plot.hpp"
#include "command.hpp"

namespace animat::tools::evolve {
namespace fs = std::filesystem;
namespace {

// The signal that asked the job to stop (0: none). Set by the handler, read between evaluations.
std::atomic<int> g_stop{0};

extern "C" void on_stop_signal(int signo) { g_stop.store(signo); }

void check_stop() {
  if (const int s = g_stop.load()) throw Interrupted(s);
}

// ---- the stages ------------------------------------------------------------------------------

// `selftest`: the Rastrigin function over `dimension` genes (x = 10.24 g − 5.12, fitness
// −(10 n + Σ x² − 10 cos 2πx), optimum 0 at g = 0.5), evaluated `work` times per genome so a test
// can give an evaluation a measurable cost. No simulation: it checks the runner (checkpoints,
// resume, determinism) in milliseconds.
class SelftestProblem final : public ga::Problem {
 public:
  SelftestProblem(std::size_t dimension, std::size_t work) : n_(dimension), work_(work) {}
  std::size_t dimension() const override { return n_; }
  ga::EvaluationResult evaluate(std::span<const double> g) const override {
    double s = 0.0;
    for (std::size_t w = 0; w < work_; ++w) {
      s = 10.0 * static_cast<double>(n_);
      for (std::size_t k = 0; k < n_; ++k) {
        const double x = 10.24 * g[k] - 5.12 + 1e-300 * static_cast<double>(w);
        s += x * x - 10.0 * std::cos(2.0 * std::numbers::pi * x);
      }
    }
    double distance = 0.0;
    for (std::size_t k = 0; k < n_; ++k) distance += (g[k] - 0.5) * (g[k] - 0.5);
    return {-s, {{"distance_to_optimum", std::sqrt(distance)}}, false, ""};
  }
  double worst_fitness() const override { return -100.0 * static_cast<double>(n_); }
  std::optional<ga::ProblemDescription> describe() const override {
    return ga::ProblemDescription{"selftest", selftest_spec(n_, work_)};
  }
  static std::string selftest_spec(std::size_t n, std::size_t work) {
    return "dimension=" + std::to_string(n) + "\nwork=" + std::to_string(work) + "\n";
  }

 private:
  std::size_t n_, work_;
};

constexpr std::size_t kSelftestMaxDimension = 1000;
constexpr std::size_t kSelftestMaxWork = 10000000;

std::size_t parse_count(const std::string& key, const std::string& value, std::size_t lo, std::size_t hi,
                        const std::string& where) {
  std::size_t pos = 0;
  unsigned long long v = 0;
  try {
    v = std::stoull(value, &pos);
  } catch (const std::exception&) {
    pos = 0;
  }
  if (pos == 0 || pos != value.size() || value[0] == '-' || v < lo || v > hi)
    throw UserError(where + ": " + key + " = '" + value + "' must be a whole number in [" + std::to_string(lo) +
                    ", " + std::to_string(hi) + "]");
  return static_cast<std::size_t>(v);
}

struct SelftestSpec {
  std::size_t dimension = 8;
  std::size_t work = 1;
};

SelftestSpec read_selftest_spec(const std::vector<std::string>& sets, const std::string& where) {
  SelftestSpec s;
  for (const auto& kv : sets) {
    const auto eq = kv.find('=');
    const std::string key = kv.substr(0, eq), value = eq == std::string::npos ? "" : kv.substr(eq + 1);
    if (key == "dimension")
      s.dimension = parse_count(key, value, 1, kSelftestMaxDimension, where);
    else if (key == "work")
      s.work = parse_count(key, value, 1, kSelftestMaxWork, where);
    else
      throw UserError(where + ": stage selftest has no key '" + key + "' (keys: dimension, work)");
  }
  return s;
}

std::vector<std::string> spec_lines(const std::string& spec) {
  std::vector<std::string> lines;
  std::istringstream in(spec);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) lines.push_back(l);
  return lines;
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
  std::string stage, spec;
  std::unique_ptr<ga::Problem> problem;
  std::optional<ga::GeneticAlgorithm> ga;
  std::string log;
  double wall_s = 0.0;  // evaluation wall time of this process's generations, for the rate
  std::uint64_t evaluations_here = 0;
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

std::string best_json(const Run& r) {
  const ga::Individual& b = r.ga->best();
  nlohmann::ordered_json j;
  j["format"] = "animat-genome";
  j["version"] = 1;
  j["stage"] = r.stage;
  j["seed"] = r.seed;
  j["generation"] = r.ga->generation();
  j["fitness"] = b.result.fitness;
  j["failed"] = b.result.failed;
  nlohmann::ordered_json metrics = nlohmann::ordered_json::object();
  for (const auto& [k, v] : b.result.metrics) metrics[k] = v;
  j["metrics"] = metrics;
  j["genome"] = b.genome;
  j["spec"] = r.spec;
  return j.dump(2) + "\n";
}

// Commits log.jsonl, best.json and checkpoint of a run together: all three temporaries written
// first, then renamed checkpoint last, so the checkpoint never describes a generation whose log
// and best.json are not in place (resume rewrites both from the checkpoint anyway).
void commit_run(const Run& r) {
  scenes::PendingFile log(r.dir / "log.jsonl", r.log);
  scenes::PendingFile best(r.dir / "best.json", best_json(r));
  scenes::PendingFile ck(r.dir / "checkpoint", checkpoint_text({r.stage, r.spec, r.log, r.ga->checkpoint()}));
  scenes::commit_together({&log, &best, &ck});
}

std::string read_whole(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw UserError(p.string() + ": cannot be read");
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

void render_run(const Run& r) {
  plot_fitness(r.dir / "log.jsonl", r.dir / "fitness.png");
  std::fprintf(stderr, "run_%llu: fitness.png written; stage %s has no controller to render, no best_strip.png\n",
               static_cast<unsigned long long>(r.seed), r.stage.c_str());
}

}  // namespace

Interrupted::Interrupted(int signo) : std::runtime_error(std::string("interrupted by ") + signal_name(signo)), signal(signo) {}

std::vector<std::string> stage_names() { return {"selftest"}; }

std::string make_spec(const std::string& stage, const std::string& from, const std::string& scene,
                      const std::vector<std::string>& sets) {
  if (stage == "selftest") {
    if (!from.empty()) throw UserError("--from: stage selftest reads no controller");
    if (!scene.empty()) throw UserError("--scene: stage selftest runs no scene");
    const SelftestSpec s = read_selftest_spec(sets, "--set");
    return SelftestProblem::selftest_spec(s.dimension, s.work);
  }
  std::string names;
  for (const auto& n : stage_names()) names += (names.empty() ? "" : ", ") + n;
  throw UserError("--stage '" + stage + "' is not a stage (stages: " + names + ")");
}

std::unique_ptr<ga::Problem> make_problem(const std::string& stage, const std::string& spec) {
  if (stage == "selftest") {
    const SelftestSpec s = read_selftest_spec(spec_lines(spec), "stage selftest spec");
    return std::make_unique<SelftestProblem>(s.dimension, s.work);
  }
  throw UserError("stage '" + stage + "' is not a stage of this animat");
}

ga::GaParameters stage_defaults(const std::string& stage) {
  ga::GaParameters p;
  if (stage == "selftest") {
    p.population = 20;
    p.children = 20;
    p.generations = 30;
  }
  return p;
}

std::unique_ptr<ga::Evaluator> make_evaluator(std::size_t threads) {
  return std::make_unique<StoppableThreadEvaluator>(threads);
}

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
  if (o.runs < 1) throw UserError("--runs must be at least 1");
  if (o.threads < 1) throw UserError("--threads must be at least 1");
  SignalGuard guard;
  scenes::ensure_directory(o.out);

  // The settings of a fresh run: the stage's defaults, then every flag given.
  auto fresh_parameters = [&](const std::string& stage, std::uint64_t seed) {
    ga::GaParameters p = stage_defaults(stage);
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

  if (!o.seed) throw UserError("--seed N is required");
  std::optional<std::string> fresh_spec;
  if (o.stage) fresh_spec = make_spec(*o.stage, o.from, o.scene, o.sets);

  const auto evaluator = make_evaluator(o.threads);
  const std::string who = evaluator->description();
  std::vector<Run> runs;
  for (std::size_t k = 0; k < o.runs; ++k) {
    Run r;
    r.seed = *o.seed + k;
    r.dir = o.out / ("run_" + std::to_string(r.seed));
    const fs::path ck = r.dir / "checkpoint";
    if (fs::exists(ck)) {
      if (!o.resume)
        throw UserError(ck.string() + " exists: add --resume to continue that run, or choose another --out");
      const RunCheckpoint c = parse_checkpoint(read_whole(ck), ck);
      if (o.stage && *o.stage != c.stage)
        throw UserError(ck.string() + ": --resume with --stage " + *o.stage + " but the run is stage " + c.stage);
      if (fresh_spec && *fresh_spec != c.spec)
        throw UserError(ck.string() + ": --resume with --from/--scene/--set other than the run's own; "
                        "resume with the same ones (or drop them)");
      r.stage = c.stage;
      r.spec = c.spec;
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
      r.problem = make_problem(r.stage, r.spec);
      r.was_finished = r.ga->finished();
    } else {
      if (!o.stage) throw UserError("--stage is required to start " + r.dir.string() + " (it has no checkpoint)");
      r.stage = *o.stage;
      r.spec = *fresh_spec;
      r.problem = make_problem(r.stage, r.spec);
      r.ga.emplace(fresh_parameters(r.stage, r.seed));
      scenes::ensure_directory(r.dir);
    }
    runs.push_back(std::move(r));
  }

  const bool tty = ::isatty(STDERR_FILENO) == 1;
  std::fprintf(stderr, "evolve: %zu run%s, evaluated on %s, output %s\n", runs.size(), runs.size() == 1 ? "" : "s",
               who.c_str(), o.out.string().c_str());
  for (const Run& r : runs) {
    if (r.was_finished) {
      std::fprintf(stderr, "run_%llu: finished at generation %zu, nothing to do\n",
                   static_cast<unsigned long long>(r.seed), r.ga->generation());
      // A kill between the last checkpoint and the end of rendering leaves the pictures missing.
      if (o.render && !fs::exists(r.dir / "fitness.png")) render_run(r);
    }
    else if (r.ga->initialised())
      std::fprintf(stderr, "run_%llu: resumed after generation %zu of %zu\n", static_cast<unsigned long long>(r.seed),
                   r.ga->generation(), r.ga->parameters().generations);
  }

  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t evals_total = 0;
  std::size_t steps_left = 0;
  for (const Run& r : runs)
    steps_left += r.ga->parameters().generations + (r.ga->initialised() ? 0 : 1) - r.ga->generation();
  bool progress_shown = false;
  try {
    // Generations of the R runs interleaved, each evaluated as one batch on every thread: the
    // cores stay busy for any R, and each run's result is that of the run made alone.
    for (bool any = true; any;) {
      any = false;
      for (std::size_t k = 0; k < runs.size(); ++k) {
        Run& r = runs[k];
        if (r.ga->finished()) continue;
        any = true;
        check_stop();
        const auto g0 = std::chrono::steady_clock::now();
        const ga::GenerationStats s =
            r.ga->initialised() ? r.ga->step_generation(*r.problem, *evaluator) : r.ga->init(*r.problem, *evaluator);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - g0).count();
        r.log += log_line(s, wall, who);
        commit_run(r);
        evals_total += s.evaluations;
        --steps_left;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = elapsed > 0 ? static_cast<double>(evals_total) / elapsed : 0.0;
        const double done = static_cast<double>(evals_total);
        const double per_step = done > 0 ? elapsed / done * static_cast<double>(s.evaluations) : 0.0;
        const std::string left = duration_text(per_step * static_cast<double>(steps_left));
        if (tty) {
          std::fprintf(stderr, "\r\033[Krun %zu/%zu (seed %llu)  generation %zu/%zu  best %.6g  %.1f eval/s  left %s",
                       k + 1, runs.size(), static_cast<unsigned long long>(r.seed), s.generation,
                       r.ga->parameters().generations, s.best_fitness, rate, left.c_str());
          progress_shown = true;
        } else {
          std::fprintf(stderr, "run_%llu generation %zu/%zu best %.9g mean %.9g worst %.9g evaluations %zu failures %zu %.1f eval/s left %s\n",
                       static_cast<unsigned long long>(r.seed), s.generation, r.ga->parameters().generations,
                       s.best_fitness, s.mean_fitness, s.worst_fitness, s.evaluations, s.failures, rate, left.c_str());
        }
        if (r.ga->finished()) {
          if (progress_shown) std::fputc('\n', stderr), progress_shown = false;
          std::fprintf(stderr, "run_%llu: finished, best fitness %.9g (%s)\n", static_cast<unsigned long long>(r.seed),
                       r.ga->best().result.fitness, (r.dir / "best.json").string().c_str());
          check_stop();
          if (o.render) render_run(r);
        }
      }
    }
  } catch (const Interrupted& e) {
    if (progress_shown) std::fputc('\n', stderr);
    std::fprintf(stderr, "animat evolve: %s; every run keeps its last checkpoint (continue with --resume)\n",
                 e.what());
    return 128 + e.signal;
  }
  if (progress_shown) std::fputc('\n', stderr);
  return 0;
}

}  // namespace animat::tools::evolve
