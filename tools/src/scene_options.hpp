#pragma once
// The options every scene-running command shares (--scene, --set, --genome, --backend, --duration)
// and the one way they turn into a Scene, so simulate, compare, sweep and render cannot disagree
// about them.
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "animat/scenes/problem.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::tools {

struct SceneOptions {
  std::string scene;
  std::vector<std::string> sets;
  std::string genome;   // best.json of `animat evolve`; "" = the scene's own controller
  std::string backend;  // "" = the scene's own mechanics.backend
  std::optional<double> duration_s;
  double max_steps = scenes::kDefaultMaxSteps;  // --max-steps: bound on one run's steps
};

struct SceneOptionChoice {
  bool scene_required = true;
  bool backend = true;   // offer --backend
  bool duration = true;  // offer --duration
};

void add_scene_options(CLI::App& sub, SceneOptions& o, const std::string& scene_help, const std::string& set_help,
                       SceneOptionChoice choice = {});

// Loads the scene with the --set overrides, then the --genome's controller (scenes::apply_genome:
// its network replaces the scene's, so it wins over a --set of the same key), then --backend,
// then --duration, each validated and named in errors by its option. With --genome and no
// --scene, the genome's own scene (scenes::scene_for_genome) with the --set overrides. Throws
// scenes::SceneError.
scenes::Scene load_scene(const SceneOptions& o);

// The genome file of --genome (scenes::GenomeFile::read): not a regular file, or more than
// scenes::kMaxGenomeFileBytes, is refused naming the file. Throws SceneError.
scenes::GenomeFile read_genome_file(const std::string& file);

}  // namespace animat::tools
