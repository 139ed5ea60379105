#include "scene_options.hpp"

#include <cstdio>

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
  if (choice.duration) {
    sub.add_option_function<double>(
           "--duration", [&o](double d) { o.duration_s = d; },
           "Simulated time in s; same as --set simulation.duration_s=SECONDS, applied after every --set")
        ->type_name("SECONDS");
  }
}

scenes::Scene load_scene(const SceneOptions& o) {
  scenes::Scene scene;
  if (o.genome.empty()) {
    scene = scenes::load_scene(o.scene, o.sets);
  } else {
    const scenes::GenomeFile genome = scenes::GenomeFile::read(o.genome);
    if (o.scene.empty()) {
      scene = scenes::scene_for_genome(genome);
      for (const auto& s : o.sets) scenes::apply_override(scene, s, "--set");
    } else {
      scene = scenes::load_scene(o.scene, o.sets);
      scenes::apply_genome(scene, genome);
    }
  }
  if (!o.backend.empty()) scenes::apply_override(scene, "mechanics.backend=" + o.backend, "--backend");
  if (o.duration_s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", *o.duration_s);
    scenes::apply_override(scene, std::string("simulation.duration_s=") + buf, "--duration");
  }
  if (auto warning = scenes::fit_analysis_window(scene)) std::fprintf(stderr, "animat: warning: %s\n", warning->c_str());
  return scene;
}

}  // namespace animat::tools
