#pragma once
// The snapshot strip of a scene that has not been run yet: `animat evolve`'s best_strip.png and
// `animat render --genome`. The trace is streamed to a temporary file beside the picture and
// removed afterwards, so nothing but the PNG is left (written through write-then-rename).
#include <filesystem>

#include "animat/scenes/scene.hpp"
#include "animat/tools/render.hpp"

namespace animat::tools {

// Runs the closed-loop `scene` and writes its strip to `png`. Throws UserError for a scene
// without a body, and whatever the run or the renderer throw.
void render_scene_strip(const scenes::Scene& scene, const std::filesystem::path& png,
                        const RenderOptions& options = {});

}  // namespace animat::tools
