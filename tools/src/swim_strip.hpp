#pragma once
// The snapshot strip of a scene that has not been run yet: `animat evolve`'s best_strip.png,
// `animat render --genome` and the reproduction report's figures. The trace is streamed to a
// temporary file beside the picture and removed afterwards, so nothing but the PNG is left
// (written through write-then-rename).
#include <filesystem>
#include <memory>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/trace.hpp"
#include "animat/tools/render.hpp"

namespace animat::tools {

// A run of a closed-loop scene whose trace lives in a temporary file until this is destroyed.
struct TemporaryTrace {
  std::unique_ptr<scenes::TraceWriter> writer;
  scenes::ExperimentResult result;
  const std::filesystem::path& path() const { return writer->output().temp_path(); }
};

// Runs `scene` with its trace streamed beside `near` (a temporary named after its stem). Throws
// UserError for a scene without a body, and whatever the run throws.
TemporaryTrace run_to_temporary_trace(const scenes::Scene& scene, const std::filesystem::path& near);

// Runs the closed-loop `scene` and writes its strip to `png`. Throws UserError for a scene
// without a body, and whatever the run or the renderer throw.
void render_scene_strip(const scenes::Scene& scene, const std::filesystem::path& png,
                        const RenderOptions& options = {});

}  // namespace animat::tools
