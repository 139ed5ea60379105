#pragma once
// The options every scene-running command shares (--scene, --set, --backend, --duration) and the
// one way they turn into a Scene, so simulate, compare and sweep cannot disagree about them.
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "animat/scenes/scene.hpp"

namespace animat::tools {

struct SceneOptions {
  std::string scene;
  std::vector<std::string> sets;
  std::string backend;              // "" = the scene's own mechanics.backend
  std::optional<double> duration_s;
  double max_steps = scenes::kDefaultMaxSteps;  // --max-steps: bound on one run's steps
};

struct SceneOptionChoice {
  bool scene_required = true;
  bool backend = true;   // offer --backend
  bool duration = true;  // offer --duration
};

void add_scene_options(CLI::App& sub, SceneOptions& o, const std::string& scene_help,
                       const std::string& set_help, SceneOptionChoice choice = {});

// Loads the scene with the --set overrides, then --backend, then --duration, each validated and
// named in errors by its option. Throws scenes::SceneError.
scenes::Scene load_scene(const SceneOptions& o);

}  // namespace animat::tools
