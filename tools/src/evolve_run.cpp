#include "evolve_run.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "animat/ga/evaluator.hpp"
#include "animat/scenes/interrupt.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/text.hpp"
#include "command.hpp"
#include "animat/tools/plot.hpp"
#include "swim_strip.hpp"
#ifdef ANIMAT_HAVE_MPI
#include "animat/ga/mpi/evaluator.hpp"
#endif

namespace animat::tools::evolve {
namespace fs = std::filesystem;
namespace {

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto t = static_cast<long long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

// Messages and progress on stderr: on a terminal one progress line rewritten in place, into a
// pipe or file one plain line per generation.
class Display {
 public:
  Display() : tty_(::isatty(STDERR_FILENO) == 1) {}
  ~Display() { end_progress(); }
  Display(const Display&) = delete;
  Display& operator=(const Display&) = delete;

  void say(const std::string& line) {
    end_progress();
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  }

  void generation(const scenes::jobs::GenerationReport& g) {
    const auto& s = g.stats;
    const std::string left = duration_text(g.seconds_left);
    const std::string job = g.job.empty() ? "" : g.job + (tty_ ? "  " : "/");
    if (tty_) {
      std::fprintf(stderr, "\r\033[K%srun %zu/%zu (seed %llu)  generation %zu/%zu  best %.6g  %.2f eval/s  left %s",
                   job.c_str(), g.index + 1, g.runs, static_cast<unsigned long long>(g.seed), s.generation,
                   g.generations, s.best_fitness, g.evaluations_per_s, left.c_str());
      progress_shown_ = true;
    } else {
      std::fprintf(stderr,
                   "%s%s generation %zu/%zu best %.9g mean %.9g worst %.9g evaluations %zu failures %zu %.2f eval/s "
                   "left %s\n",
                   job.c_str(), g.run.c_str(), s.generation, g.generations, s.best_fitness, s.mean_fitness,
                   s.worst_fitness, s.evaluations, s.failures, g.evaluations_per_s, left.c_str());
    }
    std::fflush(stderr);
  }

 private:
  void end_progress() {
    if (progress_shown_) std::fputc('\n', stderr);
    progress_shown_ = false;
  }
  bool tty_;
  bool progress_shown_ = false;
};

// fitness.png always; best_strip.png when the stage's controller has a body to draw. A run that
// finished before this invocation gets them only when a kill left them missing.
void render_run(Display& d, const scenes::jobs::FinishedRun& r) {
  if (r.earlier && fs::exists(r.dir / "fitness.png")) return;
  plot_fitness(r.dir / "log.jsonl", r.dir / "fitness.png");
  scenes::check_interrupt();
  const scenes::Scene scene = scenes::scene_for_genome(r.best);
  if (scene.closed_loop()) {
    render_scene_strip(scene, r.dir / "best_strip.png");
    d.say(r.run + ": wrote fitness.png and best_strip.png");
  } else {
    d.say(r.run + ": wrote fitness.png; stage " + r.best.stage +
          " evolves a network without a body, so no best_strip.png");
  }
}

scenes::jobs::JobHooks hooks_of(Display& d, bool render) {
  scenes::jobs::JobHooks h;
  h.say = [&d](const std::string& line) { d.say(line); };
  h.generation = [&d](const scenes::jobs::GenerationReport& g) { d.generation(g); };
  if (render) h.finished = [&d](const scenes::jobs::FinishedRun& r) { render_run(d, r); };
  return h;
}

#ifdef ANIMAT_HAVE_MPI
// Under mpirun/srun: rank 0 runs the body on an MpiEvaluator; every other rank evaluates until
// rank 0 says stop. A rank that cannot go on ends the whole job (MPI jobs are not fault tolerant).
int run_mpi(const std::string& command, std::size_t threads, std::size_t lanes, bool render, const Body& body,
            bool* worker) {
  ga::mpi::Session session;
  // MPI's start-up may have put handlers of its own in place; the interrupt module's rules apply.
  scenes::install_interrupt_handlers();
  if (session.rank() != 0) {
    if (worker) *worker = true;
    ga::mpi::serve(session, {{scenes::kStageProblemKind, scenes::stage_problem_factory()}}, threads, lanes);
    return 0;
  }
  int status = 0;
  try {
    Display display;
    ga::mpi::MpiEvaluator evaluator(session, threads, lanes);
    evaluator.set_interrupt_check([] { return scenes::interrupt_signal() != 0; });
    status = body(evaluator, hooks_of(display, render), static_cast<std::size_t>(session.size()));
    if (status == 0) return 0;  // the evaluator tells the workers to stop; Session finalises
  } catch (const std::exception& e) {
    std::fprintf(stderr, "animat %s: rank 0: %s\n", command.c_str(), e.what());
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

int run_on_evaluator(const std::string& command, std::size_t threads, std::size_t lanes, bool render, const Body& body,
                     bool* worker) {
  if (worker) *worker = false;
#ifdef ANIMAT_HAVE_MPI
  if (ga::mpi::launched_by_mpi_launcher()) return run_mpi(command, threads, lanes, render, body, worker);
#else
  (void)command;
#endif
  Display display;
  ga::ThreadPoolEvaluator evaluator(threads, lanes);
  return body(evaluator, hooks_of(display, render), 1);
}

int run_job(const scenes::jobs::Job& job, std::size_t threads, std::size_t lanes, bool render, bool* worker) {
  return run_on_evaluator(
      job.command, threads, lanes, render,
      [&job](ga::Evaluator& evaluator, const scenes::jobs::JobHooks& hooks, std::size_t) {
        return scenes::jobs::run_job(job, evaluator, hooks);
      },
      worker);
}

int run_evolve(const EvolveOptions& o) {
  scenes::jobs::Job job;
  job.command = "evolve";
  job.out = o.out;
  job.resume = o.resume;
  job.given = o.given;
  job.max_steps = o.max_steps;
  if (!o.seed && !o.resume) throw UserError("--seed N is required (it may be left out with --resume)");
  if (!o.seed && o.runs_given) throw UserError("--runs needs --seed (without both, --resume continues every run)");
  if (o.seed) {
    std::optional<scenes::StageSpec> spec;
    if (o.stage) {
      std::optional<engine::Backend> backend;
      if (o.backend) backend = *o.backend == "reference" ? engine::Backend::Reference : engine::Backend::Ode;
      spec = scenes::stage_spec_from_files(*o.stage, o.scene, o.sets, o.from, backend, parse_settings(o.settings));
    }
    for (const std::uint64_t seed : scenes::jobs::run_seeds(*o.seed, o.runs)) {
      scenes::jobs::RunPlan p{seed, std::nullopt};
      if (spec) {
        // The settings of a fresh run: the stage's defaults, then every flag given.
        ga::GaParameters params = scenes::stage_ga_defaults(*o.stage);
        const auto& g = o.given;
        if (g.generations) params.generations = *g.generations;
        if (g.population) params.population = *g.population;
        if (g.children) params.children = *g.children;
        if (g.p_xover) params.p_xover = *g.p_xover;
        if (g.p_mut) params.p_mut = *g.p_mut;
        if (g.mutation_range) params.mutation_range = *g.mutation_range;
        params.seed = seed;
        try {
          ga::validate(params);
        } catch (const ga::GaError& e) {
          throw UserError(e.what());
        }
        p.fresh = scenes::jobs::RunPlan::Fresh{*spec, params};
      }
      job.runs.push_back(std::move(p));
    }
  } else if (o.stage || !o.scene.empty() || !o.from.empty() || !o.sets.empty() || !o.settings.empty()) {
    throw UserError(
        "--stage, --scene, --from, --set and --setting need --seed (without it, --resume continues every run "
        "from its own checkpoint)");
  }
  return run_job(job, o.threads, o.lanes, o.render);
}

}  // namespace animat::tools::evolve
