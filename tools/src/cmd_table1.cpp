// animat table1: the paper's Table 1 experiment (section 4.2). With --evolve, runs (or resumes)
// the ten walking-stage runs into DIR/run01 .. run10; then writes DIR/table1.md and
// DIR/table1.csv from every run's best controller. The work is in scenes/table1.hpp.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "animat/scenes/output.hpp"
#include "animat/scenes/table1.hpp"
#include "animat/scenes/text.hpp"
#include "command.hpp"

namespace animat::tools {
namespace {

struct Options {
  std::string runs;
  bool evolve = false;
  std::size_t population = 20;
  std::size_t generations = 10;
  std::uint64_t seed = 1;
  std::size_t threads = 2;
  int ekeberg_runs = 5;
  int evolved_runs = 5;
  std::string swimming_scene;
  std::string levels;
  std::vector<std::string> sets;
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
    if (!o.levels.empty()) b.spec.levels = parse_levels(o.levels);
    b.ga.population = o.population;
    b.ga.children = o.population;
    b.ga.generations = o.generations;
    b.ga.seed = o.seed;
    b.ekeberg_runs = o.ekeberg_runs;
    b.evolved_runs = o.evolved_runs;
    b.evolved_swimming_scene = o.swimming_scene;
    b.threads = o.threads;
    if (o.swimming_scene.empty())
      std::printf("table1: no --swimming-scene: only the %d runs from Ekeberg's controller are made\n", o.ekeberg_runs);
    const auto start = std::chrono::steady_clock::now();
    scenes::run_table1_batch(b, [](const std::string& line) { std::printf("%s\n", line.c_str()); std::fflush(stdout); });
    std::printf("table1: batch done in %.1f s wall\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const auto rows = scenes::read_table1_runs(dir);
  const std::string md = scenes::table1_markdown(rows), csv = scenes::table1_csv(rows);
  scenes::PendingFile m(dir / "table1.md", md), c(dir / "table1.csv", csv);
  scenes::commit_together({&m, &c});
  for (const auto& r : rows) {
    char name[16];
    std::snprintf(name, sizeof name, "run%02d", r.run);
    scenes::PendingFile t(dir / name / "walking.toml", scenes::walking_scene_toml(r)),
        g(dir / name / "walking.best.json", scenes::walking_genome_file(r).to_json());
    scenes::commit_together({&t, &g});
  }
  std::printf("%s", md.c_str());
  std::printf("wrote %s, %s, runNN/walking.toml and runNN/walking.best.json (each run's best controller as a "
              "scene and as a genome)\n",
              (dir / "table1.md").string().c_str(), (dir / "table1.csv").string().c_str());
  return 0;
}

const RegisterCommand reg{{"table1", "The paper's Table 1: walking-stage runs (--evolve) and their table (DIR/table1.md, .csv)",
                           [](CLI::App& sub) -> std::function<int()> {
                             auto o = std::make_shared<Options>();
                             sub.add_option("--runs", o->runs, "Batch directory: run01 .. run10 (required)")->required();
                             sub.add_flag("--evolve", o->evolve, "Run or resume the runs before writing the table");
                             sub.add_option("--population", o->population, "GA population (= children per generation)")
                                 ->check(CLI::Range(2, 1000000));
                             sub.add_option("--generations", o->generations, "GA generations per run")
                                 ->check(CLI::Range(1, 1000000));
                             sub.add_option("--seed", o->seed, "Seed of run 1 (run k: seed + k - 1)");
                             sub.add_option("--threads", o->threads, "Runs evaluated at once")->check(CLI::Range(1, 1024));
                             sub.add_option("--ekeberg-runs", o->ekeberg_runs, "Runs from Ekeberg's controller")
                                 ->check(CLI::Range(0, 50));
                             sub.add_option("--evolved-runs", o->evolved_runs, "Runs from the evolved swimming controller")
                                 ->check(CLI::Range(0, 49));
                             sub.add_option("--swimming-scene", o->swimming_scene,
                                            "Scene whose neural.connections are the evolved swimming controller")
                                 ->check(CLI::ExistingFile);
                             sub.add_option("--levels", o->levels, "drive.walking levels, increasing, e.g. 0.3,0.5,0.7,0.9");
                             sub.add_option("--set", o->sets, "Override a key of the walking scene (repeatable)");
                             return [o] { return run(*o); };
                           }}};

}  // namespace
}  // namespace animat::tools
