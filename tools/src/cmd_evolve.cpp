// animat evolve: batch runs of the paper's GA on one stage, resumable after a kill. The runner is
// scenes/jobs.hpp; this file parses the command line into a job.
#include <limits>

#include "animat/ga/number_text.hpp"
#include "animat/scenes/jobs.hpp"
#include "animat/scenes/problem.hpp"
#include "command.hpp"
#include "evolve_run.hpp"

namespace animat::tools {
namespace {

template <class T>
void optional_option(CLI::App& sub, const std::string& name, std::optional<T>& target, const std::string& help, T lo,
                     T hi) {
  auto* opt = sub.add_option_function<T>(
      name, [&target](const T& v) { target = v; }, help);
  if constexpr (std::is_integral_v<T>) opt->transform(decimal_integer<T>());
  opt->check(CLI::Range(lo, hi));
}

const RegisterCommand reg{
    {"evolve", "evolve controllers with the paper's GA: batch runs, checkpoints, --resume",
     [](CLI::App& sub) -> std::function<int()> {
       auto o = std::make_shared<evolve::EvolveOptions>();
       std::string stages;
       for (const auto& n : scenes::stage_names()) stages += (stages.empty() ? "" : ", ") + n;
       sub.add_option_function<std::string>(
              "--stage", [o](const std::string& v) { o->stage = v; },
              "the stage to evolve (" + stages + "); on --resume taken from the checkpoint when omitted")
           ->check(CLI::IsMember(scenes::stage_names()));
       sub.add_option("--from", o->from,
                      "the previous stage's best.json: its controller is the stage's input (default: Ekeberg's)")
           ->type_name("FILE");
       sub.add_option("--scene", o->scene,
                      "scene file the stage evaluates on (default: the stage's own, docs/evolution.md)")
           ->type_name("FILE");
       sub.add_option("--set", o->sets,
                      "override a key of the stage's scene, e.g. --set simulation.duration_s=2 (repeatable)")
           ->type_name("KEY=VALUE")
           ->take_all();
       add_setting_option(sub, o->settings, scenes::stage_names());
       sub.add_option_function<std::string>(
              "--backend", [o](const std::string& v) { o->backend = v; },
              "mechanics of the evaluations: ode or reference (the hand-written mechanics, the "
              "same equations at about 2.5x the speed); default: the stage's (" +
                  scenes::stage_backends_text() + ")")
           ->check(CLI::IsMember({"ode", "reference"}));
       sub.add_option_function<std::uint64_t>(
              "--seed", [o](const std::uint64_t& v) { o->seed = v; },
              "seed of the first run, 0 to 2^64 - R; run k has seed N+k (with --resume "
              "and no --seed: every run_<seed>/ of --out with a checkpoint)")
           ->transform(decimal_integer<std::uint64_t>());
       sub.add_option_function<std::size_t>(
              "--runs", [o](const std::size_t& v) { o->runs = v, o->runs_given = true; },
              "number of runs R (seeds N..N+R-1), 1-1000")
           ->transform(decimal_integer<std::size_t>())
           ->check(CLI::Range(1, 1000));
       optional_option<std::size_t>(sub, "--generations", o->given.generations,
                                    "generations after the initial population, 1-10^6 (on --resume: extends the run)",
                                    1, 1000000);
       optional_option<std::size_t>(sub, "--population", o->given.population, "population size mu, 2-10^6", 2, 1000000);
       optional_option<std::size_t>(sub, "--children", o->given.children, "children per generation lambda, 1-10^6", 1,
                                    1000000);
       optional_option<double>(sub, "--p-xover", o->given.p_xover, "probability of two-point crossover, 0-1", 0.0, 1.0);
       optional_option<double>(sub, "--p-mut", o->given.p_mut, "probability that a gene mutates, 0-1", 0.0, 1.0);
       optional_option<double>(sub, "--mutation-range", o->given.mutation_range,
                               "Mut_Range: a mutation adds range * U[-0.5, 0.5), 0-2", 0.0, 2.0);
       sub.add_option("--threads", o->threads,
                      "threads evaluating (shared by all runs), 1-1024; the result does not depend on it")
           ->transform(decimal_integer<std::size_t>())
           ->check(CLI::Range(1, 1024));
       add_lanes_option(sub, o->lanes);
       sub.add_option("--max-steps", o->max_steps,
                      "bound on the steps of one evaluation's runs (duration / dt), as for animat simulate")
           ->check(CLI::Range(1.0, scenes::kMaxRepresentableSteps));
       sub.add_option("--out", o->out, "job directory; run k in DIR/run_<seed>/")->required();
       sub.add_flag("--resume", o->resume, "continue every run from its checkpoint (a finished run is left as it is)");
       sub.add_flag("!--no-render", o->render, "skip fitness.png and best_strip.png at the end of each run");
       sub.footer(
           "Each run directory holds log.jsonl, best.json and checkpoint, committed together after every generation, "
           "and at the end fitness.png (and best_strip.png for a stage with a body). The job directory is locked while "
           "the job runs, and no earlier result is overwritten without --resume. SIGINT, SIGTERM and SIGHUP stop the "
           "evaluations at their next step, keep the last checkpoint and exit 130, 143 and 129. Under mpirun (or srun) "
           "rank 0 runs the job and every rank evaluates on --threads threads (docs/cluster.md). docs/evolution.md, "
           "\"Batch jobs\".");
       return [o] { return evolve::run_evolve(*o); };
     }}};

}  // namespace
}  // namespace animat::tools
