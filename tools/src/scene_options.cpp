#include "scene_options.hpp"

#include <cstdio>

#include "animat/ga/number_text.hpp"
#include "animat/scenes/io/read_file.hpp"
#include "animat/scenes/problem.hpp"

namespace animat::tools {

void add_scene_options(CLI::App& sub, SceneOptions& o, const std::string& scene_help, const std::string& set_help,
                       SceneOptionChoice choice) {
  auto* scene = sub.add_option("--scene", o.scene, scene_help)->type_name("FILE");
  if (choice.scene_required) scene->required();
  sub.add_option("--set", o.sets, set_help)->type_name("KEY=VALUE")->take_all();
  sub.add_option("--genome", o.genome,
                 choice.scene_required
                     ? "best.json of `animat evolve`: run its evolved controller on --scene (docs/evolution.md)"
                     : "best.json of `animat evolve`: run its evolved controller, on --scene or, without it, on the "
                       "scene it was evolved on (docs/evolution.md)")
      ->type_name("FILE");
  if (choice.backend) {
    sub.add_option("--backend", o.backend,
                   "Mechanics of a closed-loop scene: ode or reference; same as --set mechanics.backend=NAME")
        ->check(CLI::IsMember({"ode", "reference"}))
        ->type_name("ode|reference");
  }
  sub.add_option("--max-steps", o.max_steps,
                 "Refuse a run of more steps than this (simulation.duration_s / simulation.dt_s; default 1e7, "
                 "a few minutes of the swimmer): raise it when a run that long is meant")
      ->type_name("N")
      ->check(CLI::PositiveNumber);
  if (choice.duration) {
    sub.add_option_function<double>(
           "--duration", [&o](double d) { o.duration_s = d; },
           "Simulated time in s; same as --set simulation.duration_s=SECONDS, applied after every --set")
        ->type_name("SECONDS");
  }
}

scenes::GenomeFile read_genome_file(const std::string& file) { return scenes::GenomeFile::read(file); }

scenes::Scene load_scene(const SceneOptions& o) {
  scenes::Scene scene;
  if (o.genome.empty()) {
    scene = scenes::load_scene(o.scene, o.sets);
  } else {
    const scenes::GenomeFile genome = read_genome_file(o.genome);
    if (o.scene.empty()) {
      scene = scenes::scene_for_genome(genome);
      scenes::apply_overrides(scene, o.sets, "--set");
    } else {
      scene = scenes::load_scene(o.scene, o.sets);
      scenes::apply_genome(scene, genome);
    }
  }
  if (!o.backend.empty()) scenes::apply_override(scene, "mechanics.backend=" + o.backend, "--backend");
  if (o.duration_s)
    scenes::apply_override(scene, "simulation.duration_s=" + ga::exact_text(*o.duration_s), "--duration");
  scenes::check_step_budget(scene, o.max_steps, "--max-steps");
  if (auto warning = scenes::fit_analysis_window(scene))
    std::fprintf(stderr, "animat: warning: %s\n", warning->c_str());
  return scene;
}

}  // namespace animat::tools
