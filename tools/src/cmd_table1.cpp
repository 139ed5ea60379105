// animat table1: the paper's Table 1 experiment (section 4.2). With --evolve, runs (or resumes)
// the walking-stage runs as a job of the batch runner into DIR/run_<seed>/; then writes
// DIR/table1.md and DIR/table1.csv from every run's best controller. The work is in
// scenes/table1.hpp.
#include <chrono>
#include <cstdio>

#include "animat/scenes/output.hpp"
#include "animat/scenes/table1.hpp"
#include "animat/scenes/text.hpp"
#include "command.hpp"
#include "evolve_run.hpp"

namespace animat::tools {
namespace {

struct Options {
  std::string runs;
  bool evolve = false;
  std::size_t population = 20;
  std::size_t generations = 10;
  std::uint64_t seed = 1;
  std::size_t threads = 2;
  std::size_t lanes = 1;
  int ekeberg_runs = 5;
  int evolved_runs = 5;
  std::string swimming_scene;
  std::string levels;
  std::vector<std::string> sets;
  std::vector<std::string> settings;
  double max_steps = scenes::kDefaultMaxSteps;
};

std::vector<double> parse_levels(const std::string& text) {
  std::vector<double> out;
  for (auto f : scenes::text::split(text, ',')) {
    auto v = scenes::text::parse_finite_number(scenes::text::trim(f));
    if (!v) throw UserError("--levels " + text + ": expected increasing numbers separated by commas, e.g. 0.3,0.5,0.7");
    out.push_back(*v);
  }
  return out;
}

int run(const Options& o) {
  const std::filesystem::path dir = o.runs;
  if (o.evolve) {
    scenes::Table1Batch b;
    b.dir = dir;
    b.spec.overrides = o.sets;
    b.spec.stage_settings = parse_settings(o.settings);
    if (!o.levels.empty()) b.spec.levels = parse_levels(o.levels);
    b.ga.population = o.population;
    b.ga.children = o.population;
    b.ga.generations = o.generations;
    b.ga.seed = o.seed;
    b.ekeberg_runs = o.ekeberg_runs;
    b.evolved_runs = o.evolved_runs;
    b.evolved_swimming_scene = o.swimming_scene;
    b.max_steps = o.max_steps;
    if (o.swimming_scene.empty())
      std::fprintf(stderr, "table1: no --swimming-scene: only the %d runs from Ekeberg's controller are made\n",
                   o.ekeberg_runs);
    const auto start = std::chrono::steady_clock::now();
    bool worker = false;
    const int status = evolve::run_job(scenes::table1_job(b), o.threads, o.lanes, false, &worker);
    if (status != 0 || worker) return status;
    std::fprintf(stderr, "table1: batch done in %.1f s wall\n",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  // Without --evolve the batch must exist: say so, rather than fail on the lock file inside it.
  std::error_code ec;
  const auto status = std::filesystem::status(dir, ec);
  if (!std::filesystem::exists(status))
    throw UserError("--runs " + dir.string() +
                    ": no such directory (a batch of run_<seed>/ directories; --evolve makes one)");
  if (!std::filesystem::is_directory(status))
    throw UserError("--runs " + dir.string() + ": not a directory (a batch of run_<seed>/ directories)");
  const scenes::DirectoryLock lock(dir);
  scenes::remove_stale_temporaries(dir);  // the table files' of a killed table1 (the runs' go with run_job)
  const auto rows = scenes::read_table1_runs(dir);
  const std::string md = scenes::table1_markdown(rows), csv = scenes::table1_csv(rows);
  scenes::PendingFile m(dir / "table1.md", md), c(dir / "table1.csv", csv);
  scenes::commit_together({&m, &c});
  for (const auto& r : rows)
    scenes::write_file_atomically(dir / ("run_" + std::to_string(r.seed)) / "walking.toml",
                                  scenes::walking_scene_toml(r));
  std::printf("%s", md.c_str());
  std::printf(
      "wrote %s, %s and run_<seed>/walking.toml (each run's best controller as a scene; its genome is "
      "run_<seed>/best.json)\n",
      (dir / "table1.md").string().c_str(), (dir / "table1.csv").string().c_str());
  return 0;
}

const RegisterCommand reg{
    {"table1", "The paper's Table 1: walking-stage runs (--evolve) and their table (DIR/table1.md, .csv)",
     [](CLI::App& sub) -> std::function<int()> {
       auto o = std::make_shared<Options>();
       sub.add_option("--runs", o->runs, "Batch directory: run_<seed>/ for each run (required)")->required();
       sub.add_flag("--evolve", o->evolve, "Run or resume the runs before writing the table");
       sub.add_option("--population", o->population, "GA population (= children per generation), 2-10^6")
           ->transform(decimal_integer<std::size_t>())
           ->check(CLI::Range(2, 1000000));
       sub.add_option("--generations", o->generations, "GA generations per run, 1-10^6")
           ->transform(decimal_integer<std::size_t>())
           ->check(CLI::Range(1, 1000000));
       sub.add_option("--seed", o->seed, "Seed of run 1 (run k: seed + k - 1)")
           ->transform(decimal_integer<std::uint64_t>());
       sub.add_option("--threads", o->threads,
                      "threads evaluating (shared by all runs), 1-1024; the result does not "
                      "depend on it")
           ->transform(decimal_integer<std::size_t>())
           ->check(CLI::Range(1, 1024));
       add_lanes_option(sub, o->lanes);
       sub.add_option("--ekeberg-runs", o->ekeberg_runs, "Runs from Ekeberg's controller")
           ->transform(decimal_integer<int>())
           ->check(CLI::Range(0, 50));
       sub.add_option("--evolved-runs", o->evolved_runs, "Runs from the evolved swimming controller")
           ->transform(decimal_integer<int>())
           ->check(CLI::Range(0, 49));
       sub.add_option("--swimming-scene", o->swimming_scene,
                      "Scene whose neural.connections are the evolved swimming controller")
           ->check(CLI::ExistingFile);
       sub.add_option("--levels", o->levels, "drive.walking levels, increasing, e.g. 0.3,0.6,0.9");
       sub.add_option("--set", o->sets, "Override a key of the walking scene (repeatable)");
       add_setting_option(sub, o->settings, {"walking"});
       sub.add_option("--max-steps", o->max_steps,
                      "bound on the steps of one evaluation run (duration / dt), as for "
                      "animat simulate")
           ->check(CLI::Range(1.0, scenes::kMaxRepresentableSteps));
       sub.footer(
           "The runs are a job of the batch runner (docs/evolution.md, sections 3 and "
           "4.3): the same command resumes an interrupted batch and extends a finished "
           "one; `animat evolve --resume --out DIR` continues it as well.");
       return [o] { return run(*o); };
     }}};

}  // namespace
}  // namespace animat::tools
